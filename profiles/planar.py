"""Plane geometry shared by the math and the CAD layers (numpy and scipy only).

Conventions of the CS frame (errata 4): x2 to the right, y2 along the axis of CS tooth space
#1; a *polar angle* is measured from +Y, counter-clockwise positive, so the right flank of a
tooth space lies at negative polar angles. Lengths in mm, angles in rad. A polygon is an
(n, 2) array of its vertices, closed implicitly (the last vertex joins the first); a polyline
is open.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["rotate", "rotation_matrix", "polar_angle", "arc_points", "signed_area",
           "counter_clockwise", "inside_polygon", "segment_distance", "polyline_distance",
           "PolylineDistance"]


def rotate(points: np.ndarray, angle: float | np.ndarray) -> np.ndarray:
    """Rotate points (..., 2) counter-clockwise by ``angle`` (rad) about the origin; the
    angle broadcasts against the leading axes of ``points``.

    Examples
    --------
    >>> rotate(np.array([1.0, 0.0]), math.pi / 2).round(12)
    array([0., 1.])
    """
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    x, y = points[..., 0:1], points[..., 1:2]
    return np.concatenate([c * x - s * y, s * x + c * y], axis=-1)


def rotation_matrix(angle: float) -> np.ndarray:
    """The 2 x 2 matrix of a counter-clockwise rotation by ``angle`` (rad), for ``R @ p``
    on single points and the exact segments of a section (:func:`rotate` turns arrays)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def polar_angle(points: np.ndarray) -> np.ndarray:
    """Polar angle of points (..., 2) from +Y, counter-clockwise positive (rad, in
    (-pi, pi]).

    Examples
    --------
    >>> polar_angle(np.array([[-1.0, 1.0], [-1.0, 0.0], [1.0, 1.0]])) / math.pi
    array([ 0.25,  0.5 , -0.25])
    """
    return np.arctan2(-points[..., 0], points[..., 1])


def arc_points(radius: float, start: float, end: float, step: float,
               center: tuple[float, float] | np.ndarray = (0.0, 0.0)) -> np.ndarray:
    """Points of the circle (``center``, ``radius``) from polar angle ``start`` to ``end``
    (rad, from +Y as :func:`polar_angle`), both ends included, about ``step`` mm apart."""
    n = max(int(abs(end - start) * radius / step), 1)
    t = np.linspace(start, end, n + 1)
    return np.asarray(center) + radius * np.c_[-np.sin(t), np.cos(t)]


def signed_area(polygon: np.ndarray) -> float:
    """Area (mm^2) of a polygon by the shoelace formula: > 0 counter-clockwise, < 0
    clockwise, 0 for fewer than three vertices.

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    >>> signed_area(square), signed_area(square[::-1]), signed_area(square[:2])
    (2.0, -2.0, 0.0)
    """
    polygon = np.asarray(polygon, dtype=float)
    if len(polygon) < 3:
        return 0.0
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def counter_clockwise(polygon: np.ndarray) -> np.ndarray:
    """The polygon with its vertices in counter-clockwise order (reversed if clockwise)."""
    return polygon if signed_area(polygon) > 0 else polygon[::-1]


def inside_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd test of points (..., 2) against one polygon (n, 2): True inside.

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    >>> inside_polygon(np.array([[1.0, 0.5], [3.0, 0.5]]), square)
    array([ True, False])
    """
    points = np.asarray(points, dtype=float)
    a, b = polygon, np.roll(polygon, -1, axis=0)
    px, py = points[..., None, 0], points[..., None, 1]
    crosses = (a[:, 1] > py) != (b[:, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return np.count_nonzero(crosses & (px < x_at), axis=-1) % 2 == 1


def segment_distance(points: np.ndarray, start: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Distance from points to the segments ``start`` + u ``direction``, u in [0, 1]; the
    three arrays (..., 2) broadcast against each other."""
    rel = points - start
    u = np.clip(np.sum(rel * direction, axis=-1) / np.sum(direction * direction, axis=-1),
                0.0, 1.0)
    gap = rel - u[..., None] * direction
    return np.hypot(gap[..., 0], gap[..., 1])


def polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Shortest distance from each of a few points (m, 2) to a polyline (n, 2), over all of
    its segments (m x n work: :class:`PolylineDistance` for many points)."""
    start, direction = polyline[:-1], np.diff(polyline, axis=0)
    return segment_distance(points[:, None, :], start[None], direction[None]).min(axis=1)


class PolylineDistance:
    """Shortest distance from points to a polyline: the nearest vertex (k-d tree), then the
    two segments beside it (exact for a polyline sampled densely against the distances)."""

    def __init__(self, polyline: np.ndarray) -> None:
        self.points = np.asarray(polyline, dtype=float)
        self.tree = cKDTree(self.points)

    def __call__(self, points: np.ndarray, bound: float = np.inf) -> np.ndarray:
        """Distances (mm); inf for points farther than ``bound`` from every vertex (such
        queries are also the slow ones: a k-d tree of a curve searches long for far points)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        gap_to_vertex, k = self.tree.query(points, distance_upper_bound=bound)
        far = ~np.isfinite(gap_to_vertex)
        n = len(self.points)
        k = np.where(far, 0, k)
        best = np.full(len(points), np.inf)
        for first in (np.clip(k - 1, 0, n - 2), np.clip(k, 0, n - 2)):
            start = self.points[first]
            best = np.minimum(best, segment_distance(points, start,
                                                     self.points[first + 1] - start))
        return np.where(far, np.inf, best)
