"""Circle fits of CTP pieces and the circular-spline flank synthesised from them.

The paper fits the CS flank with two circular arcs joined by their common tangent:

* the CS *concave* arc (around the CS tooth-space bottom) from the CED-1 CTP of the FS convex
  arc, and
* the CS *convex* arc (the CS tooth tip) from the CED-2 CTP of the FS convex arc, which the
  paper finds nearly coincident with the CED-1 CTP of the FS concave arc.

A four-decimal fit of a short arc is ill-conditioned (errata 7): compare profiles by their
normal deviation in microns, and read fitted centres and radii together with their residual.
Signed distances are positive on the tooth-space side of the CS flank (clearance) and
negative inside the CS material.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import least_squares

from .errors import ConjugationError, DesignError
from .solver import ConjugateResult

__all__ = ["CircleFit", "fit_circle", "CSFlank", "synthesize_cs_flank", "polyline_deviation",
           "sample_cs_flank"]


@dataclass(frozen=True)
class CircleFit:
    """A geometric least-squares circle through a point set (mm; residuals in um).

    ``residual_um`` is the signed radial distance |p - c| - r of every point.
    """

    center: np.ndarray
    radius: float
    residual_um: np.ndarray

    @property
    def rms_um(self) -> float:
        return float(np.sqrt(np.mean(self.residual_um**2)))

    @property
    def max_um(self) -> float:
        return float(np.abs(self.residual_um).max())


def fit_circle(points: np.ndarray) -> CircleFit:
    """Fit a circle minimising the sum of squared geometric distances.

    Starts from the algebraic (Kasa) fit and refines with Levenberg-Marquardt.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 0.3, 50)
    >>> fit = fit_circle(np.c_[1 + 2 * np.cos(t), -1 + 2 * np.sin(t)])
    >>> [round(float(v), 9) for v in (*fit.center, fit.radius)]
    [1.0, -1.0, 2.0]
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 3:
        raise DesignError(f"a circle fit needs at least 3 points of shape (n, 2); got "
                          f"{points.shape}")
    # Centre the data: the CTP lies ~25 mm from the origin and a 17-degree arc is short.
    origin = points.mean(axis=0)
    local = points - origin
    design = np.c_[2 * local, np.ones(len(local))]
    (cx, cy, c), *_ = np.linalg.lstsq(design, (local**2).sum(axis=1), rcond=None)
    start = np.array([cx, cy, math.sqrt(max(c + cx * cx + cy * cy, 1e-30))])

    def residual(p: np.ndarray) -> np.ndarray:
        return np.hypot(local[:, 0] - p[0], local[:, 1] - p[1]) - p[2]

    def jacobian(p: np.ndarray) -> np.ndarray:
        dist = np.hypot(local[:, 0] - p[0], local[:, 1] - p[1])
        return np.c_[(p[0] - local[:, 0]) / dist, (p[1] - local[:, 1]) / dist, -np.ones(len(local))]

    sol = least_squares(residual, start, jac=jacobian, method="lm", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15)
    return CircleFit(center=sol.x[:2] + origin, radius=float(sol.x[2]),
                     residual_um=residual(sol.x) * 1e3)


