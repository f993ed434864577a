"""The whole ``strainwave build`` pipeline for one design, written into one folder.

Stages (each shown by :class:`~strainwave.export.progress.Progress`):

0. (:func:`prepare_build`, before any output and before the CAD kernel) solve both
   principles and fit their CS flanks to the active CTP points, once per build; lay out the
   parts (the CS from the exact principle's fit, moved by ``circular_spline.flank_offset``);
1. in the main process, the CAD kernel: the flexspline and circular-spline solids, STEP, STL
   (one mesh per part, the one the 3D check uses) and BREP of both parts, their mid-face
   sections as DXF, ``cs_flank_points.csv``, ``assembly.step`` and ``assembly.FCStd``, the
   topology checks of every solid written;
2. meanwhile in a worker process (:mod:`strainwave.export.build_jobs`): the 2D interference
   sweep over one WG turn, the meshing analysis of the fits (CEDs, swept region, backlash of
   every tooth, tooth #1 trajectory) and the envelope method's cross-check, the CSV tables
   and PNG plots, then the 3D check on the part meshes and the STL read-back with
   ``parts.png``;
3. ``interference.csv``, ``report.json`` and ``report.html``.

:func:`build_design` writes into a folder the caller provides (an empty staging folder: the
command makes the set atomic). ``report.json`` holds only figures that depend on the design,
so two runs of one design give the same file; run times go to ``build.log``.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .progress import Progress
from .report import Check
from .staging import interrupts_held

__all__ = ["BuildResult", "PreparedBuild", "prepare_build", "build_design", "FILE_DESCRIPTIONS"]

#: Every file a build writes, with what it holds (the order of the report's file list).
FILE_DESCRIPTIONS: dict[str, str] = {
    "report.html": "this page",
    "report.json": "every input and computed figure with units, every check",
    "flexspline.step": "flexspline solid, undeformed as machined (AP214, mm)",
    "circular_spline.step": "circular spline solid (AP214, mm)",
    "flexspline.stl": "flexspline mesh (binary STL, mm)",
    "circular_spline.stl": "circular spline mesh (binary STL, mm)",
    "flexspline.brep": "flexspline solid, OCCT's own lossless format (FreeCAD, CadQuery)",
    "circular_spline.brep": "circular spline solid, OCCT's own lossless format",
    "flexspline_section.dxf": "flexspline mid-face section: exact arcs and lines (mm)",
    "circular_spline_section.dxf": "circular spline mid-face section: exact arcs and lines "
                                   "(mm)",
    "cs_flank_points.csv": "nominal points and unit normals on one CS and one FS flank, with "
                           "the tolerance each came from",
    "assembly.FCStd": "FreeCAD document: CS, FS deformed at the worst WG angle, red overlaps, "
                      "the FS at 12 more WG angles (hidden)",
    "assembly.step": "CS and the FS deformed at the worst WG angle, overlaps as red solids "
                     "(FreeCAD: turn STEP compound merge off)",
    "interference.csv": "interference sweep per WG angle: overlap area and volume, smallest "
                        "clearance, worst tooth pair",
    "ctp_exact.csv": "every conjugate point, exact principle (CS frame)",
    "ctp_approximate.csv": "every conjugate point, approximate principle (CS frame)",
    "backlash.csv": "normal and circumferential backlash of every tooth in mesh",
    "trajectory.csv": "motion of FS tooth #1 through its CS tooth space",
    "ced.png": "conjugate existent domains",
    "ctp.png": "conjugate tooth profiles and the fitted CS flank",
    "trajectory.png": "motion trajectory of FS tooth #1",
    "backlash.png": "backlash of every tooth in mesh",
    "clearance.png": "interference sweep: clearance and overlap against the WG angle",
    "parts.png": "pictures of the two parts (from the STL files)",
    "build.log": "stage times of this run",
}

_FIGURES = (("ced.png", "Conjugate existent domains CED-1 and CED-2, both principles"),
            ("ctp.png", "CS conjugate tooth profiles and the fitted CS flank"),
            ("trajectory.png", "Motion trajectory of FS tooth #1 and its clearance"),
            ("backlash.png", "Backlash of every tooth in mesh"),
            ("clearance.png", "Interference sweep over one WG turn"),
            ("parts.png", "The two parts, from the exported STL files"))


@dataclass
class BuildResult:
    """What a build wrote and found: the report data, its checks and the parts."""

    report: dict[str, Any]
    checks: list[Check]
    files: list[str]
    parts: Any
    interference: Any
    stage_seconds: list[tuple[str, float]] = field(default_factory=list)

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]


def _drop_seconds(data: Any) -> Any:
    """The data without run times (so that report.json depends on the design only)."""
    if isinstance(data, dict):
        return {k: _drop_seconds(v) for k, v in data.items() if k != "seconds"}
    if isinstance(data, list):
        return [_drop_seconds(v) for v in data]
    return data


def _part_dict(part, solid: dict[str, Any], stl: dict[str, Any]) -> dict[str, Any]:
    outline = part.outline
    return {"teeth": outline.teeth, "tip_radius_mm": outline.tip_radius,
            "root_radius_mm": outline.root_radius, "face_width_mm": part.face_width,
            "section_area_mm2": part.section_area,
            "volume_mm3": solid["volume"], "expected_volume_mm3": part.expected_volume,
            "valid_solid": solid["valid"], "stl": stl}


@dataclass(frozen=True)
class PreparedBuild:
    """A design checked for everything that can refuse it, before any output and before the
    CAD kernel loads: both principles solved and their CS flanks fitted (once per build),
    and the layout the parts are made from (the exact principle's fit, moved by the flank
    offset, extended to the CS radii)."""

    design: Any
    fits: dict[str, Any]
    layout: Any


def prepare_build(design) -> PreparedBuild:
    """Solve and fit both principles and lay out the parts of ``design`` (well under a
    second for the reference gear; no CAD kernel).

    Raises
    ------
    DesignError
        When a solution fails or a flank cannot be fitted.
    ParameterError
        When a part dimension does not fit the gear or the flank.
    """
    from strainwave.cad.flank import BUILT_PRINCIPLE
    from strainwave.cad.layout import drive_layout
    from strainwave.profiles.flank import fit_principles

    fits = fit_principles(design.gear, design.solver)
    layout = drive_layout(design.gear, fits[BUILT_PRINCIPLE], design.flexspline,
                          design.circular_spline)
    return PreparedBuild(design=design, fits=fits, layout=layout)


def build_design(prepared: PreparedBuild, folder: Path, progress: Progress) -> BuildResult:
    """Run every stage for a prepared design and write all outputs into ``folder``.

    The main process makes the solids, their files and the assembly (the CAD kernel); a
    worker process (:mod:`strainwave.export.workers`) meanwhile runs the meshing analysis,
    the tables and plots, the 2D sweep, the 3D check on the part meshes and the STL read-back
    (:mod:`strainwave.export.build_jobs`), and returns their figures.

    Raises
    ------
    DesignError
        When the design cannot be built (the caller turns it into exit 2).
    OSError
        When a file cannot be written.
    """
    from strainwave.cad.check import CheckSettings, InterferenceReport

    from . import build_jobs
    from .design import design_to_mapping, design_units, tooth_in_both_units
    from .interference_files import check_to_dict, interference_verdict
    from .workers import worker_pool

    folder = Path(folder)
    design, layout = prepared.design, prepared.layout
    gear = design.gear
    settings = CheckSettings.of(design.check, design.export)
    tolerance, angular = design.export.stl_tolerance, design.export.stl_angular_tolerance

    def collect(job):
        figures = job.result()
        progress.ran_elsewhere(figures.stages)
        return figures

    with worker_pool() as pool:
        # The sweep first: the assembly waits for its worst angle.
        sweep_job = pool.submit(build_jobs.sweep_job, layout, settings, folder)
        analysis_job = pool.submit(build_jobs.analysis_job, design, prepared.fits, folder)
        with progress.stage("loading the CAD kernel"), interrupts_held():
            from strainwave.cad.meshing import mesh_part
            from strainwave.cad.solids import DriveParts, build_circular_spline, build_flexspline

            from .cad_files import write_brep, write_step, write_stl
            from .flank_points import write_flank_points_csv
            from .interference_files import write_interference_assembly, write_interference_csv
            from .section_dxf import write_part_sections
            from .solid_checks import build_topology_checks
        with progress.stage(f"building the flexspline ({design.flexspline.shape}, "
                            f"{gear.flexspline_teeth} teeth)"):
            flexspline = build_flexspline(gear, layout.flexspline)
        with progress.stage(f"building the circular spline ({gear.circular_spline_teeth} "
                            "teeth)"):
            circular_spline = build_circular_spline(layout)
        parts = DriveParts(layout=layout, flexspline=flexspline, circular_spline=circular_spline)
        meshes, meshing_seconds = {}, 0.0
        for part in parts:
            with progress.stage(f"writing {part.name}.step"):
                write_step(part.solid, folder / f"{part.name}.step", part.name)
            with progress.stage(f"meshing and writing {part.name}.stl "
                                f"({tolerance * 1e3:g} um chordal)"):
                started = time.perf_counter()
                # One mesh per part: the STL file's triangles are the 3D check's.
                meshed = mesh_part(part.solid, tolerance, angular)
                write_stl(meshed, folder / f"{part.name}.stl")
                meshes[part.name] = meshed.triangles()
                meshing_seconds += time.perf_counter() - started
        with progress.stage("writing the BREP files, the section DXF files and "
                            "cs_flank_points.csv"):
            for part in parts:
                write_brep(part.solid, folder / f"{part.name}.brep")
            write_part_sections(folder, flexspline, circular_spline, layout.flexspline,
                                layout.circular_spline)
            write_flank_points_csv(folder / "cs_flank_points.csv", layout.flank.segments,
                                   layout.flank.fit.flank, flexspline.outline.segments[:3],
                                   layout.flank.offset)
        sweep = collect(sweep_job).sweep
        volume_job = pool.submit(build_jobs.volume_job, layout, settings, sweep,
                                 meshes["flexspline"], meshes["circular_spline"],
                                 meshing_seconds)
        pictures_job = pool.submit(build_jobs.pictures_job, folder,
                                   {part.name: part.face_width for part in parts},
                                   design.name, tolerance, angular)
        with progress.stage("writing assembly.step and assembly.FCStd (the FS deformed at the "
                            "worst WG angle)"):
            assembly = write_interference_assembly(parts, settings, sweep,
                                                   folder / "assembly.step",
                                                   document=folder / "assembly.FCStd",
                                                   name=design.name)
        with progress.stage("checking the solids"):
            # OCCT computes the volume on every call: once per part. A built part is one
            # valid solid: build_flexspline and build_circular_spline refuse any other.
            solids = {part.name: {"volume": float(part.solid.volume), "valid": True}
                      for part in parts}
            topology = build_topology_checks(parts, assembly.solids,
                                             layout.circular_spline.bolt_holes)
        volumes = collect(volume_job)
        check = InterferenceReport(layout=layout, settings=settings, sweep=sweep,
                                   volume_check=volumes.volume_check, mesh=volumes.mesh)
        with progress.stage("writing interference.csv"):
            write_interference_csv(check, folder / "interference.csv")
        analysis = collect(analysis_job)
        stl = collect(pictures_job).stl

    checks = list(analysis.method_checks)
    for part in parts:
        volume = solids[part.name]["volume"]
        checks.append(Check(f"{part.name}: one valid solid", int(solids[part.name]["valid"]),
                            1, "solids", at_least=True))
        checks.append(Check(f"{part.name}: B-rep volume against the closed form",
                            abs(volume / part.expected_volume - 1.0), 1e-6, "ratio",
                            detail=f"{volume:.4f} mm^3 vs {part.expected_volume:.4f} mm^3"))
        mesh = stl[part.name]
        checks.append(Check(f"{part.name}: STL is watertight", int(mesh["watertight"]), 1,
                            "meshes", at_least=True, detail=f"{mesh['triangles']} triangles"))
        checks.append(Check(f"{part.name}: STL volume against the B-rep",
                            abs(mesh["volume_mm3"] / volume - 1.0), 1e-3, "ratio",
                            detail="facets inside the arcs by at most the chordal tolerance"))
    checks += topology
    checks.append(interference_verdict(check))
    checks = analysis.analysis_checks + checks
    files = sorted(p.name for p in folder.iterdir()) + ["report.json", "report.html",
                                                         "build.log"]
    report = _drop_seconds({
        "design": design_to_mapping(design),
        "design_units": design_units(design_to_mapping(design)),
        "tooth": tooth_in_both_units(design.gear),
        "units": {"length": "mm", "angle": "deg", "clearance": "um", "area": "mm^2",
                  "volume": "mm^3"},
        "solve": analysis.solutions,
        "methods": analysis.methods,
        "meshing": analysis.meshing,
        "parts": {part.name: _part_dict(part, solids[part.name], stl[part.name])
                  for part in parts},
        "interference": check_to_dict(check),
        "checks": [c.as_dict() for c in checks],
        "files": [{"name": name, "description": FILE_DESCRIPTIONS.get(name, "")}
                  for name in sorted(set(files), key=_file_order)],
    })
    with progress.stage("writing report.json and report.html"):
        _write_json(report, folder / "report.json")
        from .report import render_html

        images = [(folder / name, caption) for name, caption in _FIGURES
                  if (folder / name).exists()]
        links = [(f["name"], f["description"]) for f in report["files"]
                 if f["name"] != "report.html"]
        page = render_html(report, images, links, f"strainwave: {design.name}")
        (folder / "report.html").write_text(page, encoding="utf-8")
    return BuildResult(report=report, checks=checks, files=[f["name"] for f in report["files"]],
                       parts=parts, interference=check, stage_seconds=list(progress.stages))


def _file_order(name: str) -> int:
    order = list(FILE_DESCRIPTIONS)
    return order.index(name) if name in order else len(order)


def _write_json(data: dict[str, Any], path: Path) -> None:
    path.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")


def write_build_log(stages: list[tuple[str, float]], total: float, path: Path) -> None:
    """``build.log``: the time of every stage of the run (s)."""
    lines = [f"{seconds:8.2f} s  {text}" for text, seconds in stages]
    lines.append(f"{total:8.2f} s  total")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
