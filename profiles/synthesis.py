"""Tooth synthesis: a DCA tooth and a deformation coefficient that work for a given gear.

The gear (module, tooth counts, wave-generator law, the CS flank offset and the check's
tolerance and model) is kept; the search chooses the tooth in modules
(:class:`~strainwave.profiles.tooth_proportions.ToothProportions`: radii, offsets, pressure
angle, tangent length, depth split) and the coefficient kappa, so that the design meets every
criterion of :func:`strainwave.profiles.design_figures.assess` and has as small a largest
backlash and as many teeth in mesh as it can.

Why it is hard, and how the search is set up (measured, see the README): a tooth conjugates
only above a threshold coefficient, and a few hundredths above it the CED-2 convex CTP sinks
into the region the FS sweeps (the CED-1 concave envelope passes outside it), so the CS
convex arc loses its active points. The working designs lie on a narrow ridge just above the
threshold, which moves with every tooth parameter. So the coefficient is not searched
directly: for each tooth the threshold kappa_0 is found by bisection (a cheap solve per step)
and the search varies the margin kappa - kappa_0 in [0.0005, 0.03]. Search variables, each
scaled to [0, 1] over its box (the accepted proportions):

==================  =============================================  ====================
variable            meaning                                        box
==================  =============================================  ====================
pressure angle      delta_L (deg)                                  5 to 20
convex radius       rho_a / m                                      0.8 to 3.5
convex shift        X_a / m                                        0 to 1.2
thickness ratio     space / tooth on the pitch line (sets l_a)     1.0 to 2.4
concave radius      rho_f / m                                      0.8 to 3.5
tangent length      h_l / m                                        0.02 to 1.0
addendum            h_a / m                                        0.35 to 0.95
whole depth         h / m                                          1.0 to 2.0
margin              kappa - kappa_0                                0.0005 to 0.03
==================  =============================================  ====================

Where the two-arc CS flank cuts into the region the FS sweeps by more than the interference
margin (its common tangent inside the CED-1 envelope; at large modules the fit residual
alone is 0.5-0.9 um against a 0.5 um tolerance), the search thins the CS teeth by the
smallest CS flank offset that meets it (a backlash allowance, at most 0.005 m, added to the
design's ``circular_spline.flank_offset``; ``backlash_allowance=0`` keeps the offset).

The objective is the largest normal backlash (um, scaled to the module 0.3175 mm) minus
0.05 um per tooth in mesh (scaled to z1 = 160), plus penalties that grow continuously with
each criterion's shortfall, tighter than the verdict's limits (interference at most 0.6 of the
tolerance, fit residual 0.8 um, smallest backlash at least -0.7 x the fit residual), and
steeply larger for teeth that get no CS flank at all (graded by how deep the CED-2 convex
points lie). Each tooth is judged with the fast sampling ``SEARCH``
(:mod:`~strainwave.profiles.design_figures`: about 0.06 s). The search is scipy's
Nelder-Mead (adaptive) from the paper's tooth in modules; while no tooth meets every
criterion it restarts every ``restart_after`` evaluations, first from a short tooth with wide
arcs (what gears of 60 to 80 teeth need), then from its best point with a larger simplex; it
stops when the best feasible tooth has not improved for ``patience`` evaluations or the
budget is spent. The feasible teeth are then verified with the build's own sampling
(``VERIFY``), the best by objective alternating with those of the largest backlash margin,
until one passes.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import minimize

from .checks import Check
from .conjugation_band import conjugation_threshold, with_coefficient
from .design_figures import SEARCH, VERIFY, DesignCriteria, DesignFigures, assess, measure_design
from .errors import DesignError
from .params import GearParams, SolverParams
from .presets import REFERENCE_GEAR
from .tooth_proportions import ToothProportions, proportion_violations

__all__ = ["SynthesisOptions", "SynthesisResult", "synthesize", "REFERENCE_PROPORTIONS",
           "VARIABLES"]

REFERENCE_PROPORTIONS = ToothProportions.of_tooth(REFERENCE_GEAR.tooth)

#: Search variables: (name, low, high); see the module docstring.
VARIABLES: tuple[tuple[str, float, float], ...] = (
    ("pressure_angle_deg", 5.0, 20.0), ("convex_radius", 0.8, 3.5), ("convex_shift", 0.0, 1.2),
    ("thickness_ratio", 1.0, 2.4), ("concave_radius", 0.8, 3.5), ("tangent_length", 0.02, 1.0),
    ("addendum", 0.35, 0.95), ("whole_depth", 1.0, 2.0), ("margin", 0.0005, 0.03))
_LOW = np.array([v[1] for v in VARIABLES])
_HIGH = np.array([v[2] for v in VARIABLES])
#: Coefficients the threshold is looked for in, and those a design may have.
_THRESHOLD_RANGE = (0.6, 1.5)
COEFFICIENT_RANGE = (0.8, 1.2)


@dataclass(frozen=True)
class SynthesisOptions:
    """How the search runs.

    Attributes
    ----------
    max_evaluations : teeth judged at most (each about 0.06 s on an idle 2-core machine).
    patience : stop when the best feasible tooth has not improved for this many evaluations.
    restart_after : restart Nelder-Mead from its best point after this many evaluations
        without any feasible tooth.
    verify : teeth verified at most with the build's sampling before giving up.
    criteria : the verdict's limits (interference tolerance from the design's check).
    flank_offset, check_principle : the design's ``circular_spline.flank_offset`` (mm) and
        ``check.principle``.
    solver : the design's solver sampling (for the verification).
    backlash_allowance : the largest CS flank offset (modules) the search may add to
        ``flank_offset`` as a backlash allowance; 0 keeps the design's offset as it is.
    """

    max_evaluations: int = 1500
    patience: int = 100
    restart_after: int = 150
    verify: int = 6
    criteria: DesignCriteria = DesignCriteria()
    flank_offset: float = 0.0
    check_principle: str = "exact"
    solver: SolverParams = SolverParams()
    backlash_allowance: float = 0.005


@dataclass(frozen=True)
class SynthesisResult:
    """What the search found. ``success``: ``gear`` meets every criterion (``criteria``, from
    the verification); otherwise ``gear`` and ``figures`` are the best reached and
    ``message`` names the criterion that failed. ``objective`` in um. ``flank_offset``: the
    CS flank offset (mm) the figures were measured with, the design's plus the backlash
    allowance the search added (``allowance``, mm)."""

    success: bool
    message: str
    gear: GearParams
    flank_offset: float
    allowance: float
    proportions: ToothProportions
    figures: DesignFigures
    criteria: list[Check]
    objective: float
    evaluations: int
    restarts: int
    seconds: float
    history: list[tuple[int, float]] = field(default_factory=list, repr=False)


def _proportions(x: np.ndarray, root_distance: float) -> ToothProportions:
    """Tooth in modules from the search variables (the convex offset from the thickness
    ratio: the pitch line crosses the convex arc at half the tooth width)."""
    pressure, rho_a, x_a, ratio, rho_f, h_l, h_a, h, _ = (float(v) for v in x)
    half_width = math.pi / (2 * (1 + ratio))
    l_a = math.sqrt(max(rho_a * rho_a - x_a * x_a, 0.0)) - half_width
    return ToothProportions(addendum=h_a, whole_depth=h, root_distance=root_distance,
                            convex_radius=rho_a, convex_shift=x_a, convex_offset=l_a,
                            concave_radius=rho_f, pressure_angle=math.radians(pressure),
                            tangent_length=h_l)


def _variables(p: ToothProportions, margin: float) -> np.ndarray:
    half_width = math.sqrt(p.convex_radius**2 - p.convex_shift**2) - p.convex_offset
    return np.array([math.degrees(p.pressure_angle), p.convex_radius, p.convex_shift,
                     math.pi / (2 * half_width) - 1, p.concave_radius, p.tangent_length,
                     p.addendum, p.whole_depth, margin])


def _rounded(p: ToothProportions) -> ToothProportions:
    """The tooth as a design file holds it: the searched lengths to 1e-6 modules, the
    pressure angle to 1e-4 deg (the verdict is of the rounded tooth); d_s as it was."""
    fields = {name: float(value) if name == "root_distance" else round(float(value), 6)
              for name, value in dataclasses.asdict(p).items()}
    fields["pressure_angle"] = math.radians(round(math.degrees(float(p.pressure_angle)), 4))
    return ToothProportions(**fields)


class _StopSearch(Exception):
    """Raised from the objective to end the Nelder-Mead run."""


class _Problem:
    """The objective over the unit box, with the threshold's warm start and the archive of
    feasible teeth."""

    def __init__(self, gear: GearParams, options: SynthesisOptions, progress) -> None:
        self.gear, self.options, self.progress = gear, options, progress
        self.root_distance = gear.tooth.root_distance / gear.module
        self.threshold_guess: float | None = None
        self.evaluations = 0
        self.best: tuple[float, np.ndarray, DesignFigures | None] = (math.inf, np.zeros(9), None)
        self.best_feasible = math.inf
        self.best_feasible_at = -1
        #: (objective, variables, coefficient, allowance, backlash margin um) of every tooth
        #: that met the search's criteria.
        self.feasible: list[tuple[float, np.ndarray, float, float, float]] = []
        self.best_allowance = 0.0
        self.history: list[tuple[int, float]] = []

    # -- the gear of a point ------------------------------------------------------------
    def gear_at(self, x: np.ndarray, kappa: float) -> GearParams:
        tooth = _proportions(x, self.root_distance).tooth(self.gear.module)
        return with_coefficient(dataclasses.replace(self.gear, tooth=tooth), kappa)

    def threshold(self, x: np.ndarray) -> float | None:
        """The tooth's conjugation threshold (exact principle), warm-started from the last."""
        found = conjugation_threshold(lambda kappa: self.gear_at(x, kappa), *_THRESHOLD_RANGE,
                                      guess=self.threshold_guess)
        if found is not None:
            self.threshold_guess = found
        return found

    # -- the objective ------------------------------------------------------------------
    def penalty(self, figures: DesignFigures) -> float:
        """0 when the tooth meets every criterion with the search's margins (um)."""
        f, c = figures, self.options.criteria
        tolerance_um = c.interference_tolerance * 1e3
        fit = f.fit_residual_um
        approximate = f.approximate_fit_residual_um
        terms = [
            f.convex_shortfall_um,
            max(0.0, 0.2 - f.arc_gap * 1e3),
            max(0.0, fit - 0.8),
            f.approximate_shortfall_um,
            1.0 if not math.isfinite(approximate) else max(0.0, approximate - 0.8),
            max(0.0, f.interference_um - 0.6 * tolerance_um),
            max(0.0, -f.backlash_min_um - 0.7 * fit),
            max(0.0, 0.05 * self.gear.module - f.cs_tip_clearance) * 1e3,
            max(0.0, f.ced1_convex_depth_um - 0.5 * c.ced1_depth * 1e3),
        ]
        for _, value, _ in proportion_violations(f.tooth, c.proportions):
            terms.append(1.0 + abs(value) * 0.1)
        return float(sum(terms))

    def allowance(self, figures: DesignFigures) -> float:
        """The CS flank offset (mm, >= 0, at most the options' allowance) that brings the
        interference depth to 0.6 of the tolerance (the search's margin); an offset moves
        the interference depth down by itself. (It does not change the backlash criterion:
        report.json measures the backlash on the fitted flank without the offset.)"""
        c = self.options.criteria
        need_um = max(0.0, figures.interference_um - 0.6 * c.interference_tolerance * 1e3)
        return min(need_um * 1e-3, self.options.backlash_allowance * self.gear.module)

    def objective(self, figures: DesignFigures) -> float:
        scale = 0.3175 / self.gear.module
        f = figures
        return (f.backlash_max_um * scale + 0.5 * max(0.0, -f.backlash_min_um) * scale
                - 0.05 * f.teeth_in_mesh * 160 / self.gear.flexspline_teeth)

    def score(self, x: np.ndarray) -> tuple[float, DesignFigures | None, bool, float]:
        """(value, figures, feasible, allowance): the objective plus the penalties, graded
        by how far the tooth got (no valid tooth, no threshold, coefficient out of range, no
        flank), and the backlash allowance (mm) the figures include."""
        try:
            gear = self.gear_at(x, 1.0)
        except DesignError:
            return 1e4, None, False, 0.0
        kappa0 = self.threshold(x)
        if kappa0 is None:
            return 5e3, None, False, 0.0
        kappa = kappa0 + x[8]
        low, high = COEFFICIENT_RANGE
        outside = max(0.0, low - kappa, kappa - high)
        if outside:
            return 1e3 + 1e4 * outside, None, False, 0.0
        try:
            figures = measure_design(with_coefficient(gear, kappa), SEARCH,
                                     self.options.flank_offset, self.options.check_principle)
        except DesignError:
            return 2e3, None, False, 0.0
        if figures.stage == "not dual conjugate":
            return 500.0, figures, False, 0.0
        if figures.stage == "convex arc undercut":
            return 100.0 + _bounded(figures.convex_shortfall_um, 300.0), figures, False, 0.0
        if not figures.complete:
            return 50.0 + _bounded(max(0.0, -figures.arc_gap) * 1e4, 40.0), figures, False, 0.0
        allowance = self.allowance(figures)
        if allowance:
            # An offset flank: every normal distance to it changes by the offset.
            figures = dataclasses.replace(
                figures, interference_um=figures.interference_um - allowance * 1e3)
        penalty = self.penalty(figures)
        if not penalty:
            return self.objective(figures), figures, True, allowance
        # Bounded, so that a complete tooth always scores below one without a CS flank.
        return (20.0 + _bounded(self.objective(figures) + 10.0 * penalty, 25.0), figures,
                False, allowance)

    def __call__(self, u: np.ndarray) -> float:
        inside = np.clip(u, 0.0, 1.0)
        x = _LOW + inside * (_HIGH - _LOW)
        value, figures, feasible, allowance = self.score(x)
        value += 100.0 * float(np.sum(np.abs(u - inside)))
        feasible = feasible and bool(np.all(u == inside))
        self.evaluations += 1
        if value < self.best[0]:
            self.best, self.best_allowance = (value, x.copy(), figures), allowance
        if feasible:
            margin = figures.backlash_min_um + figures.fit_residual_um
            self.feasible.append((value, x.copy(), figures.deformation_coefficient, allowance,
                                  margin))
            # Patience counts from the last improvement worth having (0.005 um).
            if value < self.best_feasible - 0.005:
                self.best_feasible_at = self.evaluations
            self.best_feasible = min(self.best_feasible, value)
        self.history.append((self.evaluations, self.best[0]))
        if self.progress is not None:
            self.progress(self.evaluations, self.best[0], self.best[2])
        o = self.options
        stalled = self.best_feasible_at >= 0 and self.evaluations - self.best_feasible_at > o.patience
        if self.evaluations >= o.max_evaluations or stalled:
            raise _StopSearch
        return value


