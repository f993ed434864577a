"""Conjugate solver: every conjugate angle of every profile point, the two conjugate
existent domains (CED-1, CED-2) and the conjugate tooth profiles (CTP) of the CS.

For each sampled arc length s of the right flank the meshing equation f(s, q) = 0 is solved
for the solver parameter q over one half turn of the elliptical neutral curve,
q in [-90, 90) deg (the other half turn repeats it one CS pitch further). Roots are bracketed
by sign changes on a grid and refined, all at once, by a bracketed Illinois (modified regula
falsi) iteration: a root is never reported outside its bracket, none is reported twice.

Conventions (errata 4): the right flank of the FS tooth meshes at phi1 < 0; the left flank
mirrors it at phi1 > 0. In delta_phi = phi1 - phi_H the WG major axis sits at the polar angle
-phi_H, so a growing phi_H turns the WG clockwise and brings the teeth at phi1 < 0 towards the
major axis: the right flank meshes while its tooth enters for a clockwise WG and while it
leaves for a counter-clockwise one. CED-1 is, for each s, the conjugate angle nearer the major axis (smaller |phi1|),
CED-2 the next one. Angles are reported as phi1, the deformed-curve angle, for both principles.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .deformation import (DeformationModel, Kinematics, deformation_model, rotate_to_cs_frame,
                          to_cs_frame)
from .keys import Principle
from .meshing import Method, meshing_equation
from .params import GearParams, SolverParams
from .tolerances import DEFAULT_TOLERANCES, Tolerances
from .tooth import SEGMENTS, DCAProfile, Segment

__all__ = ["solve", "ConjugateResult", "DomainResult", "CTPPiece", "DOMAINS", "find_roots"]

DOMAINS: tuple[str, str] = ("CED-1", "CED-2")
_MAX_ITERATIONS = 200


@dataclass(frozen=True)
class CTPPiece:
    """One conjugate tooth profile piece: a domain (CED-1/CED-2) x a FS segment.

    Attributes
    ----------
    domain, segment : str
    s : (n,) arc lengths on the FS right flank (mm)
    q : (n,) solver parameter of the conjugate position (rad)
    phi1 : (n,) conjugate angle on the deformed curve (rad)
    wave_generator_angle : (n,) WG angle of the conjugate position, (z1/z2) phi (rad)
    points : (n, 2) CTP in the CS frame (mm)
    normals : (n, 2) outward FS normal at the contact, in the CS frame
    residual : (n,) meshing residual at the root (mm/rad)
    """

    domain: str
    segment: Segment
    s: np.ndarray
    q: np.ndarray
    phi1: np.ndarray
    wave_generator_angle: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    residual: np.ndarray

    @property
    def size(self) -> int:
        return int(self.s.size)


@dataclass(frozen=True)
class DomainResult:
    """A conjugate existent domain, as its three pieces (convex, tangent, concave)."""

    name: str
    pieces: tuple[CTPPiece, ...]

    def piece(self, segment: Segment) -> CTPPiece:
        for p in self.pieces:
            if p.segment == segment:
                return p
        raise KeyError(f"{self.name} has no {segment} piece")


@dataclass(frozen=True)
class ConjugateResult:
    """Everything the solver found for one principle and one meshing method.

    ``success`` is False with a ``message`` when the design has no dual conjugation over the
    whole profile (some s with fewer or more than two roots) or a root did not converge; the
    pieces are still returned for what was found.
    """

    gear: GearParams
    principle: Principle
    method: Method
    profile: DCAProfile
    model: DeformationModel
    s: np.ndarray
    roots_per_s: np.ndarray
    domains: tuple[DomainResult, ...]
    max_residual: float
    success: bool
    status: str
    message: str
    seconds: float
    solver: SolverParams = field(repr=False)

    @property
    def root_count_histogram(self) -> dict[int, int]:
        """Number of sampled s (value) that have a given number of conjugate angles (key)."""
        counts, freq = np.unique(self.roots_per_s, return_counts=True)
        return {int(c): int(f) for c, f in zip(counts, freq)}

    def domain(self, name: str) -> DomainResult:
        for d in self.domains:
            if d.name == name:
                return d
        raise KeyError(f"no domain {name!r}; domains are {[d.name for d in self.domains]}")

    def piece(self, domain: str, segment: Segment) -> CTPPiece:
        return self.domain(domain).piece(segment)


def find_roots(f_grid: np.ndarray, q_grid: np.ndarray,
               f_pairs, tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All roots of f(i, q) for each row i of ``f_grid`` (f sampled at ``q_grid``).

    ``f_pairs(rows, q)`` evaluates f at one q per row index. Returns (row, root, converged)
    sorted by row then root. Exact zeros on the grid count once.
    """
    sign = np.sign(f_grid)
    rows_z, cols_z = np.nonzero(sign == 0)
    rows_b, cols_b = np.nonzero(sign[:, :-1] * sign[:, 1:] < 0)
    lo = q_grid[cols_b].copy()
    hi = q_grid[cols_b + 1].copy()
    f_lo = f_grid[rows_b, cols_b].copy()
    f_hi = f_grid[rows_b, cols_b + 1].copy()
    active = np.ones(lo.shape, dtype=bool)
    last_side = np.zeros(lo.shape, dtype=np.int8)
    for _ in range(_MAX_ITERATIONS):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        a, b, fa, fb = lo[idx], hi[idx], f_lo[idx], f_hi[idx]
        c = (a * fb - b * fa) / (fb - fa)
        # Guard the secant against rounding at the bracket ends: fall back to the midpoint.
        bad = ~((c > a) & (c < b))
        c[bad] = 0.5 * (a[bad] + b[bad])
        fc = f_pairs(rows_b[idx], c)
        left = np.sign(fc) == np.sign(fa)      # root in [c, b]: move lo
        right = ~left & (fc != 0)
        hit = fc == 0
        # Illinois: halve the stale end's value when the same end moved twice in a row.
        stale_hi = left & (last_side[idx] == 1)
        stale_lo = right & (last_side[idx] == -1)
        f_hi[idx[stale_hi]] *= 0.5
        f_lo[idx[stale_lo]] *= 0.5
        lo[idx[left]], f_lo[idx[left]] = c[left], fc[left]
        hi[idx[right]], f_hi[idx[right]] = c[right], fc[right]
        lo[idx[hit]] = hi[idx[hit]] = c[hit]
        last_side[idx] = np.where(left, 1, np.where(right, -1, 0))
        done = hit | (hi[idx] - lo[idx] <= tolerance)
        active[idx[done]] = False
    # Report the bracket end with the smaller |f| (both are inside the bracket).
    root = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    rows = np.concatenate([rows_b, rows_z])
    roots = np.concatenate([root, q_grid[cols_z]])
    converged = np.concatenate([~active, np.ones(rows_z.size, dtype=bool)])
    order = np.lexsort((roots, rows))
    return rows[order], roots[order], converged[order]