@dataclass(frozen=True)
class CSFlank:
    """The synthesised CS flank (right flank of the CS tooth space in the CS frame).

    From the CS root down to its tip: the concave arc (centre ``concave.center``; the tooth
    space is inside this circle), the common tangent from ``tangent_start`` to ``tangent_end``,
    the convex arc (the CS material is inside that circle). Arc angles are polar angles about
    each centre, measured from +x, counter-clockwise, in rad.
    """

    concave: CircleFit
    convex: CircleFit
    root_point: np.ndarray
    tangent_start: np.ndarray
    tangent_end: np.ndarray
    tip_point: np.ndarray
    space_normal: np.ndarray

    @property
    def tangent_length(self) -> float:
        return float(np.hypot(*(self.tangent_end - self.tangent_start)))

    def offset(self, distance: float) -> "CSFlank":
        """The flank moved by ``distance`` mm along its normal: > 0 into the CS material
        (thinner CS teeth, more backlash), < 0 into the tooth space (thicker CS teeth).

        An exact offset: the concave radius grows and the convex radius shrinks by
        ``distance``, the tangent moves with them, and the end points move along their radii.
        """
        def moved(circle: CircleFit, change: float) -> CircleFit:
            return CircleFit(center=circle.center, radius=circle.radius + change,
                             residual_um=circle.residual_um - change * 1e3)

        def along(circle: CircleFit, point: np.ndarray, change: float) -> np.ndarray:
            direction = (point - circle.center) / circle.radius
            return point + change * direction

        shift = -distance * self.space_normal
        return CSFlank(concave=moved(self.concave, distance), convex=moved(self.convex, -distance),
                       root_point=along(self.concave, self.root_point, distance),
                       tangent_start=self.tangent_start + shift,
                       tangent_end=self.tangent_end + shift,
                       tip_point=along(self.convex, self.tip_point, -distance),
                       space_normal=self.space_normal)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Normal distance (mm) of points from the flank, > 0 on the tooth-space side."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        candidates = [
            self._arc_distance(points, self.concave, self.root_point, self.tangent_start, +1.0),
            self._line_distance(points),
            self._arc_distance(points, self.convex, self.tangent_end, self.tip_point, -1.0),
        ]
        stacked = np.stack(candidates)
        nearest = np.abs(stacked).argmin(axis=0)
        return stacked[nearest, np.arange(points.shape[0])]

    def _line_distance(self, points: np.ndarray) -> np.ndarray:
        direction = self.tangent_end - self.tangent_start
        u = np.clip((points - self.tangent_start) @ direction / (direction @ direction), 0, 1)
        foot = self.tangent_start + u[:, None] * direction
        sign = np.sign((points - foot) @ self.space_normal)
        return np.where(sign == 0, 1.0, sign) * np.hypot(*(points - foot).T)

    @staticmethod
    def _arc_distance(points: np.ndarray, circle: CircleFit, start: np.ndarray, end: np.ndarray,
                      space_inside: float) -> np.ndarray:
        """Distance to an arc from ``start`` to ``end`` (the shorter way round); off the arc's
        angular span it is the distance to the nearer end, signed by the side of the circle."""
        c = circle.center
        a0 = math.atan2(*(start - c)[::-1])
        span = math.remainder(math.atan2(*(end - c)[::-1]) - a0, 2 * math.pi)
        rel = points - c
        angle = np.remainder((np.arctan2(rel[:, 1], rel[:, 0]) - a0) * np.sign(span), 2 * math.pi)
        radial = np.hypot(rel[:, 0], rel[:, 1])
        on_arc = angle <= abs(span)
        side = space_inside * (circle.radius - radial)
        sign = np.where(side >= 0, 1.0, -1.0)
        ends = np.minimum(np.hypot(*(points - start).T), np.hypot(*(points - end).T))
        return np.where(on_arc, side, sign * ends)


