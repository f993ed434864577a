"""2D sections for the interference check: sampled outlines of one FS tooth and of the CS
around a tooth space, and the whole deformed FS and CS rings as manifold3d CrossSections.

All are sampled from the exact sections the solids are made of
(:mod:`strainwave.cad.outline`), so the check sees the parts as built. CS tooth space k is
centred at the polar angle 2 pi k / z2 (k = 0 on +Y); CS tooth k lies between space k and
space k - 1 (clockwise of space k). Angles from +Y, counter-clockwise positive; mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import manifold3d
import numpy as np

from strainwave.profiles import DeformationModel, GearParams
from strainwave.profiles.planar import (PolylineDistance, arc_points, counter_clockwise,
                                        polar_angle, rotate)

from .outline import flexspline_outline, sample_segment
from .placement import ring_points, tooth_frames

__all__ = ["FSToothOutline", "fs_tooth_outline", "ToothSpace", "CSLocalGeometry",
           "cs_local_geometry", "cs_ring_section", "deformed_fs_section"]


@dataclass(frozen=True)
class FSToothOutline:
    """One FS tooth in its tooth frame (mm).

    ``polygon``: the closed tooth (root arcs to the sector edges, closed below the root);
    ``working``: left flank, tip arc and right flank, the part that can touch the CS.
    """

    polygon: np.ndarray
    working: np.ndarray


def fs_tooth_outline(gear: GearParams, step: float = 5e-3) -> FSToothOutline:
    """FS tooth 0 of the section that is built (:func:`strainwave.cad.outline.flexspline_outline`),
    in its tooth frame: the flanks and the tip arc as the solid has them, the root arcs out to
    the sector edges at +-pi/z1, closed 1 mm below the root.

    Sampled every ``step`` mm: the chord sagitta on the 0.6 mm arcs of the reference tooth is
    0.005 um.
    """
    outline = flexspline_outline(gear)
    right, tip, left = outline.segments[0:3], outline.segments[3], outline.segments[4:7]
    working = np.vstack([sample_segment(seg, step)[(0 if i == 0 else 1):]
                         for i, seg in enumerate((*right, tip, *left))])   # D -> A -> A' -> D'
    half = math.pi / gear.flexspline_teeth
    root = outline.root_radius
    root_right = arc_points(root, -half, float(polar_angle(working[0])), step)[:-1]
    root_left = arc_points(root, float(polar_angle(working[-1])), half, step)[1:]
    bottom = arc_points(root - 1.0, half, -half, 10 * step)
    lift = np.array([0.0, gear.neutral_radius])
    polygon = counter_clockwise(np.vstack([root_right, working, root_left, bottom]) - lift)
    return FSToothOutline(polygon=polygon, working=working - lift)


class ToothSpace(Protocol):
    """What the 2D check takes of a circular spline: the outline of tooth space 0 (left tip
    corner over the root to the right tip corner, densely sampled), the tooth count and the
    tip and root radii (mm). The design's :class:`~strainwave.cad.flank.CircularSplineFlank`
    is one; a space cut from a part file (``strainwave verify``) is another."""

    @property
    def space(self) -> np.ndarray: ...

    @property
    def teeth(self) -> int: ...

    @property
    def tip_radius(self) -> float: ...

    @property
    def root_radius(self) -> float: ...


@dataclass(frozen=True)
class CSLocalGeometry:
    """The CS around tooth space 0, in the CS frame.

    ``patch``: the CS material from the middle of space -1 to the middle of space +1 (CS teeth
    0 and 1), as a CrossSection; ``boundary``: the outline of spaces -1, 0, +1 joined by the
    tip arcs, and ``distance`` to it; ``tip_radius`` and ``root_radius`` of the CS.
    """

    patch: manifold3d.CrossSection
    boundary: np.ndarray
    distance: PolylineDistance
    tip_radius: float
    root_radius: float
    pitch: float
    flank_radius: np.ndarray
    flank_half_angle: np.ndarray
    corners: np.ndarray

    def inside_material(self, points: np.ndarray) -> np.ndarray:
        """True for points (in the frame of any tooth space) inside the CS material."""
        r = np.hypot(points[..., 0], points[..., 1])
        theta = polar_angle(points)
        theta = theta - np.rint(theta / self.pitch) * self.pitch     # nearest space's frame
        half = np.interp(r, self.flank_radius, self.flank_half_angle)
        return (r > self.tip_radius) & ((r >= self.root_radius) | (np.abs(theta) > half))


def cs_local_geometry(flank: ToothSpace, outer_radius: float,
                      step: float = 5e-3, dense_step: float = 5e-4) -> CSLocalGeometry:
    """Build the CS around space 0 from the flank it is made of (or a space cut from a part
    file), out to ``outer_radius``.

    The outline of tooth space 0 (``flank.space``) is sampled every 0.5 um, no coarser than
    ``dense_step`` (distances are to its chords: the sagitta of 0.5 um chords on a 0.5 mm
    arc is 6e-8 um); the patch for the booleans uses every ``step`` mm of it.
    """
    space, tip_radius, root_radius = flank.space, flank.tip_radius, flank.root_radius
    pitch = 2 * math.pi / flank.teeth
    right_corner = polar_angle(space[-1])            # < 0
    pieces = []
    for k in (1, 0, -1):                        # counter-clockwise to clockwise
        pieces.append(rotate(space, k * pitch))
        if k > -1:
            a0 = right_corner + k * pitch
            a1 = -right_corner + (k - 1) * pitch
            pieces.append(arc_points(tip_radius, a0, a1, dense_step)[1:-1])
    boundary = np.vstack(pieces)
    # The patch: from the root middle of space +1, clockwise along the outline to the root
    # middle of space -1, then back outside at the outer radius.
    mid = int(np.argmin(np.abs(space[:, 0])))            # the root middle, on +Y
    n = len(space)
    start, stop = mid, len(boundary) - (n - mid)
    spacing = float(np.median(np.hypot(*np.diff(space, axis=0).T)))
    coarse = boundary[start:stop + 1][:: max(int(step / spacing), 1)]
    outer = arc_points(outer_radius, -pitch, pitch, 20 * step)
    polygon = counter_clockwise(np.vstack([coarse, outer]))
    # Half-width of the space against the radius, along its flank (tip -> root).
    right = space[mid:]
    r_right = np.hypot(right[:, 0], right[:, 1])
    flank = r_right < root_radius - 1e-9
    order = np.argsort(r_right[flank])
    corner_points = np.vstack([rotate(np.array([space[0], space[-1]]), k * pitch)
                               for k in (-1, 0, 1)])
    return CSLocalGeometry(patch=manifold3d.CrossSection([polygon]), boundary=boundary,
                           distance=PolylineDistance(boundary), tip_radius=tip_radius,
                           root_radius=root_radius, pitch=pitch,
                           flank_radius=r_right[flank][order],
                           flank_half_angle=np.abs(polar_angle(right[flank]))[order],
                           corners=corner_points)


def deformed_fs_section(model: DeformationModel, fs: FSToothOutline, theta: float,
                        bore_radius: float, step: float = 0.05,
                        fs_rotation: float = 0.0) -> manifold3d.CrossSection:
    """The whole deformed FS ring at WG angle ``theta`` as one CrossSection (CS frame).

    The teeth are the placed tooth sectors (as the check places them); the bore is the circle
    of ``bore_radius`` carried by the same deformation (each point at its undeformed angle
    moved along the neutral-layer normal, at its depth below the neutral layer).
    """
    gear = model.gear
    z1 = gear.flexspline_teeth
    polys = tooth_frames(model, theta, np.arange(z1), fs_rotation).place(fs.polygon)
    teeth = manifold3d.CrossSection.batch_boolean(
        [manifold3d.CrossSection([p]) for p in polys], manifold3d.OpType.Add)
    # Bore points: material points on the bore circle, every ``step`` mm.
    n = max(int(2 * math.pi * bore_radius / step), 3 * z1)
    undeformed = 2 * math.pi * np.arange(n) / n
    depth = bore_radius - gear.neutral_radius            # < 0: below the neutral layer
    bore = ring_points(model, theta, undeformed + fs_rotation, np.array([0.0, depth]))
    return teeth - manifold3d.CrossSection([counter_clockwise(bore)])


def cs_ring_section(flank: ToothSpace, outer_radius: float,
                    step: float = 5e-3) -> manifold3d.CrossSection:
    """The whole CS ring (all tooth spaces, outer circle) as one CrossSection, its flanks
    sampled every ``step`` mm."""
    space, teeth, tip_radius = flank.space, flank.teeth, flank.tip_radius
    spacing = float(np.median(np.hypot(*np.diff(space, axis=0).T)))
    space = np.vstack([space[:-1][:: max(int(step / spacing), 1)], space[-1:]])
    pitch = 2 * math.pi / teeth
    right_corner = polar_angle(space[-1])
    loop = []
    for k in range(teeth):                         # clockwise: k = 0, -1, -2, ...
        loop.append(rotate(space, -k * pitch))
        a0 = right_corner - k * pitch
        loop.append(arc_points(tip_radius, a0, -right_corner - (k + 1) * pitch, step)[1:-1])
    inner = counter_clockwise(np.vstack(loop))
    outer = arc_points(outer_radius, 0.0, 2 * math.pi, 20 * step)[:-1]
    return manifold3d.CrossSection([counter_clockwise(outer), inner[::-1]])