def solve(gear: GearParams, principle: Principle = "exact", method: Method = "kinematic",
          solver: SolverParams = SolverParams(),
          tolerances: Tolerances = DEFAULT_TOLERANCES) -> ConjugateResult:
    """Solve the conjugate principle of ``gear``: CEDs and CTPs of the right flank.

    Parameters
    ----------
    gear : GearParams
    principle : "exact" or "approximate"
        Deformation model substituted into the meshing equation.
    method : "kinematic" or "envelope"
        Meshing equation: modified kinematic method or envelope theory.
    solver : SolverParams
        Sampling of s and of the bracketing grid.
    tolerances : Tolerances

    Returns
    -------
    ConjugateResult

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR, solve
    >>> result = solve(REFERENCE_GEAR)
    >>> result.root_count_histogram
    {2: 1200}
    """
    started = time.perf_counter()
    profile = DCAProfile(gear.tooth)
    model = deformation_model(gear, principle, tolerances)
    s = profile.samples(solver.profile_samples, solver.min_segment_samples)
    sample = profile.evaluate(s)
    q_grid = np.linspace(-math.pi / 2, math.pi / 2, solver.angle_grid_points)
    kin_grid = model.kinematics(q_grid)
    f_grid = meshing_equation(method, sample.point[:, None, :], sample.normal[:, None, :],
                              sample.tangent[:, None, :], kin_grid)

    def f_pairs(rows: np.ndarray, q: np.ndarray) -> np.ndarray:
        return meshing_equation(method, sample.point[rows], sample.normal[rows],
                                sample.tangent[rows], model.kinematics(q))

    rows, roots, converged = find_roots(f_grid, q_grid, f_pairs, tolerances.root_angle_rad)
    # q = +90 deg is the start of the next half turn; a root exactly there is its -90 deg twin.
    keep = roots < math.pi / 2
    rows, roots, converged = rows[keep], roots[keep], converged[keep]
    kin = model.kinematics(roots)
    residual = np.abs(f_pairs(rows, roots))
    roots_per_s = np.bincount(rows, minlength=s.size)

    rank = _rank_by_distance_to_major_axis(rows, np.abs(kin.phi1), s.size)
    domain_of_root = _assign_domains(rows, rank, roots_per_s, roots)
    ctp = to_cs_frame(kin, sample.point[rows])
    ctp_normal = rotate_to_cs_frame(kin, sample.normal[rows])

    domains = []
    for d, name in enumerate(DOMAINS):
        pieces = []
        for segment in SEGMENTS:
            lo, hi = profile.segment_range(segment)
            sel = np.nonzero((domain_of_root == d) & (s[rows] >= lo) & (s[rows] <= hi))[0]
            pieces.append(_piece(name, segment, s[rows[sel]], kin, sel, ctp[sel],
                                 ctp_normal[sel], residual[sel]))
        domains.append(DomainResult(name=name, pieces=tuple(pieces)))

    histogram = dict(zip(*np.unique(roots_per_s, return_counts=True)))
    problems = []
    if set(histogram) != {2}:
        shown = ", ".join(f"{int(c)} roots at {int(n)} of {s.size} s" for c, n in histogram.items())
        problems.append(f"not dual conjugate over the whole flank: {shown}")
    if not np.all(converged):
        problems.append(f"{int(np.sum(~converged))} roots did not converge to "
                        f"{tolerances.root_angle_rad:g} rad")
    max_residual = float(residual.max()) if residual.size else 0.0
    if max_residual > tolerances.residual_mm:
        problems.append(f"largest meshing residual {max_residual:.3g} mm/rad exceeds "
                        f"{tolerances.residual_mm:g}")
    success = not problems
    return ConjugateResult(
        gear=gear, principle=principle, method=method, profile=profile, model=model, s=s,
        roots_per_s=roots_per_s, domains=tuple(domains), max_residual=max_residual,
        success=success, status="ok" if success else "incomplete",
        message="dual conjugation over the whole flank" if success else "; ".join(problems),
        seconds=time.perf_counter() - started, solver=solver,
    )


