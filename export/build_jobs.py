"""The jobs of ``strainwave build`` that need no CAD kernel, run by the build's worker process
(:mod:`strainwave.export.workers`) while the main process makes the solids.

Each job is a plain function of picklable inputs: it writes its files into the build folder
and returns its figures (plain data, never CAD shapes) and the stages it ran with their
times, which the build shows and logs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .progress import StageTimes

__all__ = ["AnalysisFigures", "analysis_job", "SweepFigures", "sweep_job", "VolumeFigures",
           "volume_job", "PictureFigures", "pictures_job"]


@dataclass(frozen=True)
class AnalysisFigures:
    """report.json's ``solve``, ``methods`` and ``meshing`` sections, and the checks of the
    analysis and of the envelope method's cross-check."""

    solutions: dict[str, Any]
    methods: dict[str, Any]
    meshing: dict[str, Any]
    analysis_checks: list
    method_checks: list
    stages: list[tuple[str, float]] = field(default_factory=list)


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


def analysis_job(design, fits: dict, folder: Path) -> AnalysisFigures:
    """The meshing analysis of both principles' fits of ``design``, the envelope method's
    cross-check, the CSV tables and the plots ced, ctp, trajectory and backlash."""
    from strainwave.profiles import solve

    from .analysis_report import analysis_to_dict, analyze_design
    from .plots import write_analysis_plots
    from .report import Check, analysis_checks
    from .solution import solution_to_dict
    from .tables import write_backlash_csv, write_ctp_csv, write_trajectory_csv

    folder = Path(folder)
    times = StageTimes()
    with times.stage("meshing analysis: backlash of every tooth, trajectories (6 steps)"):
        analysis = analyze_design(design, fits)
    with times.stage("cross-check: the envelope method, both principles"):
        agreement, checks = {}, []
        for principle, kinematic in analysis.results.items():
            envelope = solve(design.gear, principle, "envelope", design.solver)
            worst, mismatched = _method_agreement(kinematic, envelope)
            agreement[principle] = {"max_phi1_difference_deg": math.degrees(worst),
                                    "pieces_of_different_size": mismatched}
            checks.append(Check(f"{principle}: envelope and kinematic methods, largest "
                                "conjugate-angle difference", math.degrees(worst), 1e-9, "deg",
                                detail=f"{mismatched} CTP pieces differ in size"))
            checks.append(Check(f"{principle}: CTP pieces the two methods find differently",
                                mismatched, 0, "pieces"))
    with times.stage("writing the CSV tables"):
        for principle, result in analysis.results.items():
            write_ctp_csv(result, folder / f"ctp_{principle}.csv")
        write_backlash_csv(analysis, folder / "backlash.csv")
        write_trajectory_csv(analysis, folder / "trajectory.csv")
    with times.stage("plotting ced, ctp, trajectory and backlash"):
        write_analysis_plots(analysis, folder)
    solutions = {}
    for principle, result in analysis.results.items():
        data = solution_to_dict(result, analysis.flanks[principle])
        for domain in data["domains"]:
            for segment in domain["segments"]:
                segment.pop("ctp_mm")                 # the points are in ctp_<principle>.csv
        solutions[principle] = data
    meshing = analysis_to_dict(analysis)
    meshing.pop("trajectory")                         # per-angle data: trajectory.csv
    return AnalysisFigures(solutions=solutions, methods=agreement, meshing=meshing,
                           analysis_checks=analysis_checks(analysis), method_checks=checks,
                           stages=times.stages)


@dataclass(frozen=True)
class SweepFigures:
    """The 2D sweep of the interference check."""

    sweep: Any
    stages: list[tuple[str, float]] = field(default_factory=list)


def sweep_job(layout, settings, folder: Path) -> SweepFigures:
    """The 2D interference sweep over one WG turn and its plot, clearance.png."""
    from strainwave.cad.check import interference_sweep

    from .plots import plot_clearance

    times = StageTimes()
    with times.stage(f"interference check: 2D sweep, {settings.principle} deformation, "
                     f"{len(settings.angles)}/{len(settings.angles)} WG angles"):
        sweep = interference_sweep(layout, settings)
    with times.stage("plotting clearance"):
        plot_clearance(sweep, settings, Path(folder) / "clearance.png")
    return SweepFigures(sweep=sweep, stages=times.stages)


@dataclass(frozen=True)
class VolumeFigures:
    """The 3D half of the interference check."""

    volume_check: list
    mesh: Any
    stages: list[tuple[str, float]] = field(default_factory=list)


def volume_job(layout, settings, sweep, flexspline, circular_spline,
               meshing_seconds: float) -> VolumeFigures:
    """The 3D check on the part meshes (``flexspline``, ``circular_spline``: the
    :class:`~strainwave.cad.mesh_check.PartMesh` the STL files hold, made in
    ``meshing_seconds``)."""
    from strainwave.cad.check import MeshSummary, volume_checks
    from strainwave.cad.mesh_check import mesh_interference

    times = StageTimes()
    with times.stage(f"interference check: 3D on the part meshes at "
                     f"{settings.volume_angles} + 1 WG angles"):
        meshes = mesh_interference(layout.gear, flexspline, circular_spline, layout.band_width,
                                   settings.mesh_tolerance, settings.mesh_angular_tolerance,
                                   meshing_seconds=meshing_seconds)
        volumes = volume_checks(layout, settings, sweep, meshes)
    return VolumeFigures(volume_check=volumes, mesh=MeshSummary.of(meshes), stages=times.stages)


@dataclass(frozen=True)
class PictureFigures:
    """What the STL files say when read back, per part (report.json's ``parts.*.stl``)."""

    stl: dict[str, dict[str, Any]]
    stages: list[tuple[str, float]] = field(default_factory=list)


def _stl_triangles(path: Path) -> int:
    with path.open("rb") as handle:
        handle.seek(80)
        return int.from_bytes(handle.read(4), "little")


def pictures_job(folder: Path, face_widths: dict[str, float], design_name: str,
                 tolerance: float, angular_tolerance: float) -> PictureFigures:
    """Read both STL files back (trimesh: triangles, watertight, volume) and render the
    picture of both parts from them, parts.png."""
    import trimesh

    from .part_picture import render_parts

    folder = Path(folder)
    times = StageTimes()
    with times.stage("checking the STL files, rendering parts.png"):
        stl, meshes = {}, []
        for name in face_widths:
            path = folder / f"{name}.stl"
            mesh = trimesh.load_mesh(path)
            meshes.append(mesh)
            stl[name] = {"triangles": _stl_triangles(path),
                         "watertight": bool(mesh.is_watertight),
                         "volume_mm3": float(mesh.volume),
                         "chordal_tolerance_um": tolerance * 1e3,
                         "angular_tolerance_deg": math.degrees(angular_tolerance)}
        # The meshes just read: the picture is of the files as written, read once.
        render_parts(*meshes, folder / "parts.png", *face_widths.values(), design_name)
    return PictureFigures(stl=stl, stages=times.stages)
