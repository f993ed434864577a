"""Figures of a gear section read from a part file, tooth by tooth, against its design.

The input is a section loop of :mod:`strainwave.cad.part_files` (points on the file's own
edges); the design comes in as plain numbers and points (the DCA flank, the CTP), so every
figure measures the file, never the code that made it.

Teeth and sides, angles from +Y counter-clockwise positive:

* flexspline (FS) tooth j is centred at 2 pi j / z1; its *right* flank (x > 0 in the tooth
  frame) is its clockwise side;
* circular-spline (CS) tooth space k is centred at 2 pi k / z2 and CS tooth k lies between
  spaces k - 1 and k; the right flank of space k is a flank of CS tooth k, its left flank
  one of CS tooth k + 1.

Signed deviations (mm) are positive where the file has material the design does not
(a design point inside the file's material): a thicker tooth, less backlash.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from strainwave.profiles import GearParams
from strainwave.profiles.planar import polar_angle, rotate, segment_distance

from .check import CheckSettings, sweep_sections
from .clearance import InterferenceSweep
from .sections import FSToothOutline, cs_local_geometry

__all__ = ["UM", "STL_ROUNDING", "count_teeth", "ToothRadii", "tooth_radii", "LoopDistance",
           "distance_to_loops", "FlankDeviation", "flank_deviation", "sector", "fs_tooth_from_loop",
           "FileToothSpace", "cs_space_from_loop", "nearest_tooth", "sweep_file_sections"]

#: One micron (mm).
UM = 1e-3
#: Added to the chordal tolerance when an STL section is measured: a binary STL stores
#: float32, 2 nm at the CS outside (33.6 mm); a property of the format, not of a design.
STL_ROUNDING = 5e-6   # mm

_MIRROR = np.array([-1.0, 1.0])


def count_teeth(loop: np.ndarray, radius: float) -> int:
    """Teeth of a closed toothed loop: its crossings of the circle ``radius`` (mm), two per
    tooth (or tooth space).

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    >>> r = 10 + 0.5 * np.cos(12 * t)
    >>> count_teeth(np.c_[r * np.cos(t), r * np.sin(t)], 10.0)
    12
    """
    above = np.hypot(loop[:, 0], loop[:, 1]) > radius
    return int(np.count_nonzero(above != np.roll(above, 1))) // 2


def _sector_index(points: np.ndarray, teeth: int, offset: float) -> np.ndarray:
    """Sector of each point: k where the polar angle is nearest to 2 pi (k + offset) / teeth."""
    pitch = 2 * math.pi / teeth
    return np.remainder(np.rint(polar_angle(points) / pitch - offset), teeth).astype(int)


@dataclass(frozen=True)
class ToothRadii:
    """Per tooth (index = tooth number): the radius of the tooth tip and of the root beside it
    (mm). FS: ``tip[j]`` the largest radius in the sector of tooth j, ``root[j]`` the smallest.
    CS: ``tip[k]`` the smallest radius in the sector of CS tooth k, ``root[k]`` the largest
    in tooth space k. NaN where a sector holds no point of the loop."""

    tip: np.ndarray
    root: np.ndarray


def _per_sector(values: np.ndarray, index: np.ndarray, teeth: int, largest: bool) -> np.ndarray:
    out = np.full(teeth, -np.inf if largest else np.inf)
    (np.maximum if largest else np.minimum).at(out, index, values)
    out[~np.isfinite(out)] = np.nan
    return out


def tooth_radii(loop: np.ndarray, teeth: int, internal: bool) -> ToothRadii:
    """Tip and root radius of every tooth of a toothed loop with ``teeth`` teeth (the design's
    count: a file with another count shows in the sectors that miss their tooth).
    ``internal``: the CS (teeth pointing inwards)."""
    radius = np.hypot(loop[:, 0], loop[:, 1])
    if not internal:
        index = _sector_index(loop, teeth, 0.0)
        return ToothRadii(tip=_per_sector(radius, index, teeth, True),
                          root=_per_sector(radius, index, teeth, False))
    # CS tooth k is centred half a pitch clockwise of space k.
    tooth_index = _sector_index(loop, teeth, -0.5)
    space_index = _sector_index(loop, teeth, 0.0)
    return ToothRadii(tip=_per_sector(radius, tooth_index, teeth, False),
                      root=_per_sector(radius, space_index, teeth, True))


class LoopDistance:
    """Signed distance from points to a closed loop (n, 2; counter-clockwise, the first point
    not repeated): the segments on either side of the ``near`` nearest vertices (k-d tree),
    cyclically. Exact when the loop is sampled densely against the distances; several
    vertices, not one, because the spacing changes from edge to edge (a short edge has close
    samples, and its nearest vertex need not end the nearest segment).

    ``material_left``: the material lies left of the loop (an outer boundary) rather than
    right of it (a hole); the distance is > 0 for points inside the material.

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    >>> disc = LoopDistance(np.c_[np.cos(t), np.sin(t)], material_left=True)
    >>> np.round(disc(np.array([[0.0, 0.9], [1.2, 0.0]])), 6)
    array([ 0.1, -0.2])
    """

    def __init__(self, loop: np.ndarray, material_left: bool, near: int = 4) -> None:
        self.loop = np.asarray(loop, dtype=float)
        self.material_left = material_left
        self.near = min(near, len(self.loop))
        self.tree = cKDTree(self.loop)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        n = len(self.loop)
        _, nearest = self.tree.query(points, k=self.near)
        nearest = nearest.reshape(len(points), -1)
        best = np.full(len(points), np.inf)
        side = np.zeros(len(points))
        for start in np.hstack([(nearest - 1) % n, nearest]).T:
            a = self.loop[start]
            chord = self.loop[(start + 1) % n] - a
            gap = segment_distance(points, a, chord)
            closer = gap < best
            best = np.where(closer, gap, best)
            cross = chord[:, 0] * (points - a)[:, 1] - chord[:, 1] * (points - a)[:, 0]
            side = np.where(closer, cross, side)
        inside = (side > 0) == self.material_left
        return np.where(inside, best, -best)


def distance_to_loops(loops, points: np.ndarray) -> np.ndarray:
    """Distance (mm) from each point (n, 2) to the nearest of several closed loops: each
    point is measured against the loop that holds its nearest vertex (one k-d tree over all
    of them), so that no loop is searched for points far from it (the slow queries)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    owner = np.concatenate([np.full(len(loop), i) for i, loop in enumerate(loops)])
    _, nearest = cKDTree(np.vstack(loops)).query(points)
    gap = np.zeros(len(points))
    for i, loop in enumerate(loops):
        mine = owner[nearest] == i
        if mine.any():
            gap[mine] = np.abs(LoopDistance(loop, material_left=True)(points[mine]))
    return gap