def synthesize_cs_flank(result: ConjugateResult,
                        keep: Callable[[np.ndarray], np.ndarray] | None = None) -> CSFlank:
    """The paper's CS flank: fitted concave arc, common tangent, fitted convex arc.

    The concave arc is fitted to the CED-1 CTP of the FS convex arc, the convex arc to the
    CED-2 CTP of the FS convex arc. The flank starts on the concave circle at the CTP point
    farthest from the gear centre and ends on the convex circle at the nearest one.
    ``keep(points) -> bool mask`` selects the CTP points to fit, e.g. only those on the swept
    boundary (:func:`strainwave.profiles.swept.active_points`); default: all.

    Raises
    ------
    ConjugationError
        When a piece has fewer than 3 points or the two fitted circles overlap so that no
        common tangent exists.
    """
    concave_ctp = result.piece("CED-1", "convex").points
    convex_ctp = result.piece("CED-2", "convex").points
    if keep is not None:
        concave_ctp, convex_ctp = concave_ctp[keep(concave_ctp)], convex_ctp[keep(convex_ctp)]
    for name, pts in (("CED-1 convex", concave_ctp), ("CED-2 convex", convex_ctp)):
        if len(pts) < 3:
            raise ConjugationError(f"the {name} CTP piece has {len(pts)} points: the CS flank "
                              "cannot be fitted (no dual conjugation on the convex arc)")
    concave, convex = fit_circle(concave_ctp), fit_circle(convex_ctp)
    gap = concave.center - convex.center
    distance = float(np.hypot(*gap))
    radii = concave.radius + convex.radius
    if distance <= radii:
        raise ConjugationError(
            f"the fitted CS arcs overlap (centre distance {distance:.6f} mm <= radius sum "
            f"{radii:.6f} mm): they have no common tangent")
    # Line normal n (pointing into the tooth space): n . (C_concave - C_convex) = R1 + R2,
    # the concave centre R1 on the space side, the convex centre R2 on the material side.
    base = math.atan2(gap[1], gap[0])
    spread = math.acos(radii / distance)
    # Of the two internal tangents, the flank's runs from the concave arc (CS root side, far
    # from the gear centre) down to the convex arc (CS tip side).
    best = None
    for k in (1.0, -1.0):
        space_normal = np.array([math.cos(base + k * spread), math.sin(base + k * spread)])
        tangent_start = concave.center - concave.radius * space_normal
        tangent_end = convex.center + convex.radius * space_normal
        drop = float(np.hypot(*tangent_start) - np.hypot(*tangent_end))
        if best is None or drop > best[0]:
            best = (drop, space_normal, tangent_start, tangent_end)
    _, space_normal, tangent_start, tangent_end = best

    def on_circle(circle: CircleFit, point: np.ndarray) -> np.ndarray:
        direction = point - circle.center
        return circle.center + circle.radius * direction / np.hypot(*direction)

    root_point = on_circle(concave, concave_ctp[np.argmax(np.hypot(*concave_ctp.T))])
    tip_point = on_circle(convex, convex_ctp[np.argmin(np.hypot(*convex_ctp.T))])
    return CSFlank(concave=concave, convex=convex, root_point=root_point,
                   tangent_start=tangent_start, tangent_end=tangent_end, tip_point=tip_point,
                   space_normal=space_normal)


def polyline_deviation(points: np.ndarray, curve: np.ndarray, outward: np.ndarray) -> np.ndarray:
    """Signed normal distance (mm) of ``points`` from the polyline ``curve``.

    Positive on the side that ``outward`` (one direction per curve vertex, e.g. the CTP's FS
    normals) points to. Points whose foot falls beyond the ends get NaN: they do not overlap
    the curve, and an end distance would not be a normal deviation.
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    a, b = curve[:-1], curve[1:]
    d = b - a
    u = np.einsum("mnk,nk->mn", points[:, None, :] - a[None], d) / np.einsum("nk,nk->n", d, d)
    inside = (u >= 0) & (u <= 1)
    foot = a[None] + np.clip(u, 0, 1)[..., None] * d[None]
    dist = np.hypot(*(points[:, None, :] - foot).transpose(2, 0, 1))
    dist = np.where(inside, dist, np.inf)
    k = dist.argmin(axis=1)
    rows = np.arange(points.shape[0])
    best = dist[rows, k]
    side_normal = 0.5 * (outward[:-1] + outward[1:])[k]
    sign = np.sign(np.einsum("mk,mk->m", points - foot[rows, k], side_normal))
    return np.where(np.isfinite(best), np.where(sign == 0, 1.0, sign) * best, np.nan)


def sample_cs_flank(flank: CSFlank, spacing: float = 5e-5) -> np.ndarray:
    """Points along the synthesised flank from root to tip, about ``spacing`` mm apart
    (the chord sagitta at 5e-5 mm on a 0.5 mm arc is 6e-13 mm)."""
    pieces = []
    for circle, start, end in ((flank.concave, flank.root_point, flank.tangent_start),
                               (flank.convex, flank.tangent_end, flank.tip_point)):
        a0 = math.atan2(start[1] - circle.center[1], start[0] - circle.center[0])
        span = math.remainder(math.atan2(end[1] - circle.center[1], end[0] - circle.center[0])
                              - a0, 2 * math.pi)
        n = max(int(abs(span) * circle.radius / spacing), 2)
        angle = a0 + span * np.linspace(0.0, 1.0, n + 1)
        pieces.append(circle.center + circle.radius * np.c_[np.cos(angle), np.sin(angle)])
    n_line = max(int(flank.tangent_length / spacing), 2)
    line = flank.tangent_start + np.linspace(0.0, 1.0, n_line + 1)[:, None] * (
        flank.tangent_end - flank.tangent_start)
    return np.vstack([pieces[0], line[1:], pieces[1][1:]])