def _bounded(value: float, ceiling: float) -> float:
    """``value`` (>= 0 grows, < 0 shrinks) squeezed smoothly below ``ceiling``: the stages
    of the objective must not overlap, and within a stage larger must stay worse."""
    return ceiling * (1.0 - math.exp(-value / ceiling)) if value > 0 else value


def _simplex(u0: np.ndarray, size: float) -> np.ndarray:
    steps = np.eye(u0.size) * size
    points = u0 + steps
    points = np.where(points > 1.0, u0 - steps, points)
    return np.vstack([u0, points])


def synthesize(gear: GearParams, options: SynthesisOptions = SynthesisOptions(),
               progress: Callable[[int, float, DesignFigures | None], None] | None = None,
               start: ToothProportions = REFERENCE_PROPORTIONS) -> SynthesisResult:
    """Search a tooth and a coefficient for ``gear`` (its tooth and coefficient are replaced;
    its module, tooth counts and law kept). ``progress(evaluations, best objective, best
    figures)`` after every tooth judged.

    ``start``'s root distance (d_s, the FS rim) is replaced by that of ``gear``'s tooth in
    modules, and kept.
    """
    started = time.perf_counter()
    problem = _Problem(gear, options, progress)
    start = dataclasses.replace(start, root_distance=problem.root_distance)
    first = np.clip((_variables(start, 0.002) - _LOW) / (_HIGH - _LOW), 0.0, 1.0)
    # Where the first start finds nothing, the second: the short, wide-arc tooth that the
    # gears of 60 to 80 teeth need (measured: rho_a and rho_f about 2.4 m, h_l 0.35 m,
    # h 1.35 m); later restarts go from the best tooth so far with a larger simplex.
    second = first.copy()
    for name, value in (("convex_radius", 2.4), ("concave_radius", 2.4),
                        ("tangent_length", 0.35), ("whole_depth", 1.35)):
        i = [v[0] for v in VARIABLES].index(name)
        second[i] = (value - _LOW[i]) / (_HIGH[i] - _LOW[i])
    u, restarts, size = first, 0, 0.08
    while True:
        budget = options.restart_after if problem.best_feasible_at < 0 else options.max_evaluations
        try:
            minimize(problem, u, method="Nelder-Mead",
                     options={"maxfev": budget, "initial_simplex": _simplex(u, size),
                              "xatol": 1e-6, "fatol": 1e-6, "adaptive": True})
        except _StopSearch:
            break
        if problem.best_feasible_at >= 0 and problem.evaluations >= options.max_evaluations:
            break
        restarts += 1
        if restarts == 1 and problem.best_feasible_at < 0:
            u = second
        else:
            u, size = (problem.best[1] - _LOW) / (_HIGH - _LOW), min(0.25, size * 1.5)
    return _verify(problem, options, restarts, started)


