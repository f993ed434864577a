"""The interference check of a design: the deformed flexspline against the circular spline
over one WG turn, in 2D on the sections and in 3D on the part meshes.

The 2D sweep (:mod:`strainwave.cad.clearance`) gives the clearance of every FS tooth in mesh
and the overlap areas at every sampled WG angle; the 3D check (:mod:`strainwave.cad.mesh_check`)
intersects the part meshes at a few angles and the worst 2D one, beside the 2D area times the
width and an extruded-section comparison.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from strainwave.profiles import DeformationModel, deformation_model

from .clearance import InterferenceSweep, OverlapRegion, check_angle, sweep_2d
from .mesh_check import manifold_volume, mesh_interference
from .meshing import mesh_part
from .params import ExportParams
from .sections import (CSLocalGeometry, FSToothOutline, cs_local_geometry, cs_ring_section,
                       deformed_fs_section, fs_tooth_outline, space_polyline)
from .solids import build_parts

__all__ = ["VolumeCheck", "MeshSummary", "InterferenceReport", "interference_check"]


@dataclass(frozen=True)
class VolumeCheck:
    """The 3D overlap at one WG angle ``angle`` (rad), sweep angle ``index`` (None when the
    angle is not one of the sweep's), mm^3.

    ``overlap_volume``: the deformed FS band against the CS on the part meshes
    (:mod:`strainwave.cad.mesh_check`), split per (FS tooth, CS tooth) in ``pair_volume``;
    ``area_times_width``: the 2D check's overlap area at that angle times the band width;
    ``section_volume`` and ``section_area_times_width``: the extruded 10 um sections of the
    whole deformed FS ring and the CS ring, intersected in 3D and in 2D (every overlap,
    shallow ones included); ``seconds``: time of the part-mesh check at this angle.
    """

    angle: float
    index: int | None
    overlap_volume: float
    area_times_width: float
    section_volume: float
    section_area_times_width: float
    pair_volume: dict[tuple[int, int], float]
    seconds: float

    @property
    def relative_difference(self) -> float | None:
        """overlap_volume / area_times_width - 1, None without a 2D overlap."""
        if self.area_times_width <= 0:
            return None
        return self.overlap_volume / self.area_times_width - 1.0


@dataclass(frozen=True)
class MeshSummary:
    """The part meshes of the 3D check: triangle counts (``circular_spline``, ``flexspline``
    as the STL holds them, ``flexspline_band`` after trimming), the STL tolerances they were
    made with (mm, rad), the axial band (z from, z to; mm) and the set-up time (s)."""

    triangles: dict[str, int]
    tolerance: float
    angular_tolerance: float
    band: tuple[float, float]
    seconds: float


@dataclass(frozen=True)
class InterferenceReport:
    """The interference check of a design: the 2D sweep, its verdict against ``tolerance``
    (mm), the worst angle, and 3D overlap volumes at a few angles (mm^3) on the part meshes.

    ``model``, ``fs`` and ``cs`` are the deformation model and the 2D geometry the sweep
    used, kept so that :meth:`overlap_regions` can look at any other angle.
    """

    principle: str
    tolerance: float
    sweep: InterferenceSweep
    volume_check: list[VolumeCheck]
    face_width: float
    mesh: MeshSummary
    model: DeformationModel = field(repr=False, compare=False)
    fs: FSToothOutline = field(repr=False, compare=False)
    cs: CSLocalGeometry = field(repr=False, compare=False)

    @property
    def interference(self) -> bool:
        return bool(np.min(self.sweep.min_clearance) < -self.tolerance)

    @property
    def worst(self) -> dict:
        """The worst angle (largest overlap area, else smallest clearance) and its pair (the
        largest overlap there, else the smallest clearance); rad, mm, mm^2, mm^3."""
        a = self.sweep.worst_index
        pairs = self.sweep.pair_area[a]
        if pairs:
            (fs_tooth, cs_tooth), area = max(pairs.items(), key=lambda kv: kv[1])
        else:
            (fs_tooth, cs_tooth), area = self.sweep.clearance_pair[a], 0.0
        volume = next((row.overlap_volume for row in self.volume_check if row.index == a), None)
        return {"angle": float(self.sweep.angles[a]), "fs_tooth": int(fs_tooth),
                "cs_tooth": int(cs_tooth), "overlap_area": float(self.sweep.overlap_area[a]),
                "pair_area": float(area), "overlap_volume": volume,
                "min_clearance": float(self.sweep.min_clearance[a])}

    def overlap_regions(self, theta: float) -> tuple[OverlapRegion, ...]:
        """The overlaps (deeper than the 2D check's area depth) at WG angle ``theta`` (rad)."""
        return check_angle(self.model, self.fs, self.cs, float(theta), keep_regions=True).regions


def interference_check(gear, solver, fs_params, cs_params, check_params, angles=None,
                       principle: str | None = None, progress=None, volume_angles=None,
                       parts=None, export_params=None) -> InterferenceReport:
    """The whole check of a design.

    2D: the FS deformed by the chosen model against the CS section as built (``parts[1]``'s
    outline: active flank, flank offset, radii), swept over ``angles`` (rad; default
    ``check_params.angles`` over one WG turn). 3D at ``volume_angles`` angles spread over the
    turn plus the worst 2D angle: the part meshes (:func:`strainwave.cad.mesh_check.
    mesh_interference`, the STL tolerances of ``export_params``, default
    :class:`~strainwave.cad.params.ExportParams`) intersected, beside the 2D area times the
    width and the extruded-section comparison of :class:`VolumeCheck`.
    ``volume_angles`` defaults to ``check_params.volume_angles``.

    ``parts``: (flexspline, circular spline) :class:`~strainwave.cad.solids.PartSolid` built
    from this design, when the caller has them; built here otherwise (about 3 s).

    Raises
    ------
    DesignError
        When the flank cannot be synthesised, the parts cannot be built or meshed.
    ValueError
        When ``parts`` are not a flexspline and a circular spline.
    """
    principle = principle or check_params.principle
    volume_angles = check_params.volume_angles if volume_angles is None else volume_angles
    export_params = export_params or ExportParams()
    fs_dims = fs_params.resolve(gear)
    cs_dims = cs_params.resolve(gear, fs_dims)
    if parts is None:
        parts = build_parts(gear, solver, fs_params, cs_params)
    fs_part, cs_part = parts
    if (fs_part.name, cs_part.name) != ("flexspline", "circular_spline"):
        raise ValueError(f"parts must be (flexspline, circular_spline), not "
                         f"({fs_part.name!r}, {cs_part.name!r})")
    outline = cs_part.outline                # the section the CS solid was made from
    space = space_polyline(outline.flank, outline.root_radius)
    cs = cs_local_geometry(space, gear.circular_spline_teeth, cs_dims.outer_diameter / 2)
    fs = fs_tooth_outline(gear)
    model = deformation_model(gear, principle)
    if angles is None:
        angles = np.linspace(0.0, 2 * math.pi, check_params.angles, endpoint=False)
    sweep = sweep_2d(model, fs, cs, np.asarray(angles, dtype=float), progress=progress)

    started = time.perf_counter()
    tolerances = export_params.stl_tolerance, export_params.stl_angular_tolerance
    meshes = mesh_interference(gear, mesh_part(fs_part.solid, *tolerances).triangles(),
                               mesh_part(cs_part.solid, *tolerances).triangles(),
                               min(fs_part.face_width, cs_part.face_width), *tolerances)
    mesh_seconds = time.perf_counter() - started
    width = meshes.band[1] - meshes.band[0]
    ring_section = cs_ring_section(space, gear.circular_spline_teeth,
                                   cs_dims.outer_diameter / 2, step=0.01)
    ring = ring_section.extrude(width)
    coarse_fs = fs_tooth_outline(gear, step=0.01)
    picks = sorted({int(i) for i in np.linspace(0, len(sweep.angles), volume_angles,
                                                endpoint=False)} | {sweep.worst_index})
    volumes = []
    for i in picks:
        theta = float(sweep.angles[i])
        started = time.perf_counter()
        overlap = meshes.overlap(model, theta)
        seconds = time.perf_counter() - started
        section = deformed_fs_section(model, coarse_fs, theta, fs_dims.bore_radius)
        volumes.append(VolumeCheck(
            angle=theta, index=i, overlap_volume=overlap.volume,
            area_times_width=float(sweep.overlap_area[i] * width),
            section_volume=manifold_volume(section.extrude(width) ^ ring),
            section_area_times_width=float((section ^ ring_section).area() * width),
            pair_volume=overlap.pair_volume, seconds=seconds))
    summary = MeshSummary(triangles=dict(meshes.triangles), tolerance=meshes.tolerance,
                          angular_tolerance=meshes.angular_tolerance, band=meshes.band,
                          seconds=mesh_seconds)
    return InterferenceReport(principle=principle, tolerance=check_params.tolerance,
                              sweep=sweep, volume_check=volumes, face_width=width, mesh=summary,
                              model=model, fs=fs, cs=cs)
