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

from strainwave.profiles import deformation_model
from strainwave.profiles.analysis import rotate
from strainwave.profiles.swept import polar_angle

from .interference import FSToothOutline, InterferenceSweep, cs_local_geometry, sweep_2d

__all__ = ["count_teeth", "ToothRadii", "tooth_radii", "LoopDistance", "distance_to_loops",
           "FlankDeviation",
           "flank_deviation", "sector", "fs_tooth_from_loop", "cs_space_from_loop",
           "nearest_tooth", "sweep_file_sections"]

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
            a, b = self.loop[start], self.loop[(start + 1) % n]
            chord = b - a
            along = np.clip(np.einsum("ij,ij->i", points - a, chord)
                            / np.einsum("ij,ij->i", chord, chord), 0.0, 1.0)
            gap = np.hypot(*(points - a - along[:, None] * chord).T)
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
    (:class:`~strainwave.cad.interference.FSToothOutline`, tooth frame: origin on the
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


def cs_space_from_loop(loop: np.ndarray, teeth: int, space: int,
                       spacing: float = 5e-4) -> np.ndarray:
    """CS tooth space ``space`` of the file's section loop, in the frame of space 0, from its
    left tip corner over the root to its right tip corner (the order
    :func:`~strainwave.cad.interference.cs_local_geometry` takes), every ``spacing`` mm or
    closer: that check measures distances to the chords of its tip arcs, sampled this finely,
    and to this outline's, so both must be (the points added lie on the loop's chords,
    within 0.006 um of the file's edges for 5 um chords on a 0.5 mm arc)."""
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
    return np.vstack([outline, dense])[order][keep]


def sweep_file_sections(gear, principle: str, fs_loop: np.ndarray, cs_loop: np.ndarray,
                        cs_outer_radius: float, fs_tooth: int, cs_space: int,
                        angles: np.ndarray, progress=None) -> InterferenceSweep:
    """The 2D clearance sweep (:func:`~strainwave.cad.interference.sweep_2d`) on the files'
    own sections: FS tooth ``fs_tooth`` of ``fs_loop`` and CS tooth space ``cs_space`` of
    ``cs_loop`` (the design's tooth counts), each patterned around its ring, the FS placed by
    the design's deformation model (``principle``) at WG ``angles`` (rad).

    The sweep patterns one tooth and one space, so the caller picks the tooth and the space
    that deviate most towards interference.
    """
    fs = fs_tooth_from_loop(fs_loop, gear.flexspline_teeth, fs_tooth, gear.neutral_radius)
    space = cs_space_from_loop(cs_loop, gear.circular_spline_teeth, cs_space)
    cs = cs_local_geometry(space, gear.circular_spline_teeth, cs_outer_radius)
    return sweep_2d(deformation_model(gear, principle), fs, cs, np.asarray(angles, dtype=float),
                    progress=progress)
