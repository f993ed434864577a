"""The CS flank of a conjugate solution: the fit, what it was fitted to, and its polyline.

The paper fits its two-arc CS flank (:func:`strainwave.profiles.fitting.synthesize_cs_flank`)
to *all* CTP points of CED-1 convex and CED-2 convex. Some of them lie inside the region the
FS tooth sweeps (errata 6): the FS would cut that CS material away. The analysis and the
solids fit only the *active* points, those on the swept boundary to 0.1 um
(:func:`fit_active_flank`); ``strainwave solve`` reports both fits.

A :class:`FlankFit` is made once per principle and passed on: the backlash and trajectory
figures (:mod:`strainwave.profiles.analysis`), the report and the circular spline all read
the same object.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np

from .errors import ConjugationError
from .fitting import CSFlank, sample_cs_flank, synthesize_cs_flank
from .keys import PRINCIPLES
from .params import GearParams, SolverParams
from .planar import PolylineDistance, polar_angle
from .solver import ConjugateResult, solve
from .swept import UNDERCUT_TOLERANCE_MM, SweptBoundary, active_points, swept_boundary

__all__ = ["FlankCurve", "FitPoints", "FlankFit", "fit_active_flank", "fit_all_points",
           "solve_and_fit", "fit_principles"]

#: Which CTP points a fit used: all of CED-1 convex and CED-2 convex (the paper's recipe) or
#: only the active ones, on the swept boundary (the analysis and the parts).
FitPoints = Literal["active", "all"]


class FlankCurve:
    """A CS right flank as a dense polyline from its root end to its tip end (CS frame).

    Works for the fitted-arc flank (sampled by ``fitting.sample_cs_flank``) and for a flank
    made of CTP points (``swept.ctp_flank``). The radius must fall monotonically from root to
    tip (a working flank does).
    """

    def __init__(self, points: np.ndarray) -> None:
        points = np.asarray(points, dtype=float)
        radius = np.hypot(points[:, 0], points[:, 1])
        if radius[0] < radius[-1]:
            points, radius = points[::-1], radius[::-1]
        if np.any(np.diff(radius) >= 0):
            raise ValueError("a CS flank must fall monotonically in radius from root to tip")
        self.points = points
        self._radius_up = radius[::-1]
        self._angle_up = polar_angle(points[::-1])
        self._distance = PolylineDistance(points)

    @property
    def root_radius(self) -> float:
        return float(self._radius_up[-1])

    @property
    def tip_radius(self) -> float:
        return float(self._radius_up[0])

    def offset(self, distance: float) -> "FlankCurve":
        """The flank moved by ``distance`` mm along its normal, > 0 into the CS material
        (a thinner CS tooth: every backlash grows by ``distance``)."""
        tangent = np.gradient(self.points, axis=0)
        tangent /= np.hypot(tangent[:, 0], tangent[:, 1])[:, None]
        normal = np.c_[tangent[:, 1], -tangent[:, 0]]     # right of root->tip travel
        probe = self.points + 1e-6 * normal
        angle = polar_angle(probe)
        ref = polar_angle(self.points)
        into_material = np.where(angle < ref, 1.0, -1.0)[:, None]   # clockwise = material
        return FlankCurve(self.points + distance * into_material * normal)

    def angle_at(self, radius: np.ndarray) -> np.ndarray:
        """Polar angle of the flank at ``radius`` (NaN outside its radial span)."""
        return np.interp(radius, self._radius_up, self._angle_up, left=np.nan, right=np.nan)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Shortest distance (mm) from points to the flank polyline; > 0 on the tooth-space
        side and below the CS tip, < 0 inside the CS material."""
        points = np.atleast_2d(points)
        best = self._distance(points)
        radius = np.hypot(points[:, 0], points[:, 1])
        theta = polar_angle(points)
        flank_theta = self.angle_at(np.clip(radius, self.tip_radius, self.root_radius))
        space_side = theta >= flank_theta
        sign = np.where(space_side | (radius < self.tip_radius), 1.0, -1.0)
        return sign * best


