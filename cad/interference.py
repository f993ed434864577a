"""Interference of the assembled, deformed flexspline with the circular spline.

The drive: CS fixed, WG input, FS output. At WG angle theta (counter-clockwise, rad) the FS
has turned by -theta/ratio and the WG major axis points at theta. Every FS tooth is placed by
the same deformation map the solver uses (a rigid tooth on the deformed neutral layer, exact
or approximate model), so this mesh-based check and the analytic backlash see the same
geometry.

Per angle, every FS tooth within reach of the CS is moved into the frame of the CS tooth
space it is in and intersected (manifold3d CrossSection) with the CS material around that
space: overlap area per (FS tooth, CS tooth) pair. Its clearance is the shortest distance from
its flanks and tip to the CS outline (spaces k - 1, k, k + 1), negative (the depth) where the
two overlap. :func:`interference_check` adds the 3D overlap volume on the meshes of the
exported parts (:mod:`strainwave.cad.mesh_check`) at a few angles.

Indexing: FS tooth j sits at the undeformed angle 2 pi j / z1 on the FS; CS tooth space k is
centred at the polar angle 2 pi k / z2 (k = 0 on +Y); CS tooth k lies between space k and
space k - 1 (clockwise of space k). Angles from +Y, counter-clockwise positive.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import manifold3d
import numpy as np

from strainwave.profiles import DeformationModel, GearParams
from strainwave.profiles.analysis import PolylineDistance, rotate
from strainwave.profiles.deformation import to_cs_frame
from strainwave.profiles.swept import polar_angle

from .outline import flexspline_outline

__all__ = ["FSToothOutline", "fs_tooth_outline", "CSLocalGeometry", "cs_local_geometry",
           "place_fs_teeth", "AngleCheck", "check_angle", "InterferenceSweep", "sweep_2d",
           "rotate", "sample_segment", "space_polyline", "deformed_fs_section",
           "cs_ring_section", "OverlapRegion", "VolumeCheck", "MeshSummary",
           "InterferenceReport", "interference_check"]


def _arc(radius: float, a0: float, a1: float, step: float, center=(0.0, 0.0)) -> np.ndarray:
    """Arc points from polar angle a0 to a1 (from +Y, counter-clockwise, rad), ~``step`` mm."""
    n = max(int(abs(a1 - a0) * radius / step), 1)
    t = np.linspace(a0, a1, n + 1)
    return np.asarray(center) + radius * np.c_[-np.sin(t), np.cos(t)]


def _ccw(poly: np.ndarray) -> np.ndarray:
    x, y = poly[:, 0], poly[:, 1]
    area = float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return poly if area > 0 else poly[::-1]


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
    root_right = _arc(root, -half, float(polar_angle(working[0])), step)[:-1]
    root_left = _arc(root, float(polar_angle(working[-1])), half, step)[1:]
    bottom = _arc(root - 1.0, half, -half, 10 * step)
    lift = np.array([0.0, gear.neutral_radius])
    polygon = _ccw(np.vstack([root_right, working, root_left, bottom]) - lift)
    return FSToothOutline(polygon=polygon, working=working - lift)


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


def cs_local_geometry(space: np.ndarray, teeth: int, outer_radius: float,
                      step: float = 5e-3, dense_step: float = 5e-4) -> CSLocalGeometry:
    """Build the CS around space 0 from the outline of one tooth space.

    ``space``: the outline of CS tooth space 0 (centred on +Y), from its left tip corner over
    the root to its right tip corner, sampled every ``dense_step`` mm or finer (distances are
    to its chords: the sagitta of 0.5 um chords on a 0.5 mm arc is 6e-8 um); the patch for
    the booleans uses every ``step`` mm of it.
    """
    pitch = 2 * math.pi / teeth
    tip_radius = float(np.hypot(*space[-1]))
    root_radius = float(np.max(np.hypot(space[:, 0], space[:, 1])))
    right_corner = polar_angle(space[-1])            # < 0
    pieces = []
    for k in (1, 0, -1):                        # counter-clockwise to clockwise
        pieces.append(rotate(space, k * pitch))
        if k > -1:
            a0 = right_corner + k * pitch
            a1 = -right_corner + (k - 1) * pitch
            pieces.append(_arc(tip_radius, a0, a1, dense_step)[1:-1])
    boundary = np.vstack(pieces)
    # The patch: from the root middle of space +1, clockwise along the outline to the root
    # middle of space -1, then back outside at the outer radius.
    mid = int(np.argmin(np.abs(space[:, 0])))            # the root middle, on +Y
    n = len(space)
    start, stop = mid, len(boundary) - (n - mid)
    spacing = float(np.median(np.hypot(*np.diff(space, axis=0).T)))
    coarse = boundary[start:stop + 1][:: max(int(step / spacing), 1)]
    outer = _arc(outer_radius, -pitch, pitch, 20 * step)
    polygon = _ccw(np.vstack([coarse, outer]))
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


def place_fs_teeth(model: DeformationModel, theta: float, teeth: np.ndarray,
                   points: np.ndarray, fs_rotation: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Tooth-frame ``points`` of FS teeth ``teeth`` at WG angle ``theta``, in the CS frame.

    Returns the placed points (len(teeth), n, 2) and each tooth's polar angle. Tooth j is at
    phi = 2 pi j / z1 - theta / ratio - theta from the major axis. The solver's frame puts the
    major axis at -phi_H (phi_H = (z1/z2) phi), so the placement is turned by theta + phi_H;
    the neutral curve repeats every pi, and a tooth in the other lobe is placed as its image
    at phi - pi turned by pi more. ``fs_rotation`` turns the FS off its assembled
    position (rad, counter-clockwise; a negative control).
    """
    gear = model.gear
    z1 = gear.flexspline_teeth
    phi = (2 * math.pi * np.asarray(teeth) / z1 + fs_rotation - theta / gear.reduction_ratio
           - theta)
    phi = np.remainder(phi + math.pi / 2, 2 * math.pi) - math.pi / 2      # [-pi/2, 3pi/2)
    lobe = np.where(phi >= math.pi / 2, math.pi, 0.0)
    base = phi - lobe
    q = model.q_of_phi(base)
    kin = model.kinematics(q)
    # The neutral curve and its tooth placement are symmetric under a half turn: a tooth in the
    # other lobe is its image at base, turned by pi.
    turn = theta + gear.teeth_ratio * base + lobe
    placed = rotate(to_cs_frame(model.kinematics(q[:, None]), points[None, :, :]), turn[:, None])
    return placed, kin.delta_phi + turn


