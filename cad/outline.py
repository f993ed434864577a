"""Exact 2D sections of the flexspline and circular-spline tooth rings (numpy only).

A section is one closed loop of exact :class:`Arc` and :class:`Line` segments running
counter-clockwise about the gear axis, all teeth included; :mod:`strainwave.cad.solids` turns
each segment into one B-rep edge, so the solids carry true arcs and lines.

Flexspline (FS): the DCA tooth is placed rigidly on the undeformed ring, tooth i at polar
angle 2 pi i / z1 from +Y (counter-clockwise positive): a tooth-frame point (x, y) goes to
R(2 pi i / z1) (x, r_m + y). A rigid motion keeps the convex arc, the common tangent and the
concave arc exact. The tip is closed by the arc of the tip circle through the corners A and
their mirror images, the root by the arc of the root circle through the flank ends D (see
:func:`~strainwave.cad.params.flexspline_tip_radius`).

Circular spline (CS): the synthesised flank (concave arc, common tangent, convex arc, see
:mod:`strainwave.cad.flank`) is the right flank of tooth space 0, whose axis is +Y;
space k is rotated by 2 pi k / z2. The concave arc is extended (or trimmed) to the CS root
radius and the convex arc to the CS tip radius; the space is closed by the root circle, the
teeth by the tip circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from strainwave.profiles import DCAProfile, DesignError, GearParams, ParameterError
from strainwave.profiles.fitting import CSFlank
from strainwave.profiles.planar import rotation_matrix

from .params import CircularSplineDimensions, flexspline_root_radius, flexspline_tip_radius

__all__ = ["Arc", "Line", "Segment", "ToothedOutline", "CircularSplineOutline",
           "flexspline_outline", "circular_spline_outline", "loop_area", "sample_segment"]

_TWO_PI = 2 * math.pi
#: Shortest flank-end gap (mm) accepted at a space bottom or a tooth tip: below it the root
#: or tip arc would be a sliver edge.
_MIN_LAND = 1e-3


_MIRROR = np.array([-1.0, 1.0])


@dataclass(frozen=True)
class Line:
    """A straight segment from ``start`` to ``end`` (mm)."""

    start: np.ndarray
    end: np.ndarray

    def transformed(self, rotation: np.ndarray, mirror: bool = False) -> "Line":
        """The segment mirrored (x -> -x, when ``mirror``) and then rotated."""
        m = _MIRROR if mirror else 1.0
        return Line(rotation @ (self.start * m), rotation @ (self.end * m))

    def reversed(self) -> "Line":
        return Line(self.end, self.start)

    def green(self) -> float:
        """Integral of (x dy - y dx) along the segment (twice its signed area share)."""
        return float(self.start[0] * self.end[1] - self.end[0] * self.start[1])


@dataclass(frozen=True)
class Arc:
    """A circular arc about ``center`` from ``start`` to ``end`` (mm), counter-clockwise
    when ``ccw`` (else clockwise); both points lie on the circle of ``radius``."""

    center: np.ndarray
    radius: float
    start: np.ndarray
    end: np.ndarray
    ccw: bool

    def transformed(self, rotation: np.ndarray, mirror: bool = False) -> "Arc":
        """The arc mirrored (x -> -x, reversing its sense, when ``mirror``) and then rotated."""
        m = _MIRROR if mirror else 1.0
        return Arc(rotation @ (self.center * m), self.radius, rotation @ (self.start * m),
                   rotation @ (self.end * m), self.ccw != mirror)

    def reversed(self) -> "Arc":
        return Arc(self.center, self.radius, self.end, self.start, not self.ccw)

    @property
    def sweep(self) -> float:
        """Signed swept angle (rad), > 0 counter-clockwise, in (-2 pi, 2 pi)."""
        a0 = math.atan2(*(self.start - self.center)[::-1])
        a1 = math.atan2(*(self.end - self.center)[::-1])
        span = (a1 - a0) % _TWO_PI
        return span if self.ccw else span - _TWO_PI if span > 0 else 0.0

    def green(self) -> float:
        """Integral of (x dy - y dx) along the arc, in closed form."""
        cx, cy = self.center
        a0 = math.atan2(*(self.start - self.center)[::-1])
        a1 = a0 + self.sweep
        r = self.radius
        return (r * r * (a1 - a0) + cx * r * (math.sin(a1) - math.sin(a0))
                - cy * r * (math.cos(a1) - math.cos(a0)))


Segment = Arc | Line


def loop_area(segments: tuple[Segment, ...] | list[Segment]) -> float:
    """Signed area (mm^2) enclosed by a closed loop of segments (Green's theorem; > 0 when
    the loop runs counter-clockwise)."""
    return 0.5 * sum(seg.green() for seg in segments)


def sample_segment(segment: Segment, step: float) -> np.ndarray:
    """Points along an :class:`Arc` or a :class:`Line`, ~``step`` mm apart, both ends
    included (the ends exactly)."""
    if isinstance(segment, Arc):
        a0 = math.atan2(*(segment.start - segment.center)[::-1])
        sweep = segment.sweep
        n = max(int(abs(sweep) * segment.radius / step), 1)
        t = a0 + sweep * np.linspace(0.0, 1.0, n + 1)
        points = segment.center + segment.radius * np.c_[np.cos(t), np.sin(t)]
        points[0], points[-1] = segment.start, segment.end
        return points
    n = max(int(np.hypot(*(segment.end - segment.start)) / step), 1)
    return segment.start + np.linspace(0.0, 1.0, n + 1)[:, None] * (segment.end - segment.start)


@dataclass(frozen=True)
class ToothedOutline:
    """A closed toothed loop, counter-clockwise about the gear axis.

    Attributes
    ----------
    segments : tuple of Arc and Line
        All teeth, in order; the end of each segment is the start of the next.
    teeth : int
        Number of teeth (FS) or tooth spaces (CS).
    tip_radius, root_radius : float
        Radii of the tip and root circles (mm). For the CS the tip circle is the inner one.
    """

    segments: tuple[Segment, ...]
    teeth: int
    tip_radius: float
    root_radius: float

    @property
    def area(self) -> float:
        """Area enclosed by the loop (mm^2)."""
        return loop_area(self.segments)


def flexspline_outline(gear: GearParams) -> ToothedOutline:
    """The FS tooth outline of the undeformed ring: z1 teeth, 8 segments each.

    Per tooth, counter-clockwise: right flank from the root end D up to the tip corner A
    (concave arc, common tangent, convex arc), the tip arc, the mirrored left flank down to
    its D, and the root arc to the next tooth.

    Raises
    ------
    DesignError
        When the flank is not monotone in radius from tip to root on the ring (the tip or the
        root arc would then cut the flank).

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> outline = flexspline_outline(REFERENCE_GEAR)
    >>> outline.teeth, len(outline.segments), round(outline.tip_radius, 6)
    (160, 1280, 25.590244)
    """
    profile = DCAProfile(gear.tooth)
    r_m = gear.neutral_radius
    z1 = gear.flexspline_teeth
    lift = np.array([0.0, r_m])
    samples = profile.evaluate(np.linspace(0.0, profile.length, 2001)).point + lift
    radius = np.hypot(samples[:, 0], samples[:, 1])
    if np.any(np.diff(radius) >= 0):
        raise DesignError("the FS flank does not fall monotonically in radius from tip to root "
                          "on the ring: the tip or root circle would cut it")
    a, b, c, d = (profile.point(s) + lift for s in profile.breakpoints)
    convex_centre = profile.convex_center + lift
    concave_centre = profile.concave_center + lift
    # Right flank from D up to A (the traversal direction of a counter-clockwise loop).
    right = (Arc(concave_centre, profile.concave_radius, d, c, ccw=False),
             Line(c, b),
             Arc(convex_centre, profile.convex_radius, b, a, ccw=True))
    tip_radius = flexspline_tip_radius(gear)
    root_radius = flexspline_root_radius(gear)
    identity = np.eye(2)
    left = tuple(seg.transformed(identity, mirror=True).reversed() for seg in reversed(right))
    tip = Arc(np.zeros(2), tip_radius, a, a * _MIRROR, ccw=True)
    pitch = _TWO_PI / z1
    next_root = rotation_matrix(pitch) @ d
    root = Arc(np.zeros(2), root_radius, d * _MIRROR, next_root, ccw=True)
    tooth = (*right, tip, *left, root)
    segments: list[Segment] = []
    for i in range(z1):
        rotation = rotation_matrix(i * pitch)
        segments.extend(seg.transformed(rotation) for seg in tooth)
    _close_loop(segments)
    return ToothedOutline(segments=tuple(segments), teeth=z1, tip_radius=tip_radius,
                          root_radius=root_radius)


def _close_loop(segments: list[Segment]) -> None:
    """Make every segment start exactly where the previous one ends (rotations of shared
    points can differ in the last bit)."""
    for k in range(len(segments)):
        prev, seg = segments[k - 1], segments[k]
        if not np.allclose(prev.end, seg.start, rtol=0.0, atol=1e-9):
            raise AssertionError(f"outline segments {k - 1} and {k} do not meet")
        if isinstance(seg, Arc):
            segments[k] = Arc(seg.center, seg.radius, prev.end, seg.end, seg.ccw)
        else:
            segments[k] = Line(prev.end, seg.end)


@dataclass(frozen=True)
class CircularSplineOutline(ToothedOutline):
    """The CS tooth outline and the flank it was made from.

    ``flank`` holds the right flank of space 0, root to tip: concave arc (extended or
    trimmed to the root radius), common tangent, convex arc (to the tip radius).
    """

    flank: tuple[Segment, ...] = ()


def _angle(v: np.ndarray) -> float:
    return math.atan2(v[1], v[0])


def _point_at_radius(centre: np.ndarray, radius: float, start: np.ndarray, turn: float,
                     target: float) -> tuple[np.ndarray | None, float]:
    """Walk along the circle (centre, radius) from ``start`` in the sense ``turn`` (+1 ccw,
    -1 cw) and return the first point at distance ``target`` from the origin, or None.

    Also returns the extreme distance from the origin that the walk reaches before the
    distance turns back (the walk is monotone up to there).
    """
    # |c + r u(t)|^2 = |c|^2 + r^2 + 2 r |c| cos(t - t_c): monotone between t_c and t_c + pi.
    dist_c = float(np.hypot(*centre))
    t0 = _angle(start - centre)
    t_c = _angle(centre)
    rising = math.sin(t0 - t_c) * turn < 0   # moving towards t_c: distance increases
    extreme = dist_c + radius if rising else abs(dist_c - radius)
    cos_target = (target**2 - dist_c**2 - radius**2) / (2 * radius * dist_c)
    if not -1.0 <= cos_target <= 1.0:
        return None, extreme
    offset = math.acos(cos_target)
    # The walk reaches the target at t = t_c +- offset; take the first ahead of t0 that lies
    # before the turning point of the distance.
    best = None
    for t in (t_c + offset, t_c - offset):
        ahead = ((t - t0) * turn) % _TWO_PI
        limit = ((t_c - t0) * turn) % _TWO_PI if rising else ((t_c + math.pi - t0) * turn) % _TWO_PI
        if ahead <= limit + 1e-12 and (best is None or ahead < best[0]):
            best = (ahead, t)
    if best is None:
        return None, extreme
    return centre + radius * np.array([math.cos(best[1]), math.sin(best[1])]), extreme


def circular_spline_outline(gear: GearParams, flank: CSFlank,
                            dims: CircularSplineDimensions) -> CircularSplineOutline:
    """The CS tooth outline: z2 tooth spaces from the synthesised flank, 8 segments each.

    ``dims.root_radius`` is where the concave arc is extended to; ``dims.tip_radius`` where
    the convex arc ends, by default (None) the end of the fitted flank, ``flank.tip_point``.

    Raises
    ------
    ParameterError
        Naming ``circular_spline.root_radius`` or ``circular_spline.tip_radius`` when the
        radius does not clear the FS at the major axis, when the concave (convex) arc cannot
        reach it, or when the two flanks of one space (one tooth) would cross before it.
    """
    z2 = gear.circular_spline_teeth
    fs_tip = flexspline_tip_radius(gear) + gear.radial_deformation
    fs_root = flexspline_root_radius(gear) + gear.radial_deformation
    root_r = dims.root_radius
    tip_r = dims.tip_radius if dims.tip_radius is not None else float(np.hypot(*flank.tip_point))
    start_r = float(np.hypot(*flank.tangent_start))
    end_r = float(np.hypot(*flank.tangent_end))

    key = "circular_spline.root_radius"
    if root_r <= fs_tip:
        raise ParameterError(key, root_r, f"must exceed the FS tip at the major axis, FS tip "
                             f"radius + w0 = {fs_tip:.6f} mm", "mm")
    if root_r <= start_r:
        raise ParameterError(key, root_r, f"must exceed {start_r:.6f} mm, where the CS concave "
                             "arc meets the common tangent", "mm")
    concave_turn = _turn(flank.concave.center, flank.tangent_start, flank.root_point)
    root_point, reach = _point_at_radius(flank.concave.center, flank.concave.radius,
                                         flank.tangent_start, concave_turn, root_r)
    if root_point is None:
        raise ParameterError(key, root_r, f"is beyond the CS concave arc, which reaches "
                             f"{reach:.6f} mm at most", "mm")
    if root_point[0] < _MIN_LAND / 2:
        limit = _radius_where_x_is(flank.concave.center, flank.concave.radius,
                                   flank.tangent_start, concave_turn, _MIN_LAND / 2)
        raise ParameterError(key, root_r, "the two flanks of one tooth space would cross: it "
                             f"must stay below {limit:.6f} mm", "mm")

    key = "circular_spline.tip_radius"
    if tip_r <= fs_root:
        raise ParameterError(key, tip_r, f"must exceed the FS root at the major axis, FS root "
                             f"radius + w0 = {fs_root:.6f} mm", "mm")
    if tip_r >= end_r:
        raise ParameterError(key, tip_r, f"must be below {end_r:.6f} mm, where the common "
                             "tangent meets the CS convex arc", "mm")
    convex_turn = _turn(flank.convex.center, flank.tangent_end, flank.tip_point)
    tip_point, reach = _point_at_radius(flank.convex.center, flank.convex.radius,
                                        flank.tangent_end, convex_turn, tip_r)
    if tip_point is None:
        raise ParameterError(key, tip_r, f"is beyond the CS convex arc, which comes down to "
                             f"{reach:.6f} mm at least", "mm")
    half_pitch = math.pi / z2
    # Distance of the tip point from the tooth's centre line (polar angle -pi/z2).
    tooth_axis = rotation_matrix(-half_pitch) @ np.array([0.0, 1.0])
    land = float(tooth_axis[0] * tip_point[1] - tooth_axis[1] * tip_point[0])
    if land < _MIN_LAND / 2:
        raise ParameterError(key, tip_r, "the two flanks of one CS tooth would cross: the "
                             "convex arc passes the tooth's centre line first", "mm")
    if root_r <= tip_r:
        raise ParameterError("circular_spline.root_radius", root_r,
                             f"must exceed circular_spline.tip_radius = {tip_r:.6f} mm", "mm")

    # Right flank of space 0 from the root down to the tip.
    flank_segments = (
        Arc(flank.concave.center, flank.concave.radius, root_point, flank.tangent_start,
            ccw=concave_turn < 0),
        Line(flank.tangent_start, flank.tangent_end),
        Arc(flank.convex.center, flank.convex.radius, flank.tangent_end, tip_point,
            ccw=convex_turn > 0),
    )
    identity = np.eye(2)
    # Counter-clockwise loop: right flank tip -> root, root arc, left flank root -> tip,
    # tip arc to the right flank of the next space.
    right = tuple(seg.reversed() for seg in reversed(flank_segments))
    left = tuple(seg.transformed(identity, mirror=True) for seg in flank_segments)
    root = Arc(np.zeros(2), root_r, root_point, root_point * _MIRROR, ccw=True)
    pitch = _TWO_PI / z2
    tip = Arc(np.zeros(2), tip_r, tip_point * _MIRROR, rotation_matrix(pitch) @ tip_point,
              ccw=True)
    space = (*right, root, *left, tip)
    segments: list[Segment] = []
    for k in range(z2):
        rotation = rotation_matrix(k * pitch)
        segments.extend(seg.transformed(rotation) for seg in space)
    _close_loop(segments)
    return CircularSplineOutline(segments=tuple(segments), teeth=z2, tip_radius=float(tip_r),
                                 root_radius=float(root_r), flank=flank_segments)


def _turn(centre: np.ndarray, start: np.ndarray, towards: np.ndarray) -> float:
    """+1 when going from ``start`` to ``towards`` along the circle is counter-clockwise
    (the shorter way), else -1."""
    span = math.remainder(_angle(towards - centre) - _angle(start - centre), _TWO_PI)
    return 1.0 if span > 0 else -1.0


def _radius_where_x_is(centre: np.ndarray, radius: float, start: np.ndarray, turn: float,
                       x: float) -> float:
    """Distance from the origin of the first point ahead of ``start`` on the circle whose
    abscissa is ``x`` (used to say how far the root radius may go)."""
    t0 = _angle(start - centre)
    ts = np.linspace(0.0, math.pi, 20001)
    pts = centre + radius * np.c_[np.cos(t0 + turn * ts), np.sin(t0 + turn * ts)]
    k = int(np.argmax(pts[:, 0] <= x))
    return float(np.hypot(*pts[k]))
