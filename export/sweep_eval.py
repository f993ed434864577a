"""One design of a sweep, evaluated where a worker runs it: figures and file paths out, never
CAD shapes (they stay in the worker).

The evaluation is the lean part of what ``strainwave analyze`` / ``check`` / ``build`` do,
the figures the sweep reports and nothing else: one kinematic solve per principle, one
active-flank fit per principle (the exact one only when the stages need no analysis), the
backlash of the teeth in mesh for the CS of each principle on its own kinematics, and the
CTP pieces against the swept region. Skipped, because the sweep reports none of it: the
trajectories of tooth #1 (two times 181 WG angles, a third of an analysis), the two mixed
backlash tables (the CS of one principle on the other's kinematics), the envelope-method
cross-check, plots, CSV and JSON. Those figures are computed by the same functions as in
:func:`strainwave.profiles.analysis.analyze`, so they are the same numbers
(tests/test_sweep_eval.py compares them).

``check`` runs the 2D clearance sweep of ``strainwave check`` (the design's ``[check]``
angles, principle and tolerance) against the CS section as built (the parts' layout from the
exact fit): the verdict and the smallest clearance come from it; the 3D volume cross-check on
the part meshes needs the solids and is left to ``build``. ``build`` solves and fits as the
build does (:func:`~strainwave.export.pipeline.prepare_build`), takes the analysis figures
from those fits, and hands them to the build, which writes the design's whole folder and
gives the interference figures.

Status of a row: ``ok``; ``refused`` when the loader refuses the design or the design cannot
be solved, fitted or built (the reasons ``strainwave build`` gives with exit code 2);
``failed`` when anything else raises (the message is the reason; the sweep goes on).
"""

from __future__ import annotations

import io
import math
import multiprocessing
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from strainwave.profiles import PRINCIPLES, DesignError, solve
from strainwave.profiles.analysis import backlash, teeth_in_depth
from strainwave.profiles.flank import fit_active_flank
from strainwave.profiles.swept import CSToothSpan, classify_pieces

from .analysis_report import cs_tooth_span
from .design import Design, DesignFileError, design_from_mapping
from .sweep_file import nested

__all__ = ["FIGURES", "figure_columns", "design_figures", "evaluate_design", "evaluate_batch",
           "clearance_sweep", "Task"]

#: The figure columns of each stage, with what they hold (units in the names).
FIGURES: dict[str, dict[str, str]] = {
    "solve": {f"{p}_ced{d}_span_deg": f"CED-{d} span, {p} principle: largest minus smallest "
                                      "conjugate angle phi1 over its three pieces"
              for p in PRINCIPLES for d in (1, 2)},
    "analyze": {"teeth_in_mesh": "teeth from #1 whose tip reaches into the CS tooth depth"} | {
        name: text for p in PRINCIPLES for name, text in (
            (f"{p}_backlash_min_um", f"smallest normal backlash of the teeth in mesh, CS of the "
                                     f"{p} principle on {p} kinematics"),
            (f"{p}_backlash_max_um", f"largest normal backlash, the same teeth and CS"),
            (f"{p}_undercut_ced1_um", f"deepest CED-1 CTP point inside the swept region, {p}, "
                                      "within the CS tooth's radial span"),
            (f"{p}_undercut_ced2_um", f"deepest CED-2 CTP point inside the swept region, {p}, "
                                      "within the CS tooth's radial span"))},
    "check": {"interference": "True when an overlap is deeper than check.tolerance",
              "min_clearance_um": "smallest FS/CS clearance over the WG angles of the check "
                                  "(< 0: overlap depth)"},
    "build": {"folder": "the design's build folder, relative to the sweep folder"},
}

#: A task: (design number, the design's varied values).
Task = tuple[int, dict[str, Any]]


def figure_columns(stages: tuple[str, ...]) -> tuple[str, ...]:
    """The figure columns that ``stages`` fill, in their order."""
    return tuple(name for stage in FIGURES if stage in stages for name in FIGURES[stage])