@dataclass(frozen=True)
class InterferenceSweep:
    """A 2D sweep (angles in rad, lengths in mm, areas in mm^2).

    ``overlap_area[a]``: total overlap at angle a; ``pair_area[a]``: {(FS tooth, CS tooth):
    area} of the overlapping pairs; ``min_clearance[a]``: the smallest signed clearance over
    the checked teeth (< 0: depth of the deepest overlap), reached by the pair
    ``clearance_pair[a]`` = (FS tooth, CS tooth).
    """

    angles: np.ndarray
    overlap_area: np.ndarray
    min_clearance: np.ndarray
    clearance_pair: list[tuple[int, int]]
    pair_area: list[dict[tuple[int, int], float]]
    teeth_checked: np.ndarray

    @property
    def worst_index(self) -> int:
        """Angle index of the largest overlap area, or of the smallest clearance if none."""
        if np.any(self.overlap_area > 0):
            return int(np.argmax(self.overlap_area))
        return int(np.argmin(self.min_clearance))


def _inside_polygons(points: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Even-odd test of a few points (m, 2) against each of many polygons (t, n, 2) with the
    same vertex count: (t, m) booleans."""
    a, b = polygons, np.roll(polygons, -1, axis=1)
    px, py = points[None, :, None, 0], points[None, :, None, 1]
    ay, by = a[:, None, :, 1], b[:, None, :, 1]
    crosses = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, None, :, 0] + (py - ay) * (b[:, None, :, 0] - a[:, None, :, 0]) / (by - ay)
    return np.count_nonzero(crosses & (px < x_at), axis=2) % 2 == 1


def _polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Shortest distance from each of a few points to a polyline (all segments)."""
    a, d = polyline[:-1], np.diff(polyline, axis=0)
    rel = points[:, None, :] - a[None]
    u = np.clip(np.einsum("pnk,nk->pn", rel, d) / np.einsum("nk,nk->n", d, d), 0.0, 1.0)
    gap = rel - u[..., None] * d[None]
    return np.hypot(gap[..., 0], gap[..., 1]).min(axis=1)


def _tooth_distances(cs: CSLocalGeometry, local: np.ndarray, reach: float,
                     stride: int = 8) -> np.ndarray:
    """Shortest distance of each tooth's working outline (teeth, n, 2) to the CS outline,
    per half of the outline: (teeth, 2), column 0 the right half (first n // 2 samples, the
    flank facing CS tooth k of space k), column 1 the left half (facing CS tooth k + 1).

    Every ``stride``-th sample first; then, per tooth, the samples within one stride of the
    best coarse sample on each half: the minimum lies there unless two minima differ by less
    than the coarse sampling error.
    """
    teeth, n, _ = local.shape
    coarse_index = np.r_[np.arange(0, n, stride), n - 1]
    coarse_points = local[:, coarse_index]
    # Samples below the CS tip circle by more than ``reach`` are farther than reach from the
    # CS outline: no need to ask.
    low = np.hypot(coarse_points[..., 0], coarse_points[..., 1]) < cs.tip_radius - reach
    coarse = np.full(low.shape, np.inf)
    coarse[~low] = cs.distance(coarse_points[~low], reach)
    half = coarse_index < n // 2
    result = np.empty((teeth, 2))
    for column, side in enumerate((half, ~half)):
        masked = np.where(side[None, :], coarse, np.inf)
        centre = coarse_index[np.argmin(masked, axis=1)]
        window = np.clip(centre[:, None] + np.arange(-stride, stride + 1)[None, :], 0, n - 1)
        fine = cs.distance(np.take_along_axis(local, window[..., None], axis=1),
                           reach).reshape(teeth, -1)
        result[:, column] = np.minimum(fine.min(axis=1), masked.min(axis=1))
    return result


@dataclass(frozen=True)
class OverlapRegion:
    """One overlap of an FS tooth with a CS tooth at one WG angle: its area (mm^2) and its
    outline in the CS frame (mm), ``contours[0]`` the outside, any others holes."""

    fs_tooth: int
    cs_tooth: int
    area: float
    contours: tuple[np.ndarray, ...]


@dataclass(frozen=True)
class AngleCheck:
    """The FS teeth checked at one WG angle: their signed clearances (mm, < 0 overlap depth),
    the CS tooth space each sits in, the CS tooth on which its clearance is reached, and the
    overlap areas (mm^2) of the overlapping (FS tooth, CS tooth) pairs; ``regions`` holds the
    overlap outlines when :func:`check_angle` was asked for them."""

    theta: float
    teeth: np.ndarray
    space: np.ndarray
    clearance: np.ndarray
    pair_area: dict[tuple[int, int], float]
    cs_tooth: np.ndarray
    regions: tuple[OverlapRegion, ...] = ()


def check_angle(model: DeformationModel, fs: FSToothOutline, cs: CSLocalGeometry,
                theta: float, reach: float = 0.02, area_depth: float = 2.5e-4,
                fs_rotation: float = 0.0, keep_regions: bool = False) -> AngleCheck:
    """Clearance of every FS tooth within reach of the CS, and the overlaps, at WG angle theta.

    A tooth is checked when its tip corner reaches within ``reach`` mm of the CS tip circle.
    Its clearance is the distance from its sampled flanks and tip to the CS outline, negative
    when a sample lies inside the CS material or a CS tip corner inside the tooth. Where that
    depth exceeds ``area_depth`` (default 0.25 um, half the default interference tolerance)
    the exact overlap is computed (manifold3d boolean) and attributed to the CS tooth it lies
    on; shallower overlaps count in the clearance but not in the areas (a 0.25 um sliver along
    a 0.3 mm flank is below 1e-4 mm^2). Clearances above ``reach`` are reported as ``reach``.
    A smooth overlap between two samples (5 um apart) that holds no sample is at most 0.01 um
    deep on the reference flanks. ``keep_regions``: also return the overlap outlines.
    """
    z1, z2 = model.gear.flexspline_teeth, model.gear.circular_spline_teeth
    all_teeth = np.arange(z1)
    corner = fs.working[np.argmax(fs.working[:, 1])][None, :]
    tips, _ = place_fs_teeth(model, theta, all_teeth, corner, fs_rotation)
    teeth = all_teeth[np.hypot(tips[:, 0, 0], tips[:, 0, 1]) > cs.tip_radius - reach]
    work, polar = place_fs_teeth(model, theta, teeth, fs.working, fs_rotation)
    space = np.rint(polar / cs.pitch).astype(int)
    local = rotate(work, (-space * cs.pitch)[:, None])
    # Per side of the tooth (0: right half, facing CS tooth k; 1: left, facing k + 1).
    by_side = np.minimum(_tooth_distances(cs, local, reach), reach)
    signed, side = by_side.min(axis=1), by_side.argmin(axis=1)
    found: dict[tuple[int, int], float] = {}
    regions: list[OverlapRegion] = []
    near = np.flatnonzero(signed < reach)
    if near.size:
        # Depth of samples inside the CS material, all teeth in one distance query.
        inside = cs.inside_material(local[near])
        rows, cols = np.nonzero(inside)
        if rows.size:
            deepest = np.zeros((near.size, 2))
            np.maximum.at(deepest, (rows, (cols >= local.shape[1] // 2).astype(int)),
                          cs.distance(local[near][rows, cols]))
            hit = inside.any(axis=1)
            signed[near[hit]] = -deepest[hit].max(axis=1)
            side[near[hit]] = deepest[hit].argmax(axis=1)
        # CS tip corners inside a tooth (a corner can dig in between two samples); a corner
        # right of the space axis belongs to CS tooth k.
        polys = rotate(place_fs_teeth(model, theta, teeth[near], fs.polygon, fs_rotation)[0],
                       (-space[near] * cs.pitch)[:, None])
        corners_in = _inside_polygons(cs.corners, polys)
        for n in np.flatnonzero(corners_in.any(axis=1)):
            corners = cs.corners[corners_in[n]]
            depth = _polyline_distance(corners, local[near[n]])
            deepest_corner = int(np.argmax(depth))
            if -depth[deepest_corner] < signed[near[n]]:
                signed[near[n]] = -float(depth[deepest_corner])
                side[near[n]] = 0 if corners[deepest_corner, 0] > 0 else 1
        for n in np.flatnonzero(signed[near] < -area_depth):
            i, k = near[n], int(space[near[n]])
            overlap = manifold3d.CrossSection([polys[n]]) ^ cs.patch
            for piece in overlap.decompose():
                outline = piece.to_polygons()
                if not outline or piece.area() <= 0:
                    continue
                cx = float(np.mean(np.vstack(outline)[:, 0]))
                key = (int(teeth[i]), (k if cx > 0 else k + 1) % z2)
                found[key] = found.get(key, 0.0) + piece.area()
                if keep_regions:
                    # Outside first: the contour of the largest area.
                    order = sorted(outline, key=lambda c: -abs(_signed_area(c)))
                    regions.append(OverlapRegion(
                        fs_tooth=key[0], cs_tooth=key[1], area=float(piece.area()),
                        contours=tuple(rotate(np.asarray(c), k * cs.pitch) for c in order)))
    return AngleCheck(theta=float(theta), teeth=teeth, space=np.remainder(space, z2),
                      clearance=signed, pair_area=found,
                      cs_tooth=np.remainder(space + side, z2), regions=tuple(regions))


def _signed_area(poly: np.ndarray) -> float:
    x, y = np.asarray(poly)[:, 0], np.asarray(poly)[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def sweep_2d(model: DeformationModel, fs: FSToothOutline, cs: CSLocalGeometry,
             angles: np.ndarray, reach: float = 0.02, area_depth: float = 2.5e-4,
             progress=None, fs_rotation: float = 0.0) -> InterferenceSweep:
    """:func:`check_angle` at every WG angle of ``angles`` (rad); ``progress(done, total)`` is
    called after each angle when given."""
    angles = np.asarray(angles, dtype=float)
    total = np.zeros(len(angles))
    clearance = np.full(len(angles), reach)
    pairs: list[tuple[int, int]] = []
    pair_area: list[dict[tuple[int, int], float]] = []
    checked = np.zeros(len(angles), dtype=int)
    for a, theta in enumerate(angles):
        result = check_angle(model, fs, cs, float(theta), reach, area_depth, fs_rotation)
        checked[a] = result.teeth.size
        m = int(np.argmin(result.clearance))
        clearance[a] = result.clearance[m]
        pairs.append((int(result.teeth[m]), int(result.cs_tooth[m])))
        pair_area.append(result.pair_area)
        total[a] = sum(result.pair_area.values())
        if progress is not None:
            progress(a + 1, len(angles))
    return InterferenceSweep(angles=angles, overlap_area=total, min_clearance=clearance,
                             clearance_pair=pairs, pair_area=pair_area, teeth_checked=checked)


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
    polys = place_fs_teeth(model, theta, np.arange(z1), fs.polygon, fs_rotation)[0]
    teeth = manifold3d.CrossSection.batch_boolean(
        [manifold3d.CrossSection([p]) for p in polys], manifold3d.OpType.Add)
    # Bore points: material points on the bore circle, every ``step`` mm.
    n = max(int(2 * math.pi * bore_radius / step), 3 * z1)
    undeformed = 2 * math.pi * np.arange(n) / n
    depth = bore_radius - gear.neutral_radius            # < 0: below the neutral layer
    bore = place_fs_teeth_points(model, theta, undeformed + fs_rotation, np.array([0.0, depth]))
    return teeth - manifold3d.CrossSection([_ccw(bore)])


def place_fs_teeth_points(model: DeformationModel, theta: float, angles: np.ndarray,
                          point: np.ndarray) -> np.ndarray:
    """One tooth-frame point carried by the deformation at many undeformed FS angles
    (rad, FS-fixed, as 2 pi j / z1 for tooth j): shape (len(angles), 2)."""
    z1 = model.gear.flexspline_teeth
    return place_fs_teeth(model, theta, np.asarray(angles) * z1 / (2 * math.pi),
                          point[None, :])[0][:, 0, :]


def cs_ring_section(space: np.ndarray, teeth: int, outer_radius: float,
                    step: float = 5e-3) -> manifold3d.CrossSection:
    """The whole CS ring (all tooth spaces, outer circle) as one CrossSection."""
    spacing = float(np.median(np.hypot(*np.diff(space, axis=0).T)))
    space = np.vstack([space[:-1][:: max(int(step / spacing), 1)], space[-1:]])
    pitch = 2 * math.pi / teeth
    tip_radius = float(np.hypot(*space[-1]))
    right_corner = polar_angle(space[-1])
    loop = []
    for k in range(teeth):                         # clockwise: k = 0, -1, -2, ...
        loop.append(rotate(space, -k * pitch))
        a0 = right_corner - k * pitch
        loop.append(_arc(tip_radius, a0, -right_corner - (k + 1) * pitch, step)[1:-1])
    inner = _ccw(np.vstack(loop))
    outer = _arc(outer_radius, 0.0, 2 * math.pi, 20 * step)[:-1]
    return manifold3d.CrossSection([_ccw(outer), inner[::-1]])


def sample_segment(segment, step: float) -> np.ndarray:
    """Points along an :class:`~strainwave.cad.outline.Arc` or ``Line``, ~``step`` mm apart,
    both ends included."""
    if hasattr(segment, "radius"):
        a0 = math.atan2(*(segment.start - segment.center)[::-1])
        sweep = segment.sweep
        n = max(int(abs(sweep) * segment.radius / step), 1)
        t = a0 + sweep * np.linspace(0.0, 1.0, n + 1)
        points = segment.center + segment.radius * np.c_[np.cos(t), np.sin(t)]
        points[0], points[-1] = segment.start, segment.end
        return points
    n = max(int(np.hypot(*(segment.end - segment.start)) / step), 1)
    return segment.start + np.linspace(0.0, 1.0, n + 1)[:, None] * (segment.end - segment.start)


def space_polyline(flank_segments, root_radius: float, step: float = 5e-4) -> np.ndarray:
    """The outline of CS tooth space 0 from its left tip corner over the root to its right
    tip corner, from the right flank's segments (root to tip) of the CS outline."""
    flank = np.vstack([sample_segment(seg, step)[(0 if i == 0 else 1):]
                       for i, seg in enumerate(flank_segments)])
    top = polar_angle(flank[0])                      # < 0: the flank's root end, right of +Y
    root = _arc(root_radius, 0.0, top, step)
    right = np.vstack([root, flank[1:]])
    return np.vstack([right[:0:-1] * [-1.0, 1.0], right])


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
    from strainwave.profiles import deformation_model

    from .mesh_check import manifold_volume, mesh_interference
    from .params import ExportParams

    principle = principle or check_params.principle
    volume_angles = check_params.volume_angles if volume_angles is None else volume_angles
    export_params = export_params or ExportParams()
    fs_dims = fs_params.resolve(gear)
    cs_dims = cs_params.resolve(gear, fs_dims)
    if parts is None:
        from .solids import build_parts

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

    meshes = mesh_interference(gear, fs_part, cs_part, export_params.stl_tolerance,
                               export_params.stl_angular_tolerance)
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
                          seconds=meshes.seconds)
    return InterferenceReport(principle=principle, tolerance=check_params.tolerance,
                              sweep=sweep, volume_check=volumes, face_width=width, mesh=summary,
                              model=model, fs=fs, cs=cs)
