"""The 2D clearance check: every FS tooth in reach of the CS at a WG angle, its signed
clearance to the CS outline and the overlap areas, and the sweep of that check over a WG turn.

Per angle, every FS tooth within reach of the CS is moved into the frame of the CS tooth
space it is in and intersected (manifold3d CrossSection) with the CS material around that
space: overlap area per (FS tooth, CS tooth) pair. Its clearance is the shortest distance from
its flanks and tip to the CS outline (spaces k - 1, k, k + 1), negative (the depth) where the
two overlap. Placement: :mod:`strainwave.cad.placement`; sections:
:mod:`strainwave.cad.sections`.
"""

from __future__ import annotations

from dataclasses import dataclass

import manifold3d
import numpy as np

from strainwave.profiles import DeformationModel
from strainwave.profiles.planar import polyline_distance, rotate, signed_area

from .placement import tooth_frames
from .sections import CSLocalGeometry, FSToothOutline

__all__ = ["InterferenceSweep", "OverlapRegion", "AngleCheck", "check_angle", "sweep_2d"]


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

    def interferes(self, tolerance: float) -> bool:
        """True when some overlap is deeper than ``tolerance`` (mm)."""
        return bool(np.min(self.min_clearance) < -tolerance)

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
    result = np.full((teeth, 2), np.inf)
    for column, side in enumerate((half, ~half)):
        masked = np.where(side[None, :], coarse, np.inf)
        # The fine pass refines around the best coarse sample; a side with no coarse sample
        # within reach has none to refine around (its fine window used to fall on samples
        # 0-8 of the right flank, whichever side) and stays at inf, i.e. reach.
        near = np.isfinite(masked.min(axis=1))
        centre = coarse_index[np.argmin(masked[near], axis=1)]
        window = np.clip(centre[:, None] + np.arange(-stride, stride + 1)[None, :], 0, n - 1)
        fine = cs.distance(np.take_along_axis(local[near], window[..., None], axis=1),
                           reach).reshape(len(centre), -1)
        result[near, column] = np.minimum(fine.min(axis=1), masked[near].min(axis=1))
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
    every = tooth_frames(model, theta, all_teeth, fs_rotation)
    tips = every.place(corner)
    checked = np.hypot(tips[:, 0, 0], tips[:, 0, 1]) > cs.tip_radius - reach
    teeth, frames = all_teeth[checked], every.take(checked)
    work, polar = frames.place(fs.working), frames.polar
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
        polys = rotate(frames.take(near).place(fs.polygon), (-space[near] * cs.pitch)[:, None])
        corners_in = _inside_polygons(cs.corners, polys)
        for n in np.flatnonzero(corners_in.any(axis=1)):
            corners = cs.corners[corners_in[n]]
            depth = polyline_distance(corners, local[near[n]])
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
                    order = sorted(outline, key=lambda c: -abs(signed_area(c)))
                    regions.append(OverlapRegion(
                        fs_tooth=key[0], cs_tooth=key[1], area=float(piece.area()),
                        contours=tuple(rotate(np.asarray(c), k * cs.pitch) for c in order)))
    return AngleCheck(theta=float(theta), teeth=teeth, space=np.remainder(space, z2),
                      clearance=signed, pair_area=found,
                      cs_tooth=np.remainder(space + side, z2), regions=tuple(regions))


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