@dataclass(frozen=True)
class FlankDeviation:
    """Signed deviation (mm) of the design's flank points from the file, per tooth (or tooth
    space) and side: ``worst[j, 0]`` the right flank, ``worst[j, 1]`` the left, each the
    deviation of largest size on that flank; ``points`` how many design points per flank."""

    worst: np.ndarray
    points: int

    def shifted(self, delta: float) -> "FlankDeviation":
        """The deviations with ``delta`` (mm) added (from a profile moved by -delta)."""
        return FlankDeviation(worst=self.worst + delta, points=self.points)

    def largest(self) -> tuple[int, int, float]:
        """(tooth, side, deviation) of the largest deviation in size (side 0 right, 1 left)."""
        j, side = np.unravel_index(int(np.argmax(np.abs(self.worst))), self.worst.shape)
        return int(j), int(side), float(self.worst[j, side])


def flank_deviation(loop: np.ndarray, material_left: bool, right_flank: np.ndarray,
                    teeth: int) -> FlankDeviation:
    """The design's right flank of tooth (or space) 0, ``right_flank`` (n, 2; the gear frame,
    tooth 0 on +Y), and its mirror image, placed at every tooth and measured against the file's
    loop by :class:`LoopDistance`."""
    flanks = np.stack([right_flank, right_flank[::-1] * _MIRROR])        # (2, n, 2)
    angles = 2 * math.pi * np.arange(teeth) / teeth
    placed = rotate(flanks[None, :, :, :], angles[:, None, None])         # (teeth, 2, n, 2)
    deviation = LoopDistance(loop, material_left)(placed.reshape(-1, 2)).reshape(teeth, 2, -1)
    pick = np.argmax(np.abs(deviation), axis=2)
    worst = np.take_along_axis(deviation, pick[..., None], axis=2)[..., 0]
    return FlankDeviation(worst=worst, points=len(right_flank))


def nearest_tooth(points: np.ndarray, teeth: int, offset: float = 0.0) -> np.ndarray:
    """Tooth (sector) number of each point (n, 2): the k whose centre 2 pi (k + offset)/teeth
    is nearest in polar angle."""
    return _sector_index(np.asarray(points, dtype=float).reshape(-1, 2), teeth, offset)


def sector(loop: np.ndarray, teeth: int, k: int) -> np.ndarray:
    """The run of the loop within +-pi/teeth of 2 pi k / teeth, in loop order, rotated back
    into the frame of sector 0."""
    pitch = 2 * math.pi / teeth
    relative = np.remainder(polar_angle(loop) - k * pitch + math.pi, 2 * math.pi) - math.pi
    inside = np.abs(relative) < pitch / 2
    if inside.all() or not inside.any():
        raise ValueError(f"sector {k} of the loop is not one run of points")
    start = int(np.flatnonzero(inside & ~np.roll(inside, 1))[0])
    rolled = np.roll(loop, -start, axis=0)
    run = rolled[:int(np.argmin(np.roll(inside, -start)))]
    return rotate(run, -k * pitch)