def _span_deg(domain) -> float | None:
    phi1 = [piece.phi1 for piece in domain.pieces if piece.size]
    if not phi1:
        return None
    values = np.concatenate(phi1)
    return math.degrees(float(values.max() - values.min()))


def _solve_all(design: Design) -> dict[str, Any]:
    results = {}
    for principle in PRINCIPLES:
        result = solve(design.gear, principle, "kinematic", design.solver)
        if not result.success:
            raise DesignError(f"{principle} principle: the conjugate solution failed: "
                              f"{result.message}")
        results[principle] = result
    return results


def _fit(results: dict[str, Any], principles: tuple[str, ...]) -> dict[str, Any]:
    fits = {}
    for principle in principles:
        try:
            fits[principle] = fit_active_flank(results[principle])
        except DesignError as err:
            raise DesignError(f"{principle} principle: {err}") from None
    return fits


def _analysis_figures(design: Design, results: dict[str, Any],
                      fits: dict[str, Any]) -> dict[str, Any]:
    """The analysis figures from the solutions and their active-flank fits."""
    curves = {p: fit.curve for p, fit in fits.items()}
    tip, root = cs_tooth_span(design)
    exact = results["exact"]
    teeth = teeth_in_depth(exact.model, exact.profile, curves["exact"].tip_radius)
    normals, classes = {}, {}
    for p in PRINCIPLES:
        normals[p] = backlash(results[p].model, results[p].profile, curves[p], teeth).normal
        # Judged within the CS tooth's radial span, as `strainwave analyze` judges them.
        span = CSToothSpan(float(np.hypot(*fits[p].flank.tip_point)) if tip is None else tip,
                           root)
        classes[p] = classify_pieces(results[p], fits[p].boundary, span)
    return _meshing_figures(teeth, normals, classes)


def _meshing_figures(teeth: int, normals: dict[str, np.ndarray],
                     classes: dict[str, list]) -> dict[str, Any]:
    """teeth in mesh, the backlash range (um) of each principle's CS on its own kinematics
    and the deepest undercut point of each domain in the CS tooth's span (um)."""
    figures: dict[str, Any] = {"teeth_in_mesh": teeth}
    for p in PRINCIPLES:
        figures[f"{p}_backlash_min_um"] = float(normals[p].min() * 1e3)
        figures[f"{p}_backlash_max_um"] = float(normals[p].max() * 1e3)
        for d in (1, 2):
            depths = [c.max_depth_um for c in classes[p]
                      if c.domain == f"CED-{d}" and math.isfinite(c.max_depth_um)]   # in span
            figures[f"{p}_undercut_ced{d}_um"] = max(depths) if depths else None
    return figures


def _solve_figures(results: dict[str, Any]) -> dict[str, Any]:
    return {f"{p}_ced{d}_span_deg": _span_deg(domain) for p in PRINCIPLES
            for d, domain in enumerate(results[p].domains, start=1)}


def _clearance_figures(min_clearance: np.ndarray, tolerance: float) -> dict[str, Any]:
    smallest = float(np.min(min_clearance))
    return {"interference": bool(smallest < -tolerance), "min_clearance_um": smallest * 1e3}


def clearance_sweep(design: Design, exact_fit) -> np.ndarray:
    """The smallest clearance (mm) at each WG angle of the design's check: the 2D sweep of
    ``strainwave check`` against the CS section as built (the layout of the parts from the
    exact principle's active-flank fit: flank offset, CS radii)."""
    from strainwave.cad.check import CheckSettings, interference_sweep
    from strainwave.cad.layout import drive_layout

    layout = drive_layout(design.gear, exact_fit, design.flexspline, design.circular_spline)
    settings = CheckSettings.of(design.check, design.export)
    return interference_sweep(layout, settings).min_clearance


