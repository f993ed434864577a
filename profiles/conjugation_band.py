"""Which deformation coefficients give a tooth a conjugate CS flank: a one-dimensional scan.

A tooth conjugates with a CS flank at the coefficient kappa (w0 = kappa m (z2 - z1)/2) when
both principles are dual conjugate over the whole flank (exactly two conjugate angles at
every sampled s) and the CS flank of both can be fitted as every build fits it: both arcs to
CTP points on the swept boundary (at least 3 each) with a common tangent. Below a threshold
the middle of the flank has no conjugate position; above it the CED-2 convex CTP sinks into
the swept region (the FS would cut the CS convex arc away) within a few hundredths, so the
band is narrow and moves with z1 (the paper's tooth: 0.995-1.005 at z1 = 160).

:func:`conjugation_band` scans kappa on a grid (default 0.8 to 1.2 by 0.0025) with the
search sampling of :mod:`strainwave.profiles.design_figures` (the envelope boundary, about
0.02 s a coefficient) and returns the runs of grid points that conjugate.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .deformation import Principle, deformation_model
from .design_figures import SEARCH, boundary_of
from .errors import DesignError
from .fitting import synthesize_cs_flank
from .meshing import kinematic_equation
from .params import GearParams, SolverParams, WaveGeneratorParams
from .solver import solve
from .swept import active_points
from .tooth import DCAProfile

__all__ = ["ConjugationBand", "conjugation_band", "flank_conjugates", "with_coefficient",
           "two_roots_everywhere", "conjugation_threshold", "BAND_RANGE", "BAND_STEP"]

#: The coefficients scanned by default (the range of practice, about +-20 % around 1).
BAND_RANGE: tuple[float, float] = (0.8, 1.2)
BAND_STEP = 0.0025


def with_coefficient(gear: GearParams, coefficient: float) -> GearParams:
    """``gear`` with another deformation coefficient (same law)."""
    wave = WaveGeneratorParams(deformation_coefficient=float(coefficient),
                               law=gear.wave_generator.law)
    return dataclasses.replace(gear, wave_generator=wave)


def two_roots_everywhere(gear: GearParams, principle: Principle = "exact",
                         solver: SolverParams | None = None) -> bool:
    """True when the meshing equation changes sign exactly twice over [-90, 90) deg at every
    sampled s: the solver's dual-conjugation test without refining the roots (a fifth of
    its time). Two roots closer than one grid step count as none, so near the threshold
    this errs towards "not conjugate"."""
    solver = solver or SEARCH.solver
    profile = DCAProfile(gear.tooth)
    sample = profile.evaluate(profile.samples(solver.profile_samples,
                                              solver.min_segment_samples))
    q = np.linspace(-math.pi / 2, math.pi / 2, solver.angle_grid_points)
    f = kinematic_equation(sample.point[:, None, :], sample.normal[:, None, :],
                           deformation_model(gear, principle).kinematics(q))
    sign = np.sign(f[:, :-1])
    changes = np.count_nonzero((sign * np.sign(f[:, 1:]) < 0) | (sign == 0), axis=1)
    return bool(np.all(changes == 2))


def conjugation_threshold(gear_at, low: float, high: float, guess: float | None = None,
                          tolerance: float = 2e-4) -> float | None:
    """The smallest coefficient in [low, high] at which ``gear_at(kappa)`` (a GearParams)
    has two roots everywhere (:func:`two_roots_everywhere`, exact principle), to
    ``tolerance``, by bisection; None when ``high`` does not conjugate. ``guess`` (e.g. the
    threshold of a similar tooth) starts from a bracket of +-0.01 around it.

    Conjugation sets in at the threshold and holds above it (for every tooth this project
    met); a tooth that also conjugates at ``low`` returns ``low``.
    """
    at = lambda kappa: two_roots_everywhere(gear_at(kappa))   # noqa: E731
    if guess is not None:
        a, b = max(low, guess - 0.01), min(high, guess + 0.01)
        if at(a):
            high = a
        elif at(b):
            low, high = a, b
        else:
            low = b
    if not at(high):
        return None
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        if at(middle):
            high = middle
        else:
            low = middle
    return high


def flank_conjugates(gear: GearParams, solver: SolverParams | None = None) -> bool:
    """True when both principles of ``gear`` are dual conjugate over the whole flank and
    both CS flanks can be fitted to active CTP points (see the module docstring)."""
    solver = solver or SEARCH.solver
    if not all(two_roots_everywhere(gear, p, solver) for p in ("exact", "approximate")):
        return False
    # One principle at a time, so that a coefficient above the band (the exact principle's
    # convex arc without active points) costs one solve and fit, not two.
    for principle in ("exact", "approximate"):
        result = solve(gear, principle, "kinematic", solver)
        if not result.success:
            return False
        try:
            synthesize_cs_flank(result, active_points(boundary_of(result, SEARCH)))
        except DesignError:
            return False
    return True


@dataclass(frozen=True)
class ConjugationBand:
    """The coefficients of a scan that conjugate: ``runs`` of (low, high), inclusive grid
    values, over ``scanned`` = (low, high) by ``step``; ``seconds`` the scan's time."""

    runs: tuple[tuple[float, float], ...]
    scanned: tuple[float, float]
    step: float
    seconds: float

    @property
    def empty(self) -> bool:
        return not self.runs

    def text(self) -> str:
        """``deformation_coefficient 0.995-1.005`` (runs joined by "and"), or what was
        scanned when no coefficient conjugates.

        Examples
        --------
        >>> ConjugationBand(((0.995, 1.005),), (0.8, 1.2), 0.0025, 1.0).text()
        'deformation_coefficient 0.995-1.005'
        >>> ConjugationBand((), (0.8, 1.2), 0.0025, 1.0).text()
        'no deformation_coefficient in 0.80-1.20 conjugates'
        """
        if self.empty:
            low, high = self.scanned
            return f"no deformation_coefficient in {_shown(low)}-{_shown(high)} conjugates"
        return "deformation_coefficient " + " and ".join(
            f"{_shown(low)}-{_shown(high)}" for low, high in self.runs)


