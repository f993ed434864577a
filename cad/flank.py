"""The CS flank as the circular spline is made from it (numpy only).

One object per build, made before any CAD kernel loads and passed on to the solids, the
interference check and the report: the exact principle's active-point fit
(:class:`~strainwave.profiles.flank.FlankFit`: the solution, the points, the swept boundary),
the design's ``circular_spline.flank_offset``, the fitted flank moved by it, and what is
derived from that: the CS outline (the flank extended to the CS root and tip radii, patterned
over all tooth spaces) and the polyline of one tooth space for the 2D check.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from strainwave.profiles import GearParams, SolverParams
from strainwave.profiles.fitting import CSFlank
from strainwave.profiles.flank import FlankFit, solve_and_fit
from strainwave.profiles.planar import arc_points, polar_angle

from .outline import CircularSplineOutline, Segment, circular_spline_outline, sample_segment
from .params import CircularSplineDimensions

__all__ = ["BUILT_PRINCIPLE", "CircularSplineFlank", "circular_spline_flank", "active_cs_flank",
           "space_polyline"]

#: The conjugate principle whose active-point fit the circular spline is made from.
BUILT_PRINCIPLE = "exact"


@dataclass(frozen=True)
class CircularSplineFlank:
    """The right flank of CS tooth space 0 as the circular spline is made.

    Attributes
    ----------
    fit : FlankFit
        The active-point fit of the exact principle it comes from.
    offset : float
        ``circular_spline.flank_offset`` (mm, > 0 into the CS material).
    flank : CSFlank
        ``fit.flank`` moved by ``offset``.
    outline : CircularSplineOutline
        The CS section made from it; ``outline.flank`` holds this flank's segments (root to
        tip: concave arc to the root radius, tangent, convex arc to the tip radius).
    """

    fit: FlankFit
    offset: float
    flank: CSFlank
    outline: CircularSplineOutline

    @property
    def segments(self) -> tuple[Segment, ...]:
        return self.outline.flank

    @property
    def root_radius(self) -> float:
        return self.outline.root_radius

    @property
    def tip_radius(self) -> float:
        return self.outline.tip_radius

    @property
    def teeth(self) -> int:
        return self.outline.teeth

    @cached_property
    def space(self) -> np.ndarray:
        """The outline of tooth space 0, left tip corner over the root to the right tip
        corner, every 0.5 um (:func:`space_polyline`)."""
        return space_polyline(self.segments, self.root_radius)


def circular_spline_flank(gear: GearParams, fit: FlankFit, dims: CircularSplineDimensions,
                          offset: float = 0.0) -> CircularSplineFlank:
    """The flank of ``fit`` moved by ``offset`` (mm) and extended to the radii of ``dims``.

    Raises
    ------
    ParameterError
        Naming ``circular_spline.root_radius`` or ``circular_spline.tip_radius`` when the
        flank cannot reach them (see :func:`~strainwave.cad.outline.circular_spline_outline`).
    """
    flank = fit.flank.offset(offset)
    return CircularSplineFlank(fit=fit, offset=float(offset), flank=flank,
                               outline=circular_spline_outline(gear, flank, dims))


def active_cs_flank(gear: GearParams, solver: SolverParams | None = None) -> FlankFit:
    """The fit the circular spline is made from: the :data:`BUILT_PRINCIPLE` solved
    (kinematic method) and its flank fitted to the active CTP points.

    Raises
    ------
    ConjugationError
        When the solution fails or the flank cannot be fitted.
    """
    return solve_and_fit(gear, BUILT_PRINCIPLE, solver)


def space_polyline(flank_segments, root_radius: float, step: float = 5e-4) -> np.ndarray:
    """The outline of CS tooth space 0 from its left tip corner over the root to its right
    tip corner, from the right flank's segments (root to tip) of the CS outline."""
    flank = np.vstack([sample_segment(seg, step)[(0 if i == 0 else 1):]
                       for i, seg in enumerate(flank_segments)])
    top = polar_angle(flank[0])                      # < 0: the flank's root end, right of +Y
    root = arc_points(root_radius, 0.0, top, step)
    right = np.vstack([root, flank[1:]])
    return np.vstack([right[:0:-1] * [-1.0, 1.0], right])
