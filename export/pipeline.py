"""The whole ``strainwave build`` pipeline for one design, written into one folder.

Stages, in order (each shown by :class:`~strainwave.export.progress.Progress`):

1. solve both principles with both meshing methods, and the meshing analysis (CEDs, swept
   region, active CS flank fits, backlash of every tooth, tooth #1 trajectory);
2. the flexspline and circular-spline solids (the CS from the exact principle's active flank,
   moved by ``circular_spline.flank_offset``);
3. STEP and STL of both parts;
4. the interference check over one WG turn (2D sweep, 3D volumes on the part meshes) and its
   exports, ``interference.csv`` and ``assembly.step``;
5. CSV tables, PNG plots, the parts picture;
6. ``report.json`` and ``report.html``.

:func:`build_design` writes into a folder the caller provides (an empty staging folder: the
command makes the set atomic). ``report.json`` holds only figures that depend on the design,
so two runs of one design give the same file; run times go to ``build.log``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .progress import Progress
from .report import Check

__all__ = ["BuildResult", "build_design", "FILE_DESCRIPTIONS"]

#: Every file a build writes, with what it holds (the order of the report's file list).
FILE_DESCRIPTIONS: dict[str, str] = {
    "report.html": "this page",
    "report.json": "every input and computed figure with units, every check",
    "flexspline.step": "flexspline solid, undeformed as machined (AP214, mm)",
    "circular_spline.step": "circular spline solid (AP214, mm)",
    "flexspline.stl": "flexspline mesh (binary STL, mm)",
    "circular_spline.stl": "circular spline mesh (binary STL, mm)",
    "assembly.step": "CS and the FS deformed at the worst WG angle, overlaps as red solids "
                     "(open in FreeCAD)",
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
    parts: tuple[Any, Any]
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


def _method_agreement(kinematic, envelope) -> tuple[float, int]:
    """Largest conjugate-angle difference (rad) between the two meshing methods over the
    pieces both found, and how many (domain, segment) pieces differ in size."""
    worst, mismatched = 0.0, 0
    for dk, de in zip(kinematic.domains, envelope.domains):
        for pk, pe in zip(dk.pieces, de.pieces):
            if pk.size != pe.size or not np.array_equal(pk.s, pe.s):
                mismatched += 1
            elif pk.size:
                worst = max(worst, float(np.max(np.abs(pk.phi1 - pe.phi1))))
    return worst, mismatched


def _stl_triangles(path: Path) -> int:
    with path.open("rb") as handle:
        handle.seek(80)
        return int.from_bytes(handle.read(4), "little")


def _part_dict(part, solid: dict[str, Any], stl: dict[str, Any]) -> dict[str, Any]:
    outline = part.outline
    return {"teeth": outline.teeth, "tip_radius_mm": outline.tip_radius,
            "root_radius_mm": outline.root_radius, "face_width_mm": part.face_width,
            "section_area_mm2": part.section_area,
            "volume_mm3": solid["volume"], "expected_volume_mm3": part.expected_volume,
            "valid_solid": solid["valid"], "stl": stl}


def build_design(design, folder: Path, progress: Progress) -> BuildResult:
    """Run every stage for ``design`` and write all outputs into ``folder``.

    Raises
    ------
    DesignError
        When the design cannot be solved, fitted or built (the caller turns it into exit 2).
    OSError
        When a file cannot be written.
    """
    from strainwave.profiles import solve

    from .analysis_report import analysis_to_dict, analyze_design
    from .design import design_to_mapping, design_units, tooth_in_both_units
    from .solution import solution_to_dict
    from .tables import write_backlash_csv, write_ctp_csv, write_trajectory_csv

    folder = Path(folder)
    gear, solver = design.gear, design.solver
    checks: list[Check] = []

    with progress.stage("solving both principles, meshing analysis") as bar:
        analysis = analyze_design(design, progress=bar)
    with progress.stage("cross-check: the envelope method, both principles"):
        agreement = {}
        for principle, kinematic in analysis.results.items():
            envelope = solve(gear, principle, "envelope", solver)
            worst, mismatched = _method_agreement(kinematic, envelope)
            agreement[principle] = {"max_phi1_difference_deg": math.degrees(worst),
                                    "pieces_of_different_size": mismatched}
            checks.append(Check(f"{principle}: envelope and kinematic methods, largest "
                                "conjugate-angle difference", math.degrees(worst), 1e-9, "deg",
                                detail=f"{mismatched} CTP pieces differ in size"))
            checks.append(Check(f"{principle}: CTP pieces the two methods find differently",
                                mismatched, 0, "pieces"))

    with progress.stage("loading the CAD kernel"):
        from strainwave.cad.interference import interference_check
        from strainwave.cad.solids import build_circular_spline, build_flexspline

        from .cad_files import write_step, write_stl
        from .interference_files import (check_to_dict, write_interference_assembly,
                                         write_interference_csv)
    fs_dims = design.flexspline.resolve(gear)
    cs_dims = design.circular_spline.resolve(gear, fs_dims)
    flank = analysis.flanks["exact"].offset(design.circular_spline.flank_offset)
    with progress.stage(f"building the flexspline ({design.flexspline.shape}, "
                        f"{gear.flexspline_teeth} teeth)"):
        flexspline = build_flexspline(gear, fs_dims)
    with progress.stage(f"building the circular spline ({gear.circular_spline_teeth} teeth)"):
        circular_spline = build_circular_spline(gear, flank, cs_dims)
    parts = (flexspline, circular_spline)

    tolerance, angular = design.export.stl_tolerance, design.export.stl_angular_tolerance
    for part in parts:
        with progress.stage(f"writing {part.name}.step"):
            write_step(part.solid, folder / f"{part.name}.step", part.name)
        with progress.stage(f"meshing and writing {part.name}.stl "
                            f"({tolerance * 1e3:g} um chordal)"):
            write_stl(part.solid, folder / f"{part.name}.stl", tolerance, angular)

    with progress.stage(f"interference check, {design.check.principle} deformation, "
                        f"{design.check.angles} WG angles") as bar:
        check = interference_check(gear, solver, design.flexspline, design.circular_spline,
                                   design.check, progress=bar, parts=parts,
                                   export_params=design.export)
    with progress.stage("writing interference.csv and assembly.step"):
        write_interference_csv(check, folder / "interference.csv")
        write_interference_assembly(design, check, folder / "assembly.step", parts=parts)

    with progress.stage("writing the CSV tables"):
        for principle, result in analysis.results.items():
            write_ctp_csv(result, folder / f"ctp_{principle}.csv")
        write_backlash_csv(analysis, folder / "backlash.csv")
        write_trajectory_csv(analysis, folder / "trajectory.csv")
    with progress.stage("plotting ced, ctp, trajectory, backlash and clearance"):
        from .plots import plot_clearance, write_analysis_plots

        write_analysis_plots(analysis, folder)
        plot_clearance(check, folder / "clearance.png")
    with progress.stage("checking the STL files, rendering parts.png"):
        import trimesh

        from .part_picture import render_parts

        stl, meshes = {}, []
        for part in parts:
            path = folder / f"{part.name}.stl"
            mesh = trimesh.load_mesh(path)
            meshes.append(mesh)
            stl[part.name] = {"triangles": _stl_triangles(path),
                              "watertight": bool(mesh.is_watertight),
                              "volume_mm3": float(mesh.volume),
                              "chordal_tolerance_um": tolerance * 1e3,
                              "angular_tolerance_deg": math.degrees(angular)}
        # The meshes just read: the picture is of the files as written, read once.
        render_parts(*meshes, folder / "parts.png", flexspline.face_width,
                     circular_spline.face_width, design.name)

    with progress.stage("checking the solids"):
        # OCCT computes these on every call: once per part.
        solids = {part.name: {"volume": float(part.solid.volume),
                              "valid": bool(part.solid.is_valid)} for part in parts}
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
    depth_um = max(0.0, -float(np.min(check.sweep.min_clearance)) * 1e3)
    checks.append(Check(f"interference: deepest FS/CS overlap over one WG turn "
                        f"({check.principle} deformation, {len(check.sweep.angles)} angles)",
                        depth_um, check.tolerance * 1e3, "um",
                        detail="smallest signed clearance of all tooth pairs; deeper than "
                               "the tolerance is interference"))

    from .report import analysis_checks

    checks = analysis_checks(analysis) + checks
    solutions = {}
    for principle, result in analysis.results.items():
        data = solution_to_dict(result, analysis.flanks[principle])
        for domain in data["domains"]:
            for segment in domain["segments"]:
                segment.pop("ctp_mm")                 # the points are in ctp_<principle>.csv
        solutions[principle] = data
    meshing = analysis_to_dict(analysis)
    meshing.pop("trajectory")                         # per-angle data: trajectory.csv
    interference = check_to_dict(check)
    files = sorted(p.name for p in folder.iterdir()) + ["report.json", "report.html",
                                                         "build.log"]
    report = _drop_seconds({
        "design": design_to_mapping(design),
        "design_units": design_units(design_to_mapping(design)),
        "tooth": tooth_in_both_units(design.gear),
        "units": {"length": "mm", "angle": "deg", "clearance": "um", "area": "mm^2",
                  "volume": "mm^3"},
        "solve": solutions,
        "methods": agreement,
        "meshing": meshing,
        "parts": {part.name: _part_dict(part, solids[part.name], stl[part.name])
                  for part in parts},
        "interference": interference,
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
