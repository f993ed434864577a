"""``strainwave verify``: the part files in a folder, as they are on disk, against a design.

:func:`open_part_files` opens ``flexspline.step``, ``circular_spline.step`` and both STL files
(and ``assembly.step`` when present): a file that cannot be read at all is refused there,
before any work. :func:`verify_parts` then runs the file checks of
:mod:`strainwave.export.file_checks`, and checks the pair: the 2D clearance sweep over one WG
turn on the sections cut from the two STEP files, the 2D sweep of ``strainwave check``
(:func:`strainwave.cad.check.sweep_sections`, with the design's ``check.angles``,
``check.principle`` and ``check.tolerance``). It writes nothing; the command prints the checks or a
JSON object (:func:`result_to_dict`, the checks as ``report.json`` has them).

The CAD kernel (OCP, for :mod:`strainwave.cad.part_files`) loads when the files are opened,
not when this module is imported: the command refuses bad options before that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from strainwave.cad.check import CheckSettings
from strainwave.cad.file_geometry import STL_ROUNDING, UM, sweep_file_sections
from strainwave.cad.params import VerifyParams
from strainwave.cad.placement import distinct_angles
from .progress import Progress
from .report import Check

__all__ = ["PART_NAMES", "REQUIRED_FILES", "ASSEMBLY_FILE", "ASSEMBLY_PRODUCTS",
           "VerifyResult", "PartFiles", "open_part_files", "assembly_checks", "verify_parts",
           "result_to_dict", "check_lines"]

#: The two parts, as their files are named.
PART_NAMES = ("flexspline", "circular_spline")
#: The files verify reads from the folder; all must be there.
REQUIRED_FILES = tuple(f"{name}.{ext}" for name in PART_NAMES for ext in ("step", "stl"))
#: Read and checked when present.
ASSEMBLY_FILE = "assembly.step"
#: The products an assembly.step of ``strainwave build`` holds (besides overlap_1, ...).
ASSEMBLY_PRODUCTS = ("circular_spline", "flexspline_deformed")


@dataclass
class VerifyResult:
    """The checks of one ``verify`` run and the figures behind them, per file."""

    design: str
    folder: Path
    checks: list[Check]
    figures: dict[str, Any] = field(default_factory=dict)
    tolerances: VerifyParams = VerifyParams()

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]


def _most_material(cut) -> int:
    """The tooth (space) whose flanks add the most material against the design."""
    return int(np.argmax(cut.deviation.worst.max(axis=1)))


def _interference_check(design, cuts: dict, progress: Progress,
                        checks: list[Check], figures: dict[str, Any]) -> None:
    """The 2D sweep on the files' sections: the FS tooth and the CS tooth space that add the
    most material, each patterned around its ring."""
    fs_cut, cs_cut = cuts["flexspline"], cuts["circular_spline"]
    name = "interference: the files' teeth over one WG turn (2D sweep on their sections)"
    if fs_cut is None or cs_cut is None:
        checks.append(Check(name, 0, 1, "sections", at_least=True,
                            detail="needs a mid-face section of both STEP solids"))
        return
    settings = CheckSettings.of(design.check, design.export)
    fs_tooth, cs_space = _most_material(fs_cut), _most_material(cs_cut)
    outer = max(float(np.hypot(*loop.T).max()) for loop in cs_cut.section.loops)
    count = len(settings.angles)
    with progress.stage(f"2D clearance sweep on the files' sections, {count} WG angles "
                        f"({distinct_angles(design.gear, count)} distinct)") as bar:
        try:
            sweep = sweep_file_sections(design.gear, settings, fs_cut.loop, cs_cut.loop, outer,
                                        fs_tooth, cs_space, progress=bar)
        except ValueError as err:
            checks.append(Check(name, 0, 1, "sweeps", at_least=True,
                                detail=f"the files' teeth cannot be taken apart: {err}"))
            return
    k = int(np.argmin(sweep.min_clearance))
    depth = max(0.0, -float(sweep.min_clearance[k]))
    fs_placed, cs_placed = sweep.clearance_pair[k]
    distinct = len(sweep.angles)
    checks.append(Check(
        name, depth / UM, settings.tolerance / UM, "um",
        detail=f"deepest overlap {depth / UM:.3f} um (smallest clearance "
               f"{sweep.min_clearance[k] / UM:+.3f} um) at WG {math.degrees(sweep.angles[k]):.2f}"
               f" deg, FS tooth {fs_placed} against CS tooth {cs_placed}; {settings.principle} "
               f"deformation, {count} WG angles (the first {distinct} swept: the others place "
               f"the patterned teeth as one of those does); the files' FS tooth {fs_tooth} and "
               f"CS tooth space {cs_space} (the most material), each patterned around its ring"))
    figures["interference"] = {
        "angles": count, "distinct_angles": distinct, "principle": settings.principle,
        "min_clearance_um": float(sweep.min_clearance[k] / UM),
        "angle_deg": float(math.degrees(sweep.angles[k])), "fs_tooth": int(fs_placed),
        "cs_tooth": int(cs_placed), "file_fs_tooth": fs_tooth, "file_cs_space": cs_space,
        "tolerance_um": settings.tolerance / UM}


def assembly_checks(assembly, cs_step, checks: list[Check], figures: dict[str, Any]) -> None:
    """assembly.step: it holds the named products, and its circular spline is the solid of
    circular_spline.step (same volume). The deformed FS in it is a picture for a visual check
    (each tooth moved rigidly), not a part: it is not measured here."""
    from strainwave.cad.part_files import PartFileError

    name = ASSEMBLY_FILE
    products = assembly.products
    missing = [p for p in ASSEMBLY_PRODUCTS if p not in products]
    checks.append(Check(f"{name}: holds the products {', '.join(ASSEMBLY_PRODUCTS)}",
                        len(missing), 0, "products",
                        detail=f"products {list(products)}" + (f"; missing {missing}"
                                                               if missing else "")))
    figures[name] = {"products": list(products),
                     "overlap_solids": sum(p.startswith("overlap_") for p in products)}
    if "circular_spline" not in products or not cs_step.solids:
        return
    what = f"{name}: its circular_spline is the solid of circular_spline.step"
    try:
        cs = assembly.part("circular_spline", validate=False)       # the volume says it
    except PartFileError as err:
        checks.append(Check(what, 1.0, 1e-9, "ratio", detail=str(err)))
        return
    theirs = cs_step.volumes[cs_step.main]
    mine = cs.volumes[cs.main] if cs.solids else 0.0
    checks.append(Check(what, abs(mine / theirs - 1.0), 1e-9, "ratio",
                        detail=f"volume {mine:.6f} mm^3 against {theirs:.6f} mm^3, "
                               f"{len(cs.solids)} solid(s)"))


@dataclass
class PartFiles:
    """The part files of a folder, opened: the STEP files parsed (not yet translated), the
    STL meshes read, ``assembly`` None when there is no assembly.step."""

    folder: Path
    steps: dict[str, Any]
    meshes: dict[str, Any]
    assembly: Any = None


def open_part_files(folder: Path) -> PartFiles:
    """Open every part file of ``folder`` (a second or two): whatever cannot be read at all
    is refused here, before any work.

    Raises
    ------
    PartFileError
        When a file is missing, empty, truncated or not of its format.
    """
    from strainwave.cad.part_files import StepFile, read_stl

    folder = Path(folder)
    steps = {part: StepFile(folder / f"{part}.step") for part in PART_NAMES}
    meshes = {part: read_stl(folder / f"{part}.stl") for part in PART_NAMES}
    assembly = StepFile(folder / ASSEMBLY_FILE) if (folder / ASSEMBLY_FILE).exists() else None
    return PartFiles(folder=folder, steps=steps, meshes=meshes, assembly=assembly)


def verify_parts(design, expected, files: PartFiles, progress: Progress) -> VerifyResult:
    """Every check of the opened part ``files`` against ``design``, whose figures
    :func:`~strainwave.export.file_checks.design_figures` gives (``expected``), to the
    design's ``[verify]`` tolerances.

    Raises
    ------
    PartFileError
        When OCCT cannot translate a parsed STEP file into shapes (bad input: exit 2).
    """
    from .file_checks import step_checks, stl_checks

    checks: list[Check] = []
    figures: dict[str, Any] = {}
    steps, cuts = {}, {}
    for part in PART_NAMES:
        with progress.stage(f"reading {part}.step, its section and teeth"):
            steps[part] = files.steps[part].part()
            figures[f"{part}.step"] = {}
            cuts[part] = step_checks(part, steps[part], expected, design.verify, checks,
                                     figures[f"{part}.step"])
    for part in PART_NAMES:
        with progress.stage(f"{part}.stl against {part}.step"):
            figures[f"{part}.stl"] = {}
            stl_checks(part, files.meshes[part], steps[part], cuts[part], expected, checks,
                       figures[f"{part}.stl"])
    _interference_check(design, cuts, progress, checks, figures)
    if files.assembly is not None:
        with progress.stage(f"reading {ASSEMBLY_FILE}"):
            assembly_checks(files.assembly, steps["circular_spline"], checks, figures)
    return VerifyResult(design=design.name, folder=files.folder, checks=checks,
                        figures=figures, tolerances=design.verify)


def result_to_dict(result: VerifyResult) -> dict[str, Any]:
    """The ``--json`` object: every check as report.json has them, the figures, the
    tolerances (um)."""
    tol = result.tolerances
    return {"design": result.design, "parts": str(result.folder),
            "passed": not result.failed,
            "checks": [c.as_dict() for c in result.checks],
            "failed": [c.name for c in result.failed],
            "figures": result.figures,
            "tolerances_um": {"radius": tol.radius_tolerance / UM,
                              "face_width": tol.face_width_tolerance / UM,
                              "flank": tol.flank_tolerance / UM,
                              "stl_rounding": STL_ROUNDING / UM}}


def check_lines(checks: list[Check]) -> list[str]:
    """One line a check: verdict, name, figure, rule, tolerance; the detail of a failure."""
    lines = []
    for c in checks:
        lines.append(f"  {'pass' if c.passed else 'FAIL'}  {c.name}: {c.value:.6g} {c.rule} "
                     f"{c.limit:g} {c.unit}")
        if not c.passed and c.detail:
            lines.append(f"        {c.detail}")
    return lines

