"""The interference check of a design step by step, without a CAD kernel: its settings,
the 2D sweep, the 3D volumes on the part meshes, and the report that holds them.

The 2D sweep (:mod:`strainwave.cad.clearance`) gives the clearance of every FS tooth in mesh
and the overlap areas at every sampled WG angle; the 3D check (:mod:`strainwave.cad.mesh_check`)
intersects the part meshes at a few angles and the worst 2D one, beside the 2D area times the
width and an extruded-section comparison. Each step needs numpy and manifold3d only, so a
build can run it beside its CAD stages; :func:`strainwave.cad.interference.
interference_check` runs them all on built parts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from strainwave.profiles import DeformationModel, GearParams, Principle, deformation_model

from .clearance import InterferenceSweep, OverlapRegion, check_angle, sweep_2d
from .layout import DriveLayout
from .mesh_check import MeshInterference, manifold_volume
from .params import CheckParams, ExportParams
from .placement import distinct_angles
from .sections import (CSLocalGeometry, FSToothOutline, cs_local_geometry, cs_ring_section,
                       deformed_fs_section, fs_tooth_outline)

__all__ = ["CheckSettings", "VolumeCheck", "MeshSummary", "InterferenceReport",
           "interference_sweep", "sweep_sections", "overlap_regions", "volume_checks"]


@dataclass(frozen=True)
class CheckSettings:
    """How a design is checked for interference.

    Attributes
    ----------
    principle : "exact" or "approximate"
        Deformation model that places the FS teeth.
    tolerance : float
        Overlap depth (mm) beyond which the verdict is interference.
    angles : tuple of float
        WG angles of the 2D sweep (rad).
    mesh_tolerance, mesh_angular_tolerance : float
        Chordal (mm) and angular (rad) tolerance of the part meshes of the 3D check: the
        design's STL tolerances, so that the check intersects the STL files' triangles.
    volume_angles : int
        WG angles spread over the turn at which the 3D check runs, besides the worst one.
    """

    principle: Principle
    tolerance: float
    angles: tuple[float, ...]
    mesh_tolerance: float
    mesh_angular_tolerance: float
    volume_angles: int

    @classmethod
    def of(cls, check: CheckParams, export: ExportParams) -> "CheckSettings":
        """The settings of a design: ``check.angles`` WG angles evenly over one turn, the
        3D check at ``check.volume_angles`` of them, the STL tolerances of ``export``."""
        angles = np.linspace(0.0, 2 * math.pi, check.angles, endpoint=False)
        return cls(principle=check.principle, tolerance=check.tolerance,
                   angles=tuple(float(a) for a in angles),
                   mesh_tolerance=export.stl_tolerance,
                   mesh_angular_tolerance=export.stl_angular_tolerance,
                   volume_angles=check.volume_angles)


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

    @classmethod
    def of(cls, meshes: MeshInterference) -> "MeshSummary":
        return cls(triangles=dict(meshes.triangles), tolerance=meshes.tolerance,
                   angular_tolerance=meshes.angular_tolerance, band=meshes.band,
                   seconds=meshes.seconds)


@dataclass(frozen=True)
class InterferenceReport:
    """The interference check of a design: the 2D sweep, its verdict against the settings'
    tolerance (mm), the worst angle, and 3D overlap volumes at a few angles (mm^3) on the
    part meshes. ``layout`` is what the parts were made from; with the settings it gives the
    deformation model and the 2D geometry again (:meth:`overlap_regions`)."""

    layout: DriveLayout = field(repr=False, compare=False)
    settings: CheckSettings
    sweep: InterferenceSweep
    volume_check: list[VolumeCheck]
    mesh: MeshSummary

    @property
    def principle(self) -> str:
        return self.settings.principle

    @property
    def tolerance(self) -> float:
        return self.settings.tolerance

    @property
    def face_width(self) -> float:
        """The axial band both parts share (mm), the width of the 3D checks."""
        return self.mesh.band[1] - self.mesh.band[0]

    @property
    def model(self) -> DeformationModel:
        return deformation_model(self.layout.gear, self.principle)

    @property
    def interference(self) -> bool:
        return self.sweep.interferes(self.tolerance)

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
        return overlap_regions(self.layout, self.settings, theta)


def _sweep_geometry(layout: DriveLayout, settings: CheckSettings):
    """The deformation model and the 2D sections of the check."""
    outer_radius = layout.circular_spline.outer_diameter / 2
    return (deformation_model(layout.gear, settings.principle), fs_tooth_outline(layout.gear),
            cs_local_geometry(layout.flank, outer_radius))


def interference_sweep(layout: DriveLayout, settings: CheckSettings,
                       progress=None) -> InterferenceSweep:
    """The 2D check: the FS deformed by the settings' model against the CS section as built
    (the layout's flank: active-point fit, flank offset, radii) at every WG angle of the
    settings (:func:`~strainwave.cad.clearance.sweep_2d`). Numpy and manifold3d only: it
    needs no CAD kernel. ``progress(done, total)`` after each angle."""
    _, fs, cs = _sweep_geometry(layout, settings)
    return sweep_sections(layout.gear, settings, fs, cs, progress=progress)


def sweep_sections(gear: GearParams, settings: CheckSettings, fs: FSToothOutline,
                   cs: CSLocalGeometry, distinct: bool = False,
                   progress=None) -> InterferenceSweep:
    """The 2D check of one FS tooth ``fs`` and one CS tooth space ``cs``, each patterned
    around its ring, the FS placed by the settings' model at the settings' WG angles
    (:func:`~strainwave.cad.clearance.sweep_2d`): the design's sections
    (:func:`interference_sweep`) or sections cut from part files.

    ``distinct``: sweep only the first :func:`~strainwave.cad.placement.distinct_angles` of
    the angles (they must be evenly spread over one turn from 0, as
    :meth:`CheckSettings.of` makes them): every other angle places the patterned teeth as
    one of those does, so the smallest clearance, and each angle's figures up to the tooth
    numbers, are the same.

    Raises
    ------
    ValueError
        With ``distinct``, when the angles are not evenly spread over one turn from 0.
    """
    angles = np.asarray(settings.angles, dtype=float)
    if distinct:
        even = np.linspace(0.0, 2 * math.pi, len(angles), endpoint=False)
        if not np.allclose(angles, even, rtol=0.0, atol=1e-12):
            raise ValueError("the WG angles are not evenly spread over one turn from 0: "
                             "each is a distinct placement")
        angles = angles[:distinct_angles(gear, len(angles))]
    return sweep_2d(deformation_model(gear, settings.principle), fs, cs, angles,
                    progress=progress)


def overlap_regions(layout: DriveLayout, settings: CheckSettings,
                    theta: float) -> tuple[OverlapRegion, ...]:
    """The 2D overlaps at WG angle ``theta`` (rad) deeper than the check's area depth, with
    their outlines (CS frame)."""
    model, fs, cs = _sweep_geometry(layout, settings)
    return check_angle(model, fs, cs, float(theta), keep_regions=True).regions


def volume_checks(layout: DriveLayout, settings: CheckSettings, sweep: InterferenceSweep,
                  meshes: MeshInterference) -> list[VolumeCheck]:
    """The 3D check: the part meshes intersected at ``settings.volume_angles`` angles spread
    over the turn plus the worst 2D angle of ``sweep``, beside the 2D area times the band
    width and the extruded-section comparison of :class:`VolumeCheck`. Numpy and manifold3d
    only.

    Raises
    ------
    ValueError
        When ``meshes`` were not made with the settings' mesh tolerances.
    """
    if (meshes.tolerance, meshes.angular_tolerance) != (settings.mesh_tolerance,
                                                        settings.mesh_angular_tolerance):
        raise ValueError(f"the part meshes were made with {meshes.tolerance} mm / "
                         f"{meshes.angular_tolerance} rad, the settings ask for "
                         f"{settings.mesh_tolerance} mm / {settings.mesh_angular_tolerance} rad")
    model = deformation_model(layout.gear, settings.principle)
    width = meshes.band[1] - meshes.band[0]
    ring_section = cs_ring_section(layout.flank, layout.circular_spline.outer_diameter / 2,
                                   step=0.01)
    ring = ring_section.extrude(width)
    coarse_fs = fs_tooth_outline(layout.gear, step=0.01)
    picks = sorted({int(i) for i in np.linspace(0, len(sweep.angles), settings.volume_angles,
                                                endpoint=False)} | {sweep.worst_index})
    volumes = []
    for i in picks:
        theta = float(sweep.angles[i])
        started = time.perf_counter()
        overlap = meshes.overlap(model, theta)
        seconds = time.perf_counter() - started
        section = deformed_fs_section(model, coarse_fs, theta, layout.flexspline.bore_radius)
        volumes.append(VolumeCheck(
            angle=theta, index=i, overlap_volume=overlap.volume,
            area_times_width=float(sweep.overlap_area[i] * width),
            section_volume=manifold_volume(section.extrude(width) ^ ring),
            section_area_times_width=float((section ^ ring_section).area() * width),
            pair_volume=overlap.pair_volume, seconds=seconds))
    return volumes
