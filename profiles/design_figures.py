"""The figures that decide whether a gear design works, and the criteria it must meet.

One function, :func:`measure_design`, solves a gear and measures what ``strainwave build``
will check in ``report.json``, without building anything:

* dual conjugation of both principles (exactly two conjugate angles at every sampled s);
* the CS flank of the exact principle as the build makes it: the two arcs fitted to the
  *active* CTP points (on the swept boundary to 0.1 um, errata 6), how many points each arc
  has, the fit residual, whether the arcs have a common tangent; and the approximate
  principle's flank, which every build fits too;
* interference: the deepest point of that CS flank (moved by the design's flank offset)
  inside the region the FS tooth sweeps over a whole WG turn under the check's deformation
  model; the 2D clearance sweep of ``strainwave check`` measures the same depth (to 0.01 um
  on the reference gear);
* the normal backlash of every tooth in mesh at WG angle 0 (exact CS on exact kinematics),
  smallest and largest, and how many teeth are in mesh, as report.json gives them: of the
  fitted CS flank itself, the meshing analysis's, without the flank offset (which the
  interference check and the CS tip circle do include: the parts as built have that much
  more backlash).

Two resolutions (:class:`Sampling`): ``SEARCH`` (200 samples of s, the swept boundary from
the envelopes and corner paths, :mod:`strainwave.profiles.envelope_boundary`: about 0.05 s a
gear) for a search that judges thousands of teeth, and ``VERIFY`` (the design's own solver
sampling and the build's recipe, :func:`strainwave.profiles.swept.fit_active_flank`: about
2 s) for the verdict. :func:`assess` turns the figures into named criteria with their limits.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .analysis import backlash, teeth_in_depth
from .checks import Check
from .envelope_boundary import envelope_boundary
from .errors import DesignError
from .fitting import CSFlank, fit_circle, sample_cs_flank, synthesize_cs_flank
from .flank import FlankCurve
from .params import GearParams, SolverParams
from .solver import ConjugateResult, solve
from .swept import UNDERCUT_TOLERANCE_MM, SweptBoundary, active_points, swept_boundary
from .tooth_proportions import (DEFAULT_PROPORTION_LIMITS, ProportionLimits, ToothFigures,
                                proportion_violations, tooth_figures)

__all__ = ["Sampling", "SEARCH", "VERIFY", "DesignFigures", "measure_design", "DesignCriteria",
           "assess", "boundary_of"]


@dataclass(frozen=True)
class Sampling:
    """How finely :func:`measure_design` looks. ``solver`` None: the design's own;
    ``brute_force``: the build's swept boundary (polar brute force, ``boundary_radii``
    radii) instead of the envelope boundary; ``backlash_samples`` points on the FS flank and
    the CS flank as a polyline of ``flank_spacing`` mm chords for the backlash (the chord
    sagitta on a 0.5 mm arc: 6e-8 um at 5e-5 mm, 0.06 nm at 5e-4 mm)."""

    solver: SolverParams | None
    boundary_radii: int
    backlash_samples: int
    brute_force: bool
    flank_spacing: float


SEARCH = Sampling(SolverParams(200, 40, 541), 400, 800, brute_force=False, flank_spacing=5e-4)
VERIFY = Sampling(None, 700, 4000, brute_force=True, flank_spacing=5e-5)


@dataclass(frozen=True)
class DesignFigures:
    """What :func:`measure_design` found (mm inside; the ``*_um`` figures in microns).

    ``two_roots``: per principle, (sampled s with exactly two conjugate angles, samples).
    ``stage`` says how far the measurement got: ``"complete"``, or the first thing that
    failed (``"not dual conjugate"``, ``"convex arc undercut"``, ``"no common tangent"``,
    ``"flank not monotone"``); figures after that stage are NaN (counts -1).
    ``convex_points_needed`` is the active CED-2 convex point count the criteria ask for, and
    ``convex_shortfall_um`` the depth of the deepest of the shallowest that many points
    beyond the active tolerance (0 when enough are active): a continuous measure for a search;
    ``approximate_shortfall_um`` the same for the approximate principle's flank, plus how far
    its fitted circles overlap (um; 1 um when they cannot be fitted at all).
    """

    deformation_coefficient: float
    stage: str
    message: str
    two_roots: dict[str, tuple[int, int]]
    concave_points: int = -1
    convex_points: int = -1
    convex_piece_points: int = -1
    convex_points_needed: int = -1
    convex_shortfall_um: float = math.nan
    arc_gap: float = math.nan
    fit_residual_um: float = math.nan
    approximate_fit_residual_um: float = math.nan
    approximate_shortfall_um: float = math.nan
    ced1_convex_depth_um: float = math.nan
    interference_um: float = math.nan
    backlash_min_um: float = math.nan
    backlash_max_um: float = math.nan
    teeth_in_mesh: int = -1
    cs_tip_clearance: float = math.nan
    tooth: ToothFigures | None = None
    flank: CSFlank | None = field(default=None, repr=False, compare=False)

    @property
    def complete(self) -> bool:
        return self.stage == "complete"


def _convex_points_needed(piece_points: int) -> int:
    """Active CED-2 convex points asked for: 10 % of the piece and at least 8 (a circle fit
    through 3 points has no residual to judge it by)."""
    return max(8, int(math.ceil(0.10 * piece_points)))


def boundary_of(result: ConjugateResult, sampling: Sampling) -> SweptBoundary:
    """The swept boundary over the CTP's radial range: the build's polar brute force
    (:func:`~strainwave.profiles.swept.fit_active_flank` judges the CTP points against this
    one) or the envelope boundary."""
    points = np.vstack([piece.points for domain in result.domains for piece in domain.pieces
                        if piece.size])
    radius = np.hypot(points[:, 0], points[:, 1])
    radii = np.linspace(radius.min(), radius.max(), sampling.boundary_radii)
    if sampling.brute_force:
        return swept_boundary(result.model, result.profile, radii)
    return envelope_boundary(result, radii)


def _active_fit(result: ConjugateResult, boundary: SweptBoundary) -> dict:
    """Active CTP points of both CS arcs, the depth shortfall of the convex arc's, the gap
    between the two fitted circles."""
    keep = active_points(boundary)
    concave_ctp = result.piece("CED-1", "convex").points
    convex_ctp = result.piece("CED-2", "convex").points
    needed = _convex_points_needed(len(convex_ctp))
    depth = np.sort(np.nan_to_num(boundary.depth(convex_ctp), nan=1.0))
    shortfall = float(depth[min(needed, depth.size) - 1]) - UNDERCUT_TOLERANCE_MM if depth.size \
        else 1.0
    figures = dict(concave_points=int(keep(concave_ctp).sum()),
                   convex_points=int(keep(convex_ctp).sum()),
                   convex_piece_points=len(convex_ctp), convex_points_needed=needed,
                   convex_shortfall_um=max(0.0, shortfall * 1e3),
                   ced1_convex_depth_um=float(np.nanmax(boundary.depth(concave_ctp)) * 1e3)
                   if len(concave_ctp) else math.nan)
    if min(figures["concave_points"], figures["convex_points"]) >= 3:
        concave = fit_circle(concave_ctp[keep(concave_ctp)])
        convex = fit_circle(convex_ctp[keep(convex_ctp)])
        figures["arc_gap"] = float(np.hypot(*(concave.center - convex.center))
                                   - concave.radius - convex.radius)
    return figures


def measure_design(gear: GearParams, sampling: Sampling = SEARCH, flank_offset: float = 0.0,
                   check_principle: str = "exact",
                   solver: SolverParams | None = None) -> DesignFigures:
    """Solve ``gear`` and measure the figures of the module docstring.

    ``flank_offset`` is the design's ``circular_spline.flank_offset`` (mm, > 0 thins the CS
    teeth); ``check_principle`` the deformation model of its interference check; ``solver``
    the design's sampling, used when ``sampling.solver`` is None. Design problems are
    figures (``stage``), not exceptions.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> figures = measure_design(REFERENCE_GEAR)
    >>> figures.stage, figures.teeth_in_mesh, round(figures.interference_um, 1)
    ('complete', 21, 0.1)
    """
    solver = sampling.solver or solver or SolverParams()
    results = {p: solve(gear, p, "kinematic", solver) for p in ("exact", "approximate")}
    base = dict(deformation_coefficient=gear.wave_generator.deformation_coefficient,
                tooth=tooth_figures(gear.tooth),
                two_roots={p: (r.root_count_histogram.get(2, 0), int(r.s.size))
                           for p, r in results.items()})
    failed = [p for p, r in results.items() if not r.success]
    if failed:
        return DesignFigures(stage="not dual conjugate", message="; ".join(
            f"{p}: {results[p].message}" for p in failed), **base)
    exact = results["exact"]
    boundary = boundary_of(exact, sampling)
    base.update(_active_fit(exact, boundary))
    if min(base["concave_points"], base["convex_points"]) < 3:
        return DesignFigures(stage="convex arc undercut", message=(
            f"{base['convex_points']} of {base['convex_piece_points']} CED-2 convex and "
            f"{base['concave_points']} CED-1 convex CTP points on the swept boundary"), **base)
    try:
        flank = synthesize_cs_flank(exact, active_points(boundary))
        curve = FlankCurve(sample_cs_flank(flank, sampling.flank_spacing))
        built = flank.offset(flank_offset)
        built_curve = FlankCurve(sample_cs_flank(built, sampling.flank_spacing))
    except DesignError as err:
        return DesignFigures(stage="no common tangent", message=str(err), **base)
    except ValueError as err:
        return DesignFigures(stage="flank not monotone", message=str(err), **base)
    base["fit_residual_um"] = max(flank.concave.max_um, flank.convex.max_um)
    approximate = results["approximate"]
    approximate_boundary = boundary_of(approximate, sampling)
    graded = _active_fit(approximate, approximate_boundary)
    base["approximate_shortfall_um"] = graded["convex_shortfall_um"] + max(
        0.0, -graded.get("arc_gap", -1e-3)) * 1e3
    try:
        approximate_flank = synthesize_cs_flank(approximate, active_points(approximate_boundary))
        base["approximate_fit_residual_um"] = max(approximate_flank.concave.max_um,
                                                  approximate_flank.convex.max_um)
    except DesignError:
        pass    # stays NaN: the approximate principle's flank cannot be fitted
    # The check's model sweeps the FS; the envelope boundary is exact to the CTP sampling.
    check = results.get(check_principle, exact)
    check_boundary = boundary if check is exact and not sampling.brute_force else boundary_of(
        check, dataclasses.replace(sampling, brute_force=False))
    base["interference_um"] = float(np.nanmax(check_boundary.depth(
        sample_cs_flank(built, 2e-4))) * 1e3)
    teeth = teeth_in_depth(exact.model, exact.profile, curve.tip_radius)
    table = backlash(exact.model, exact.profile, curve, teeth, samples=sampling.backlash_samples)
    root = exact.profile.point(exact.profile.length)
    fs_root = math.hypot(root[0], gear.neutral_radius + root[1]) + gear.radial_deformation
    base.update(backlash_min_um=float(table.normal.min() * 1e3),
                backlash_max_um=float(table.normal.max() * 1e3), teeth_in_mesh=int(teeth),
                cs_tip_clearance=float(built_curve.tip_radius - fs_root))
    return DesignFigures(stage="complete", message="measured", flank=built, **base)


@dataclass(frozen=True)
class DesignCriteria:
    """What a working design must meet (mm).

    ``interference_tolerance``: the design's ``check.tolerance``; ``fit_residual``: the
    largest CS arc fit residual the report accepts (1 um); ``ced1_depth``: CED-1 convex on the
    swept boundary (0.1 um); ``cs_tip_clearance``: CS tip circle outside the FS root at the
    major axis by at least this (mm); ``proportions``: the accepted tooth.
    """

    interference_tolerance: float = 5e-4
    fit_residual: float = 1e-3
    ced1_depth: float = UNDERCUT_TOLERANCE_MM
    cs_tip_clearance: float = 0.0
    proportions: ProportionLimits = DEFAULT_PROPORTION_LIMITS


def assess(figures: DesignFigures, criteria: DesignCriteria = DesignCriteria()) -> list[Check]:
    """Every criterion of a design with its figure; a figure that could not be measured is
    NaN and fails."""
    f = figures
    tooth = f.tooth
    broken = proportion_violations(tooth, criteria.proportions) if tooth else [("tooth", 0, "")]
    return [
        *(Check(f"{p}: sampled s with exactly two conjugate angles", *f.two_roots[p],
                    "samples", at_least=True) for p in ("exact", "approximate")),
        Check("CED-1 convex CTP points on the swept boundary (CS concave arc)",
                  f.concave_points, 8, "points", at_least=True),
        Check("CED-2 convex CTP points on the swept boundary (CS convex arc)",
                  f.convex_points, max(f.convex_points_needed, 8), "points", at_least=True),
        Check("fitted CS arcs: gap between the circles (common tangent)",
                  f.arc_gap * 1e3, 0.0, "um", at_least=True),
        Check("exact: largest CS arc fit residual", f.fit_residual_um,
                  criteria.fit_residual * 1e3, "um"),
        Check("approximate: largest CS arc fit residual", f.approximate_fit_residual_um,
                  criteria.fit_residual * 1e3, "um"),
        Check("exact: CED-1 convex CTP depth inside the swept region",
                  f.ced1_convex_depth_um, criteria.ced1_depth * 1e3, "um"),
        Check("interference: deepest CS flank point inside the swept region",
                  f.interference_um, criteria.interference_tolerance * 1e3, "um"),
        Check("smallest normal backlash, teeth in mesh (against minus the fit residual)",
                  f.backlash_min_um, -f.fit_residual_um, "um", at_least=True),
        Check("CS tip circle outside the FS root circle at the major axis",
                  f.cs_tip_clearance * 1e3, criteria.cs_tip_clearance * 1e3, "um",
                  at_least=True),
        Check("tooth proportions outside the accepted limits", len(broken), 0, "limits"),
    ]