def _trimmed(run: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """The run from the first to the last kept point, with one neighbour on each side."""
    kept = np.flatnonzero(keep)
    return run[max(kept[0] - 1, 0):min(kept[-1] + 2, len(run))]


def fs_tooth_from_loop(loop: np.ndarray, teeth: int, tooth: int,
                       neutral_radius: float) -> FSToothOutline:
    """FS tooth ``tooth`` of the file's section loop as the 2D check takes a tooth
    (:class:`~strainwave.cad.sections.FSToothOutline`, tooth frame: origin on the
    neutral layer): ``working`` its flanks and tip above the root circle, root end to root end
    (right flank first), ``polygon`` the whole sector closed 1 mm below the root."""
    run = sector(loop, teeth, tooth)
    radius = np.hypot(run[:, 0], run[:, 1])
    working = _trimmed(run, radius > radius.min() + 1e-6)
    half = math.pi / teeth
    bottom_r = radius.min() - 1.0
    t = np.linspace(half, -half, 41)
    bottom = bottom_r * np.c_[-np.sin(t), np.cos(t)]
    lift = np.array([0.0, neutral_radius])
    return FSToothOutline(polygon=np.vstack([run, bottom]) - lift, working=working - lift)


@dataclass(frozen=True)
class FileToothSpace:
    """A CS tooth space cut from a part file, as the 2D check takes a circular spline
    (:class:`~strainwave.cad.sections.ToothSpace`): the outline of the space in the frame of
    space 0, the tooth count, and the tip and root radii of that outline (mm)."""

    space: np.ndarray
    teeth: int
    tip_radius: float
    root_radius: float


def cs_space_from_loop(loop: np.ndarray, teeth: int, space: int,
                       spacing: float = 5e-4) -> FileToothSpace:
    """CS tooth space ``space`` of the file's section loop, in the frame of space 0, from its
    left tip corner over the root to its right tip corner (the order
    :func:`~strainwave.cad.sections.cs_local_geometry` takes), every ``spacing`` mm or
    closer: that check measures distances to the chords of its tip arcs, sampled this finely,
    and to this outline's, so both must be (the points added lie on the loop's chords,
    within 0.006 um of the file's edges for 5 um chords on a 0.5 mm arc). Its tip radius is
    that of its right tip corner, its root radius the largest of its points (on the file's
    root arc)."""
    run = sector(loop, teeth, space)
    radius = np.hypot(run[:, 0], run[:, 1])
    outline = _trimmed(run, radius > radius.min() + 1e-6)[::-1]
    chords = np.hypot(*np.diff(outline, axis=0).T)
    along = np.r_[0.0, np.cumsum(chords)]
    fine = np.linspace(0.0, along[-1], max(int(np.ceil(along[-1] / spacing)), 1) + 1)
    dense = np.c_[np.interp(fine, along, outline[:, 0]), np.interp(fine, along, outline[:, 1])]
    # The loop's own points (the corners among them) stay exactly; an added point where one
    # of them is goes.
    position = np.r_[along, fine]
    order = np.argsort(position, kind="stable")
    keep = np.r_[True, np.diff(position[order]) > 1e-9]
    points = np.vstack([outline, dense])[order][keep]
    return FileToothSpace(space=points, teeth=teeth, tip_radius=float(np.hypot(*points[-1])),
                          root_radius=float(np.hypot(points[:, 0], points[:, 1]).max()))


def sweep_file_sections(gear: GearParams, settings: CheckSettings, fs_loop: np.ndarray,
                        cs_loop: np.ndarray, cs_outer_radius: float, fs_tooth: int,
                        cs_space: int, progress=None) -> InterferenceSweep:
    """The 2D clearance sweep of ``strainwave check``
    (:func:`~strainwave.cad.check.sweep_sections`) on the files' own sections: FS tooth
    ``fs_tooth`` of ``fs_loop`` and CS tooth space ``cs_space`` of ``cs_loop`` (the design's
    tooth counts), each patterned around its ring, the FS placed by the settings' model.

    One tooth and one space patterned: only the settings' distinct WG angles are swept
    (:func:`~strainwave.cad.placement.distinct_angles`; 40 of 720 for the reference gear),
    the others repeat them. The caller picks the tooth and the space that deviate most
    towards interference.
    """
    fs = fs_tooth_from_loop(fs_loop, gear.flexspline_teeth, fs_tooth, gear.neutral_radius)
    space = cs_space_from_loop(cs_loop, gear.circular_spline_teeth, cs_space)
    return sweep_sections(gear, settings, fs, cs_local_geometry(space, cs_outer_radius),
                          distinct=True, progress=progress)
