"""The region swept by the FS tooth in the CS frame, and which CTP pieces can be CS flank.

Over a whole WG turn every FS tooth passes through every CS tooth space in the same relative
motion, so in the frame of CS tooth space #1 (the CS frame of errata 4) the swept region is
the union of the FS tooth placed at every solver parameter q in [-90, 90) deg (the other half
turn repeats it one CS pitch further). Its right boundary is what the right CS flank may be at
most: material inside the region would be cut away by the FS (errata 6).

The boundary is computed in polar form: for each radius r the most clockwise polar angle
theta_edge(r) that the right half of the tooth (tip-flat half and right flank) reaches over
all placements. Angles are polar angles from +Y, counter-clockwise positive, so the right
flank lies at theta < 0 and "inside the region" is theta > theta_edge(r).

A CTP point always lies in the closed region (the FS passes through it at its conjugate
position). Its depth is its Euclidean distance to the boundary curve. A piece whose points
lie deeper inside than the tolerance is ``undercut``: the CS cannot keep it; a piece on the
boundary is ``active``. Pieces are judged within the CS tooth's radial span only (between
its tip and root circles): below the CS tip there is no CS material to cut away.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .circle_crossings import flank_circle_crossing
from .deformation import DeformationModel, to_cs_frame
from .errors import DesignError
from .planar import polar_angle
from .solver import ConjugateResult, CTPPiece
from .tooth import DCAProfile

__all__ = ["SweptBoundary", "swept_boundary", "CSToothSpan", "PieceClass", "classify_piece",
           "classify_pieces", "ctp_flank", "CTPFlank", "UNDERCUT_TOLERANCE_MM", "active_points"]

#: A CTP point deeper than this inside the swept region is undercut (0.1 um).
UNDERCUT_TOLERANCE_MM = 1e-4

BoundarySource = Literal["tip flat", "tip corner", "convex", "tangent", "concave", "root corner"]


@dataclass(frozen=True)
class SweptBoundary:
    """Right boundary of the swept region, sampled at increasing radii.

    Attributes
    ----------
    radius : (k,) radii (mm)
    angle : (k,) theta_edge(r), the most clockwise polar angle reached (rad)
    q : (k,) solver parameter of the placement that reaches it (rad)
    s : (k,) FS arc length that reaches it (mm); -1 on the tip flat
    source : (k,) which part of the FS tooth forms the boundary there
    """

    radius: np.ndarray
    angle: np.ndarray
    q: np.ndarray
    s: np.ndarray
    source: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """Boundary points in the CS frame (mm)."""
        return np.stack([-self.radius * np.sin(self.angle), self.radius * np.cos(self.angle)], -1)

    def angle_at(self, radius: np.ndarray) -> np.ndarray:
        """theta_edge at ``radius`` (NaN outside the sampled range)."""
        return np.interp(radius, self.radius, self.angle, left=np.nan, right=np.nan)

    def depth(self, points: np.ndarray) -> np.ndarray:
        """Signed Euclidean distance (mm) from CS-frame points to the boundary curve, the
        polyline through :attr:`points`: > 0 inside the region, < 0 outside, NaN at radii
        outside the sampled range.

        Exact for that polyline: the nearest boundary point lies no farther in radius than the
        boundary point at the point's own radius, so every chord within that radial window is
        searched. Exact also near the ends of the range only if the nearest point lies inside
        it.
        """
        points = np.asarray(points, dtype=float)
        flat = points.reshape(-1, 2)
        radius = np.hypot(flat[:, 0], flat[:, 1])
        turn = polar_angle(flat) - self.angle_at(radius)      # > 0: inside the region
        known = np.isfinite(turn)
        distance = np.full(radius.shape, np.nan)
        distance[known] = _distance_to_chords(self.points, self.radius, flat[known],
                                              radius[known] * np.abs(turn[known]))
        return np.where(turn > 0, distance, -distance).reshape(points.shape[:-1])

    def runs(self, source: str, bridge: int = 3) -> list[tuple[float, float]]:
        """Radial ranges (mm) over which ``source`` forms the boundary; interruptions of fewer
        than ``bridge`` samples are bridged (near the tip corner the refined crossing
        alternates between the corner itself and the first microns of the convex arc)."""
        mask = self.source == source
        edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
        runs = [[a, b - 1] for a, b in zip(edges[::2], edges[1::2])]
        merged: list[list[int]] = []
        for run in runs:
            if merged and run[0] - merged[-1][1] <= bridge:
                merged[-1][1] = run[1]
            else:
                merged.append(run)
        return [(float(self.radius[a]), float(self.radius[b])) for a, b in merged]


def _distance_to_chords(vertices: np.ndarray, vertex_radius: np.ndarray, points: np.ndarray,
                        reach: np.ndarray) -> np.ndarray:
    """Shortest distance (mm) from each point to the polyline ``vertices`` (sampled at the
    increasing radii ``vertex_radius``), searching the chords whose radii lie within
    ``reach`` (plus one sample step, for the chord's sag) of the point's radius."""
    n = len(vertices)
    radius = np.hypot(points[:, 0], points[:, 1])
    window = reach + np.max(np.diff(vertex_radius), initial=0.0)
    first = np.clip(np.searchsorted(vertex_radius, radius - window) - 1, 0, n - 2)
    last = np.clip(np.searchsorted(vertex_radius, radius + window), 1, n - 1)
    chords = last - first
    best = np.full(len(points), np.inf)
    for j in range(int(chords.max(initial=0))):
        rows = np.flatnonzero(chords > j)
        a = vertices[first[rows] + j]
        d = vertices[first[rows] + j + 1] - a
        p = points[rows] - a
        u = np.clip(np.einsum("ij,ij->i", p, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        best[rows] = np.minimum(best[rows], np.hypot(p[:, 0] - u * d[:, 0], p[:, 1] - u * d[:, 1]))
    return best


def swept_boundary(model: DeformationModel, profile: DCAProfile, radii: np.ndarray,
                   placements: int = 721, samples: int = 600, refine_points: int = 17,
                   refine_levels: int = 3) -> SweptBoundary:
    """The right boundary of the region swept by the FS tooth over a whole WG turn.

    Parameters
    ----------
    model : the deformation model that places the tooth (exact or approximate kinematics)
    profile : the FS tooth
    radii : increasing radii (mm) at which to sample the boundary; radii that no placement
        of the tooth reaches are dropped
    placements, samples : the coarse search: a grid of the solver parameter over
        [-90, 90) deg and the flank as a polyline of ``samples`` chords
    refine_points, refine_levels : each level evaluates the exact crossing (flank by
        bisection on s, tip flat in closed form) at ``refine_points`` parameters across the two
        grid steps around the best one, and keeps the best; 3 levels of 17 shrink the step
        512-fold (0.25 deg -> 0.0005 deg). A parabola is not used: where the tip corner forms
        the boundary the minimum over q is a kink and a parabola overshoots it.
    """
    radii = np.asarray(radii, dtype=float)
    q_grid = np.linspace(-math.pi / 2, math.pi / 2, placements, endpoint=False)
    s = np.linspace(0.0, profile.length, samples)
    flank = to_cs_frame(model.kinematics(q_grid[:, None]), profile.point(s)[None, :, :])
    theta_at, _ = _flank_crossings(flank, s, radii)
    theta_at = np.minimum(theta_at, _flat_crossings(model, profile, q_grid[:, None], radii[None, :])[0])
    best = np.argmin(theta_at, axis=0)
    reached = np.isfinite(theta_at[best, np.arange(radii.size)])
    radii = radii[reached]
    q_best = q_grid[best[reached]]
    step = q_grid[1] - q_grid[0]
    offsets = np.linspace(-1.0, 1.0, refine_points)
    for _ in range(refine_levels):
        q_try = q_best[:, None] + step * offsets[None, :]
        theta, _ = _exact_crossings(model, profile, q_try, radii[:, None])
        pick = np.argmin(theta, axis=1)
        q_best = q_try[np.arange(radii.size), pick]
        step *= 2.0 / (refine_points - 1)
    theta, s_best = _exact_crossings(model, profile, q_best, radii)
    return SweptBoundary(radius=radii, angle=theta, q=q_best, s=s_best,
                         source=_sources(profile, s_best))


def _flat_crossings(model: DeformationModel, profile: DCAProfile, q: np.ndarray,
                    radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Most clockwise crossing of the tip flat with each circle, in closed form.

    The flat runs from the tip centre (0, H) to A (x_A, H): C + u d with d = R(beta) (1, 0),
    u in [0, x_A]. ``q`` and ``radii`` broadcast; returns (theta, s = -1) with +inf where the
    flat does not reach the radius.
    """
    kin = model.kinematics(q)
    tip_a = profile.point(0.0)
    centre = to_cs_frame(kin, np.array([0.0, tip_a[1]]))
    dx, dy = np.cos(kin.beta), np.sin(kin.beta)
    cd = centre[..., 0] * dx + centre[..., 1] * dy
    disc = cd**2 - (centre[..., 0] ** 2 + centre[..., 1] ** 2) + radii**2
    root = np.sqrt(np.where(disc >= 0, disc, 0.0))
    theta = np.full(np.broadcast(q, radii).shape, np.inf)
    for u in (-cd - root, -cd + root):
        valid = (disc >= 0) & (u >= 0) & (u <= tip_a[0])
        u = np.where(valid, u, 0.0)
        pts = np.stack([centre[..., 0] + u * dx, centre[..., 1] + u * dy], -1)
        theta = np.minimum(theta, np.where(valid, polar_angle(pts), np.inf))
    return theta, np.full(theta.shape, -1.0)


def _exact_crossings(model: DeformationModel, profile: DCAProfile, q: np.ndarray,
                     radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Most clockwise point of the right half of the tooth at each radius, per (q, radius).

    The flank crossing in closed form (:func:`~strainwave.profiles.circle_crossings.
    flank_circle_crossing`: it agrees with 52 bisection halvings to 1e-11 um, 13 times
    faster). Returns (theta, s) with s = -1 on the tip flat.
    """
    q, radii = np.broadcast_arrays(np.asarray(q, dtype=float), np.asarray(radii, dtype=float))
    kin = model.kinematics(q)
    s_cross = flank_circle_crossing(profile, kin, radii)
    on_flank = np.isfinite(s_cross)
    pts = to_cs_frame(kin, profile.point(np.where(on_flank, s_cross, 0.0).ravel())
                      .reshape(s_cross.shape + (2,)))
    theta = np.where(on_flank, polar_angle(pts), np.inf)
    flat_theta, flat_s = _flat_crossings(model, profile, q, radii)
    use_flat = flat_theta < theta
    return np.where(use_flat, flat_theta, theta), np.where(use_flat, flat_s, s_cross)


def _flank_crossings(flank: np.ndarray, s: np.ndarray,
                     radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Polar angle and arc length where each placed flank (placements, samples, 2) crosses
    each circle of ``radii``: the chord that brackets the radius, intersected exactly.

    The radius falls monotonically along the flank from A to D (checked); +inf / NaN where a
    placement does not reach a radius.
    """
    r = np.hypot(flank[..., 0], flank[..., 1])
    if np.any(np.diff(r, axis=1) >= 0):
        raise ValueError("the placed flank is not monotone in radius from tip to root; the "
                         "polar swept-boundary construction does not apply to this design")
    placements = flank.shape[0]
    theta_at = np.full((placements, radii.size), np.inf)
    s_at = np.full((placements, radii.size), np.nan)
    for j in range(placements):
        rj = r[j, ::-1]                       # increasing, D -> A
        k = np.searchsorted(rj, radii)        # rj[k-1] < radius <= rj[k]
        inside = (k > 0) & (k < rj.size)
        k = k[inside]
        n = rj.size
        a = flank[j, n - 1 - k]               # radius rj[k], the chord end nearer A
        b = flank[j, n - k]                   # radius rj[k - 1], nearer D
        # chord from b (radius rj[k-1]) to a (radius rj[k]); |b + t (a - b)| = radius
        d = a - b
        bd = np.einsum("ik,ik->i", b, d)
        dd = np.einsum("ik,ik->i", d, d)
        bb = np.einsum("ik,ik->i", b, b)
        rad = radii[inside]
        t = (-bd + np.sqrt(np.maximum(bd**2 - dd * (bb - rad**2), 0.0))) / dd
        pts = b + t[:, None] * d
        theta_at[j, inside] = polar_angle(pts)
        sa, sb = s[n - 1 - k], s[n - k]
        s_at[j, inside] = sb + t * (sa - sb)
    return theta_at, s_at


def _sources(profile: DCAProfile, s: np.ndarray) -> np.ndarray:
    length = profile.length
    corner = 1e-3 * length   # within 0.1 % of the flank length of A or D: formed by the corner
    names = np.array(["convex", "tangent", "concave"], dtype=object)[
        profile.segment_index(np.clip(np.nan_to_num(s, nan=0.0), 0, length))]
    names = names.astype(object)
    names[s < 0] = "tip flat"
    names[(s >= 0) & (s <= corner)] = "tip corner"
    names[s >= length - corner] = "root corner"
    names[np.isnan(s)] = "none"
    return names


@dataclass(frozen=True)
class CSToothSpan:
    """The radial span of the CS tooth (mm), from its tip circle up to its root circle: only
    there has the CS material, so only there can the FS cut a CTP point away (below the tip a
    CTP point is not part of the CS at all). ``root_radius`` may be inf: no upper limit.

    Raises
    ------
    DesignError
        When the tip radius is not positive and below the root radius.
    """

    tip_radius: float
    root_radius: float = math.inf

    def __post_init__(self) -> None:
        if not 0.0 < self.tip_radius < self.root_radius:
            raise DesignError(f"the CS tooth's tip radius {self.tip_radius:.6f} mm must lie "
                              f"below its root radius {self.root_radius:.6f} mm")

    def contains(self, radius: np.ndarray) -> np.ndarray:
        """True for radii (mm) within the span, its ends included."""
        return (radius >= self.tip_radius) & (radius <= self.root_radius)


@dataclass(frozen=True)
class PieceClass:
    """Classification of one CTP piece against the swept region, within the CS tooth's span.

    ``status`` is ``active`` (every point in the span within the tolerance of the boundary),
    ``undercut`` (some point in the span deeper inside: the FS would cut it away),
    ``outside`` (no point undercut, some farther than the tolerance outside the region: never
    so for a CTP, whose points the FS touches, but possible for any other curve) or
    ``off span`` (no point in the span; depths and share NaN). Depths in um, the Euclidean
    distance to the swept boundary (> 0 inside); ``undercut_fraction`` is the share of the
    ``points_in_span`` that are undercut, ``undercut_radius_mm`` their radial range.
    """

    domain: str
    segment: str
    status: Literal["active", "undercut", "outside", "off span"]
    max_depth_um: float
    min_depth_um: float
    undercut_fraction: float
    undercut_radius_mm: tuple[float, float] | None
    points: int
    points_in_span: int


def classify_piece(boundary: SweptBoundary, domain: str, segment: str, points: np.ndarray,
                   span: CSToothSpan, tolerance: float = UNDERCUT_TOLERANCE_MM) -> PieceClass:
    """Classify CS-frame points (one CTP piece, or any curve) against the swept region,
    judging only the points within ``span``."""
    radius = np.hypot(points[:, 0], points[:, 1])
    in_span = span.contains(radius)
    depth = np.full(radius.shape, np.nan)
    depth[in_span] = boundary.depth(points[in_span])
    known = np.isfinite(depth)
    if in_span.any() and not known.any():
        raise ValueError(f"{domain} {segment}: no point lies within the swept boundary's radii")
    if not known.any():
        return PieceClass(domain=domain, segment=segment, status="off span",
                          max_depth_um=math.nan, min_depth_um=math.nan,
                          undercut_fraction=math.nan, undercut_radius_mm=None,
                          points=len(points), points_in_span=0)
    deep = known & (depth > tolerance)
    status = ("undercut" if deep.any()
              else "active" if np.all(depth[known] >= -tolerance) else "outside")
    return PieceClass(
        domain=domain, segment=segment, status=status,
        max_depth_um=float(depth[known].max() * 1e3), min_depth_um=float(depth[known].min() * 1e3),
        undercut_fraction=float(deep.sum() / known.sum()),
        undercut_radius_mm=(float(radius[deep].min()), float(radius[deep].max())) if deep.any() else None,
        points=len(points), points_in_span=int(known.sum()),
    )


def classify_pieces(result: ConjugateResult, boundary: SweptBoundary, span: CSToothSpan,
                    tolerance: float = UNDERCUT_TOLERANCE_MM) -> list[PieceClass]:
    """Every non-empty CTP piece of ``result`` (domain x segment) against ``boundary``,
    within the CS tooth's ``span``."""
    return [classify_piece(boundary, d.name, p.segment, p.points, span, tolerance)
            for d in result.domains for p in d.pieces if p.size]


@dataclass(frozen=True)
class CTPFlank:
    """A CS flank made of CTP points themselves (not fitted arcs): at each radius the most
    clockwise of the given pieces, i.e. the envelope that the CS can keep."""

    radius: np.ndarray
    angle: np.ndarray

    @property
    def points(self) -> np.ndarray:
        return np.stack([-self.radius * np.sin(self.angle), self.radius * np.cos(self.angle)], -1)


def ctp_flank(pieces: list[CTPPiece], radii: np.ndarray) -> CTPFlank:
    """Combine CTP pieces into one flank sampled at ``radii`` (outside every piece: dropped)."""
    radii = np.asarray(radii, dtype=float)
    angle = np.full(radii.size, np.inf)
    for piece in pieces:
        r = np.hypot(piece.points[:, 0], piece.points[:, 1])
        order = np.argsort(r)
        inside = (radii >= r[order][0]) & (radii <= r[order][-1])
        angle[inside] = np.minimum(angle[inside],
                                   np.interp(radii[inside], r[order], polar_angle(piece.points)[order]))
    keep = np.isfinite(angle)
    return CTPFlank(radius=radii[keep], angle=angle[keep])


def active_points(boundary: SweptBoundary, tolerance: float = UNDERCUT_TOLERANCE_MM):
    """A ``keep`` mask function for :func:`strainwave.profiles.fitting.synthesize_cs_flank`:
    True for points no deeper than ``tolerance`` inside the swept region."""

    def keep(points: np.ndarray) -> np.ndarray:
        depth = boundary.depth(points)
        return np.isfinite(depth) & (depth <= tolerance)

    return keep