def _rank_by_distance_to_major_axis(rows: np.ndarray, distance: np.ndarray, n: int) -> np.ndarray:
    """0 for the root of each row nearest the major axis, 1 for the next, ..."""
    order = np.lexsort((distance, rows))
    rank = np.empty(rows.size, dtype=int)
    first = np.searchsorted(rows[order], np.arange(n))
    rank[order] = np.arange(rows.size) - first[rows[order]]
    return rank


def _assign_domains(rows: np.ndarray, rank: np.ndarray, roots_per_s: np.ndarray,
                    roots: np.ndarray) -> np.ndarray:
    """Domain index (0 = CED-1, 1 = CED-2, -1 = neither) of every root.

    Where an s has two or more roots the nearest two are CED-1 and CED-2. A lone root joins the
    domain whose root at the nearest dual-conjugate s is closer to it (continuity along s).
    """
    domain = np.where(rank < 2, rank, -1)
    dual_rows = np.nonzero(roots_per_s >= 2)[0]
    lone = np.nonzero(roots_per_s[rows] == 1)[0]
    if lone.size and dual_rows.size:
        nearest = dual_rows[np.abs(dual_rows[None, :] - rows[lone, None]).argmin(axis=1)]
        ced = [np.array([roots[(rows == r) & (rank == k)][0] for r in nearest]) for k in (0, 1)]
        domain[lone] = np.where(np.abs(roots[lone] - ced[0]) <= np.abs(roots[lone] - ced[1]), 0, 1)
    return domain


def _piece(domain: str, segment: Segment, s: np.ndarray, kin: Kinematics, sel: np.ndarray,
           points: np.ndarray, normals: np.ndarray, residual: np.ndarray) -> CTPPiece:
    return CTPPiece(domain=domain, segment=segment, s=s, q=kin.q[sel], phi1=kin.phi1[sel],
                    wave_generator_angle=kin.wave_generator_angle[sel], points=points,
                    normals=normals, residual=residual)
