"""The swept region's right boundary from the envelopes and the corner paths (fast).

The region that the FS tooth (its right flank and the right half of its tip flat) sweeps in
the frame of CS tooth space #1 is bounded by two kinds of curves (a classical property of a
region swept by a moving shape): envelopes of its smooth pieces, where the meshing equation
holds, and the paths of its corners. Here:

===================  ========================================================================
candidate            where it comes from
===================  ========================================================================
CTP pieces           the envelopes of the convex arc, common tangent and concave arc: every
                     conjugate point the solver found (both domains)
tip corner path      corner A (s = 0) placed at every solver parameter of a dense grid
root corner path     corner D (s = l3), likewise
tip flat envelope    the flat y = h + d_s between the tooth axis and A: its normal is the
                     tooth axis, so the meshing equation is linear in x there and its
                     conjugate point is x = -b24 / beta' (when it lies on the flat)
end placements       the whole flank at q = -90 and +90 deg, the ends of the parameter range
                     (there the tooth sits at the minor axis, half a CS pitch off the space:
                     it bounds the region only below the CS tip circle)
===================  ========================================================================

At each radius the boundary is the most clockwise (smallest polar angle) crossing of any
candidate. :func:`strainwave.profiles.swept.swept_boundary` finds the same boundary by brute
force (the tooth at hundreds of placements, refined); this one needs only the conjugate
solution and one pass over a placement grid, about a hundred times faster, which is what a
tooth search that judges thousands of teeth needs. The two agree to a few nanometres on the
reference gear (tests).
"""

from __future__ import annotations

import math

import numpy as np

from .deformation import DeformationModel, to_cs_frame
from .planar import polar_angle
from .solver import ConjugateResult
from .swept import SweptBoundary
from .tooth import DCAProfile

__all__ = ["envelope_boundary", "corner_paths"]


def corner_paths(model: DeformationModel, profile: DCAProfile, placements: int = 3601
                 ) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The non-envelope candidates of the boundary: ``{name: (points, q, s, grid index)}``
    in the CS frame.

    ``"end placement -90 deg"`` and ``"... +90 deg"`` are the flank placed at the two ends of
    the parameter range, sampled at 2001 arc lengths.

    ``"tip corner"`` and ``"root corner"`` are the paths of A and D over ``placements``
    solver parameters in [-90, 90) deg (0.05 deg apart by default: the corner moves well
    under 1 um a step); ``"tip flat"`` holds the flat's conjugate points where they lie on the
    flat (s = -1 marks the flat, as in :class:`~strainwave.profiles.swept.SweptBoundary`).
    """
    q = np.linspace(-math.pi / 2, math.pi / 2, placements, endpoint=False)
    kin = model.kinematics(q)
    tip = profile.point(0.0)
    grid = np.arange(placements)
    paths = {"tip corner": (to_cs_frame(kin, tip), q, np.zeros(q.size), grid),
             "root corner": (to_cs_frame(kin, profile.point(profile.length)), q,
                             np.full(q.size, profile.length), grid)}
    # Meshing equation on the flat (normal (0, 1)): beta' x + b24 = 0, per unit phi as in
    # strainwave.profiles.meshing.kinematic_equation.
    per_phi = 1.0 / kin.dphi
    dbeta = kin.dbeta * per_phi
    b24 = (kin.drho * np.cos(kin.mu) - kin.rho * kin.d_delta_phi * np.sin(kin.mu)) * per_phi
    with np.errstate(divide="ignore", invalid="ignore"):
        x = -b24 / dbeta
    on_flat = np.isfinite(x) & (x >= 0.0) & (x <= tip[0])
    flat_points = np.c_[x[on_flat], np.full(on_flat.sum(), tip[1])]
    flat_kin = model.kinematics(q[on_flat])
    paths["tip flat"] = (to_cs_frame(flat_kin, flat_points), q[on_flat],
                         np.full(on_flat.sum(), -1.0), grid[on_flat])
    s = np.linspace(0.0, profile.length, 2001)
    for name, end in (("end placement", -math.pi / 2), ("end placement", math.pi / 2)):
        placed = to_cs_frame(model.kinematics(np.full(s.size, end)), profile.point(s))
        paths[f"{name} {math.degrees(end):+.0f} deg"] = (placed, np.full(s.size, end), s,
                                                         np.arange(s.size))
    return paths


def _monotone_runs(radius: np.ndarray, index: np.ndarray) -> list[np.ndarray]:
    """Index runs of a sampled curve along which the radius is strictly monotone and the
    samples are neighbours on their grid (``index``: their position on it; a gap, such as
    placements where the flat has no conjugate point, ends a run)."""
    runs = []
    gaps = np.flatnonzero(np.diff(index) != 1) + 1
    for piece in np.split(np.arange(radius.size), gaps):
        if piece.size < 2:
            continue
        step = np.sign(np.diff(radius[piece]))
        cuts = np.flatnonzero(step[1:] != step[:-1]) + 1
        for start, stop in zip(np.r_[0, cuts], np.r_[cuts, step.size]):
            if step[start] != 0:
                runs.append(piece[start:stop + 1])
    return runs


def envelope_boundary(result: ConjugateResult, radii: np.ndarray,
                      placements: int = 3601) -> SweptBoundary:
    """The right boundary of the swept region at ``radii`` (mm, increasing), from the
    conjugate solution ``result`` and the corner paths of its deformation model.

    Radii that no candidate reaches are dropped. ``q`` and ``s`` of the boundary are
    interpolated along the winning candidate; ``source`` names the FS segment, corner or flat.

    Examples
    --------
    >>> import numpy as np
    >>> from strainwave.profiles import REFERENCE_GEAR, solve
    >>> boundary = envelope_boundary(solve(REFERENCE_GEAR), np.linspace(25.6, 25.9, 4))
    >>> [str(name) for name in boundary.source]
    ['convex', 'tangent', 'convex', 'convex']
    """
    radii = np.asarray(radii, dtype=float)
    best = np.full(radii.size, np.inf)
    best_q = np.full(radii.size, np.nan)
    best_s = np.full(radii.size, np.nan)
    source = np.full(radii.size, "none", dtype=object)
    candidates = [(piece.points, piece.q, piece.s, np.searchsorted(result.s, piece.s),
                   piece.segment)
                  for domain in result.domains for piece in domain.pieces if piece.size >= 2]
    candidates += [(points, q, s, index, name) for name, (points, q, s, index)
                   in corner_paths(result.model, result.profile, placements).items()]
    for points, q, s, index, name in candidates:
        radius = np.hypot(points[:, 0], points[:, 1])
        angle = polar_angle(points)
        for run in _monotone_runs(radius, index):
            r_run = radius[run]
            if r_run[0] > r_run[-1]:
                run, r_run = run[::-1], r_run[::-1]
            inside = (radii >= r_run[0]) & (radii <= r_run[-1])
            if not inside.any():
                continue
            theta = np.interp(radii[inside], r_run, angle[run])
            better = theta < best[inside]
            where = np.flatnonzero(inside)[better]
            best[where] = theta[better]
            best_q[where] = np.interp(radii[where], r_run, q[run])
            best_s[where] = np.interp(radii[where], r_run, s[run])
            source[where] = name
    reached = np.isfinite(best)
    return SweptBoundary(radius=radii[reached], angle=best[reached], q=best_q[reached],
                         s=best_s[reached], source=source[reached])