def _shown(value: float) -> str:
    """A coefficient with 2 to 4 decimals, as many as the grid needs (0.995, 1.00, 0.9975)."""
    text = f"{value:.4f}".rstrip("0")
    whole, _, decimals = text.partition(".")
    return f"{whole}.{decimals.ljust(2, '0')}"


def conjugation_band(gear: GearParams, low: float = BAND_RANGE[0], high: float = BAND_RANGE[1],
                     step: float = BAND_STEP, solver: SolverParams | None = None,
                     progress=None) -> ConjugationBand:
    """Scan the deformation coefficient of ``gear`` (tooth, tooth counts and law kept) from
    ``low`` to ``high`` by ``step``; ``progress(done, total)`` after each coefficient.

    Coefficients that give an invalid gear (w0 over 10 % of r_m) count as not conjugating.
    A scan without ``progress`` is kept (the last 16, by gear without its coefficient), so
    that a process asks each gear once.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> conjugation_band(REFERENCE_GEAR, 0.99, 1.01, 0.005).runs
    ((0.995, 1.005),)
    """
    if progress is not None:
        return _scan(gear, low, high, step, solver, progress)
    # The scan does not depend on the gear's own coefficient: keep it by the rest.
    key = (*(getattr(gear, f.name) for f in dataclasses.fields(gear)
             if f.name != "wave_generator"), gear.wave_generator.law,
           float(low), float(high), float(step), solver)
    if key not in _KEPT:
        if len(_KEPT) >= 16:
            del _KEPT[next(iter(_KEPT))]
        _KEPT[key] = _scan(gear, low, high, step, solver, None)
    return _KEPT[key]


#: The last scans without progress, by gear (without its coefficient) and grid.
_KEPT: dict[tuple, ConjugationBand] = {}


def _scan(gear: GearParams, low: float, high: float, step: float,
          solver: SolverParams | None, progress) -> ConjugationBand:
    started = time.perf_counter()
    grid = np.round(np.arange(low, high + step / 2, step), 10)
    good = np.zeros(grid.size, dtype=bool)
    for i, kappa in enumerate(grid):
        try:
            good[i] = flank_conjugates(with_coefficient(gear, kappa), solver)
        except DesignError:
            good[i] = False
        if progress is not None:
            progress(i + 1, grid.size)
    edges = np.flatnonzero(np.diff(np.r_[0, good.astype(int), 0]))
    runs = tuple((float(grid[a]), float(grid[b - 1])) for a, b in zip(edges[::2], edges[1::2]))
    return ConjugationBand(runs=runs, scanned=(float(low), float(grid[-1])), step=float(step),
                           seconds=time.perf_counter() - started)