@dataclass(frozen=True)
class FlankFit:
    """The two-arc CS flank fitted to CTP points of one conjugate solution.

    Attributes
    ----------
    result : ConjugateResult
        The solution whose CTP points were fitted.
    flank : CSFlank
        The fitted arcs and their common tangent (CS frame, mm).
    points : "active" or "all"
        Which CTP points were fitted (see :data:`FitPoints`).
    concave_points, convex_points : (n, 2) arrays
        The points of CED-1 convex and CED-2 convex the concave and the convex arc were
        fitted to, in the order of the fits' residuals.
    boundary : SweptBoundary or None
        The swept region's right boundary the points were judged against (active fit).
    """

    result: ConjugateResult
    flank: CSFlank
    points: FitPoints
    concave_points: np.ndarray
    convex_points: np.ndarray
    boundary: SweptBoundary | None = None

    @cached_property
    def curve(self) -> FlankCurve:
        """The fitted flank as a dense polyline (for backlash and trajectory)."""
        return FlankCurve(sample_cs_flank(self.flank))

    @property
    def ctp_points(self) -> tuple[int, int]:
        """How many CTP points CED-1 convex and CED-2 convex hold (fitted or not)."""
        return (self.result.piece("CED-1", "convex").size,
                self.result.piece("CED-2", "convex").size)


def fit_active_flank(result: ConjugateResult, radii: int = 700,
                     tolerance: float = UNDERCUT_TOLERANCE_MM) -> FlankFit:
    """The swept boundary over the CTP's radial range (``radii`` samples) and the paper's
    two-arc CS flank fitted to the CTP points on it: the one recipe that the analysis and the
    solids share, so the backlash figures describe the CS that is built.

    Raises
    ------
    ConjugationError
        When the flank cannot be fitted (see ``fitting.synthesize_cs_flank``).
    """
    ctp_radius = np.hypot(*np.vstack([piece.points for d in result.domains
                                       for piece in d.pieces if piece.size]).T)
    boundary = swept_boundary(result.model, result.profile,
                              np.linspace(ctp_radius.min(), ctp_radius.max(), radii))
    keep = active_points(boundary, tolerance)
    flank = synthesize_cs_flank(result, keep)
    concave = result.piece("CED-1", "convex").points
    convex = result.piece("CED-2", "convex").points
    return FlankFit(result=result, flank=flank, points="active",
                    concave_points=concave[keep(concave)], convex_points=convex[keep(convex)],
                    boundary=boundary)


def fit_all_points(result: ConjugateResult) -> FlankFit:
    """The paper's recipe: the two-arc flank fitted to every CTP point of CED-1 convex and
    CED-2 convex.

    Raises
    ------
    ConjugationError
        When the flank cannot be fitted (see ``fitting.synthesize_cs_flank``).
    """
    return FlankFit(result=result, flank=synthesize_cs_flank(result), points="all",
                    concave_points=result.piece("CED-1", "convex").points,
                    convex_points=result.piece("CED-2", "convex").points)


def solve_and_fit(gear: GearParams, principle: str,
                  solver: SolverParams | None = None) -> FlankFit:
    """Solve ``principle`` (kinematic method) and fit its CS flank to the active CTP points.

    Raises
    ------
    ConjugationError
        When the solution fails or its flank cannot be fitted.
    """
    result = solve(gear, principle, "kinematic", solver or SolverParams())
    if not result.success:
        raise ConjugationError(f"the conjugate solution failed: {result.message}")
    return fit_active_flank(result)


def fit_principles(gear: GearParams, solver: SolverParams | None = None,
                   progress=None) -> dict[str, FlankFit]:
    """:func:`solve_and_fit` for the exact and the approximate principle: {principle:
    FlankFit}. ``progress(done, total)``, when given, is called after each (of two).

    Raises
    ------
    ConjugationError
        When a solution fails or its flank cannot be fitted; the message names the
        approximate principle when the fault is there.
    """
    fits = {}
    for done, principle in enumerate(PRINCIPLES, 1):
        try:
            fits[principle] = solve_and_fit(gear, principle, solver)
        except ConjugationError as err:
            if principle == PRINCIPLES[0]:
                raise
            raise ConjugationError(f"the {principle} principle (analysed beside the exact one "
                                   f"in every build): {err}") from None
        if progress is not None:
            progress(done, 2)
    return fits