def _build(prepared, folder: Path) -> Any:
    """``strainwave build`` of a prepared design into ``folder`` (atomic); its interference
    report (the BuildResult holds the parts: CAD shapes stay in this process)."""
    from .pipeline import build_design, write_build_log
    from .progress import Progress
    from .staging import staged_folder

    if multiprocessing.current_process().daemon:
        # A build runs its jobs without a CAD kernel in a helper process; a daemonic process
        # (a Dask worker under its nanny, by default) may not start one.
        raise RuntimeError("the build stage starts a helper process, which this daemonic "
                           "worker process may not: start the Dask workers with "
                           "DASK_DISTRIBUTED__WORKER__DAEMON=False")
    progress = Progress("sweep build", stream=io.StringIO())
    with staged_folder(folder) as staging:
        result = build_design(prepared, staging, progress)
        write_build_log(progress.stages, progress.elapsed, staging / "build.log")
    return result.interference


def design_figures(design: Design, stages: tuple[str, ...], build_folder: Path | None = None,
                   figures: dict[str, Any] | None = None) -> dict[str, Any]:
    """The figures of ``stages`` for one validated design, filled into ``figures`` stage by
    stage (so that a design refused by the fit keeps its CED spans). Raises DesignError when
    the design cannot be solved, fitted or built.

    One solve and one active-flank fit per principle: with "build" those of the build
    (:func:`~strainwave.export.pipeline.prepare_build`, which refuses a design as
    ``strainwave build`` does, before the CAD kernel), which the build then uses itself.
    """
    figures = {} if figures is None else figures
    if "build" in stages and build_folder is not None:
        from .pipeline import prepare_build

        prepared = prepare_build(design)
        fits = prepared.fits
        figures |= _solve_figures({p: fit.result for p, fit in fits.items()})
        figures |= _analysis_figures(design, {p: fit.result for p, fit in fits.items()}, fits)
        report = _build(prepared, build_folder)
        figures |= _clearance_figures(report.sweep.min_clearance, report.tolerance)
        figures["folder"] = f"{build_folder.parent.name}/{build_folder.name}"
        return figures
    results = _solve_all(design)
    figures |= _solve_figures(results)
    if "analyze" in stages or "check" in stages:
        fits = _fit(results, PRINCIPLES if "analyze" in stages else ("exact",))
        if "analyze" in stages:
            figures |= _analysis_figures(design, results, fits)
        if "check" in stages:
            figures |= _clearance_figures(clearance_sweep(design, fits["exact"]),
                                          design.check.tolerance)
    return figures


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def evaluate_design(index: int, point: dict[str, Any], base: Design, stages: tuple[str, ...],
                    build_root: str | None = None,
                    figures: Callable = design_figures) -> dict[str, Any]:
    """The row of design ``index``: ``point`` (dotted keys) on top of ``base``.

    Never raises for the design's sake: a refusal or an exception is the row's status and
    reason. ``build_root`` is the folder of the designs' build folders (with "build");
    ``figures`` computes the figures (:func:`design_figures`; a module-level function, so
    that it pickles, when a test needs another).
    """
    started = time.perf_counter()
    row: dict[str, Any] = {"design": index, **point, "status": "ok", "reason": ""}
    found: dict[str, Any] = {}
    try:
        design = design_from_mapping(nested(point) | {"name": f"{base.name}-{index:05d}"}, base)
        folder = Path(build_root) / f"{index:05d}" if build_root is not None else None
        figures(design, stages, folder, found)
    except (DesignFileError, DesignError) as err:
        row |= {"status": "refused", "reason": _one_line(err)}
    except Exception as err:  # noqa: BLE001 - a sweep reports a failing design, it goes on
        row |= {"status": "failed", "reason": _one_line(f"{type(err).__name__}: {err}")}
    row |= found
    row["seconds"] = time.perf_counter() - started
    return row


def evaluate_batch(tasks: list[Task], base: Design, stages: tuple[str, ...],
                   build_root: str | None = None,
                   figures: Callable = design_figures) -> list[dict[str, Any]]:
    """The rows of a batch of tasks, evaluated one after the other (one task per worker call:
    scheduling costs are paid per batch, not per design)."""
    return [evaluate_design(index, point, base, stages, build_root, figures)
            for index, point in tasks]