def _verify(problem: _Problem, options: SynthesisOptions, restarts: int,
            started: float) -> SynthesisResult:
    """Verify the best feasible teeth with the build's sampling; the first that passes wins.
    A tooth that fails only on backlash or interference gets one more try with the
    allowance the verification asks for (within the options' limit)."""
    def result(gear, proportions, figures, allowance, value) -> SynthesisResult:
        criteria = assess(figures, options.criteria)
        failed = [c for c in criteria if not c.passed]
        return SynthesisResult(
            success=not failed, message=_failure(failed) if failed else "every criterion met",
            gear=gear, flank_offset=options.flank_offset + allowance, allowance=allowance,
            proportions=proportions, figures=figures, criteria=criteria,
            objective=problem.objective(figures) if figures.complete else value,
            evaluations=problem.evaluations, restarts=restarts,
            seconds=time.perf_counter() - started, history=problem.history)

    def measured(gear, allowance):
        return measure_design(gear, VERIFY, options.flank_offset + allowance,
                              options.check_principle, options.solver)

    tried: list[np.ndarray] = []
    first_failure = None
    by_objective = sorted(problem.feasible, key=lambda item: item[0])
    # Alternate the best by objective with the most robust (largest backlash margin, the
    # criterion that the finer sampling moves most).
    by_margin = sorted(problem.feasible, key=lambda item: -item[4])
    order = [c for pair in zip(by_objective, by_margin) for c in pair]
    for value, x, kappa, allowance, _ in order:
        if any(np.allclose(x, other, rtol=0, atol=1e-9) for other in tried):
            continue
        tried.append(x)
        proportions = _rounded(_proportions(x, problem.root_distance))
        gear = with_coefficient(dataclasses.replace(
            problem.gear, tooth=proportions.tooth(problem.gear.module)), round(float(kappa), 5))
        allowance = _nanometres(allowance)
        verdict = result(gear, proportions, measured(gear, allowance), allowance, value)
        if not verdict.success and verdict.figures.complete and options.backlash_allowance:
            more = _nanometres(allowance + problem.allowance(verdict.figures))
            if more > allowance:
                verdict = result(gear, proportions, measured(gear, more), more, value)
        if verdict.success:
            return verdict
        first_failure = first_failure or verdict
        if len(tried) >= options.verify:
            break
    if first_failure is not None:
        return first_failure
    # No tooth met the search's margins: judge the best one reached by the verdict's limits.
    value, x, figures = problem.best
    if figures is None:
        gear = problem.gear
        figures = measure_design(gear, SEARCH, options.flank_offset, options.check_principle)
        return result(gear, ToothProportions.of_tooth(gear.tooth), figures, 0.0, value)
    proportions = _rounded(_proportions(x, problem.root_distance))
    gear = with_coefficient(dataclasses.replace(
        problem.gear, tooth=proportions.tooth(problem.gear.module)),
        round(float(figures.deformation_coefficient), 5))
    if not figures.complete:
        return result(gear, proportions, figures, 0.0, value)
    allowance = _nanometres(problem.best_allowance)
    return result(gear, proportions, measured(gear, allowance), allowance, value)


def _nanometres(length: float) -> float:
    """A length (mm) rounded up to whole nanometres, as a design file holds an offset."""
    return math.ceil(round(length * 1e6, 6)) / 1e6


def _failure(failed: list[Check]) -> str:
    first = failed[0]
    rule = ">=" if first.at_least else "<="
    return (f"{first.name}: {first.value:.4g} {first.unit} (needs {rule} {first.limit:.4g} "
            f"{first.unit})".replace("  ", " "))
