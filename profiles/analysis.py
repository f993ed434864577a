"""Meshing analysis: the FS tooth's motion trajectory and the backlash of every tooth.

Frames and signs as in :mod:`strainwave.profiles.solver` (errata 4): the right flank of the
FS tooth meshes with the right flank of the CS tooth space while the tooth is on the side
phi < 0 of the major axis; WG angles on that side are negative (phi_H = (z1/z2) phi), and the
trajectory "WG from 0 to 90 deg" runs over phi_H from 0 to -90 deg.

Backlash definitions (both in mm inside, um in reports):

* ``normal`` backlash of tooth i: the signed shortest distance between the FS right flank
  (tip corner A to root D) of tooth i, placed at WG angle 0, and the right flank of the CS
  tooth space it sits in; > 0 is clearance, < 0 interference (the FS point is inside the CS
  material).
* ``circumferential`` backlash: the smallest arc length r (theta_FS(r) - theta_CS(r))
  between the two flanks along circles of radius r in a stated band (default: the CS pitch
  circle m z2/2 +- 0.05 mm); None where the FS flank does not reach the band.

Tooth i (1 on the WG major axis) has the undeformed angle phi_i = -(i - 1) 2 pi / z1 at WG
angle 0 and sits in CS tooth space i (polar angle -(i - 1) 2 pi / z2). Rotated by
+(i - 1) 2 pi / z2 into the frame of space #1 it is exactly tooth #1 placed at the solver
parameter of phi_i (the WG then at (z1/z2) phi_i): both are rotations by the same angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .deformation import DeformationModel, to_cs_frame
from .keys import PRINCIPLES
from .meshing import kinematic_equation
from .tooth import SEGMENTS, DCAProfile

__all__ = ["PolylineDistance", "FlankCurve", "BacklashTable", "backlash", "teeth_in_depth", "Trajectory",
           "trajectory", "rotate", "MeshingAnalysis", "analyze"]


def rotate(points: np.ndarray, angle: float | np.ndarray) -> np.ndarray:
    """Rotate CS-frame points counter-clockwise by ``angle`` (rad) about the gear centre."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    x, y = points[..., 0:1], points[..., 1:2]
    return np.concatenate([c * x - s * y, s * x + c * y], axis=-1)


class PolylineDistance:
    """Shortest distance from points to a polyline: the nearest vertex (k-d tree), then the
    two segments beside it (exact for a polyline sampled densely against the distances)."""

    def __init__(self, polyline: np.ndarray) -> None:
        self.points = np.asarray(polyline, dtype=float)
        self.tree = cKDTree(self.points)

    def __call__(self, points: np.ndarray, bound: float = np.inf) -> np.ndarray:
        """Distances (mm); inf for points farther than ``bound`` from every vertex (such
        queries are also the slow ones: a k-d tree of a curve searches long for far points)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        gap_to_vertex, k = self.tree.query(points, distance_upper_bound=bound)
        far = ~np.isfinite(gap_to_vertex)
        n = len(self.points)
        k = np.where(far, 0, k)
        best = np.full(len(points), np.inf)
        for first in (np.clip(k - 1, 0, n - 2), np.clip(k, 0, n - 2)):
            a = self.points[first]
            d = self.points[first + 1] - a
            u = np.clip(np.einsum("ij,ij->i", points - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
            gap = points - a - u[:, None] * d
            best = np.minimum(best, np.hypot(gap[:, 0], gap[:, 1]))
        return np.where(far, np.inf, best)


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
        self._angle_up = np.arctan2(-points[::-1, 0], points[::-1, 1])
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
        angle = np.arctan2(-probe[:, 0], probe[:, 1])
        ref = np.arctan2(-self.points[:, 0], self.points[:, 1])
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
        theta = np.arctan2(-points[:, 0], points[:, 1])
        flank_theta = self.angle_at(np.clip(radius, self.tip_radius, self.root_radius))
        space_side = theta >= flank_theta
        sign = np.where(space_side | (radius < self.tip_radius), 1.0, -1.0)
        return sign * best


@dataclass(frozen=True)
class BacklashTable:
    """Backlash of teeth 1..n for one CS flank under one deformation model (mm)."""

    tooth: np.ndarray
    phi: np.ndarray
    phi1: np.ndarray
    normal: np.ndarray
    normal_at_s: np.ndarray
    circumferential: np.ndarray
    band: tuple[float, float]


def teeth_in_depth(model: DeformationModel, profile: DCAProfile, cs_tip_radius: float,
                   limit: int | None = None) -> int:
    """How many teeth, from #1 on the major axis along the engagement side, reach into the
    CS tooth depth (their tip corner A lies outside the CS tip circle)."""
    z1 = model.gear.flexspline_teeth
    limit = limit or z1 // 4
    phi = -np.arange(limit) * 2 * math.pi / z1
    tip = to_cs_frame(model.kinematics(model.q_of_phi(phi)), profile.point(0.0))
    outside = np.hypot(tip[:, 0], tip[:, 1]) > cs_tip_radius
    return int(np.argmin(outside)) if not outside.all() else limit


def backlash(model: DeformationModel, profile: DCAProfile, flank: FlankCurve, teeth: int,
             band: tuple[float, float] | None = None, samples: int = 4000) -> BacklashTable:
    """Normal and circumferential backlash of FS teeth 1..``teeth`` at WG angle 0."""
    gear = model.gear
    z1 = gear.flexspline_teeth
    if band is None:
        pitch = gear.module * gear.circular_spline_teeth / 2
        band = (pitch - 0.05, pitch + 0.05)
    index = np.arange(teeth)
    phi = -index * 2 * math.pi / z1
    q = model.q_of_phi(phi)
    kin = model.kinematics(q)
    s = np.linspace(0.0, profile.length, samples)
    placed = to_cs_frame(model.kinematics(q[:, None]), profile.point(s)[None, :, :])
    normal = np.empty(teeth)
    at_s = np.empty(teeth)
    circumferential = np.full(teeth, np.nan)
    band_radii = np.linspace(band[0], band[1], 201)
    for i in range(teeth):
        d = flank.signed_distance(placed[i])
        k = int(np.argmin(d))
        normal[i], at_s[i] = d[k], s[k]
        r = np.hypot(placed[i, :, 0], placed[i, :, 1])
        theta = np.arctan2(-placed[i, :, 0], placed[i, :, 1])
        within = (band_radii >= r.min()) & (band_radii <= r.max())
        if within.any():
            fs_theta = np.interp(band_radii[within], r[::-1], theta[::-1])
            gap = band_radii[within] * (fs_theta - flank.angle_at(band_radii[within]))
            if np.isfinite(gap).any():
                circumferential[i] = np.nanmin(gap)
    return BacklashTable(tooth=index + 1, phi=phi, phi1=kin.phi1, normal=normal,
                         normal_at_s=at_s, circumferential=circumferential, band=band)


@dataclass(frozen=True)
class Trajectory:
    """FS tooth #1 in the CS frame while the WG turns (angles in rad, lengths in mm).

    ``conjugate_s`` and ``conjugate_segment`` list, per WG angle, the FS points that satisfy
    the meshing equation there (dual conjugation: up to two); ``nearest_s``/``gap`` give the
    FS point nearest the CS flank and its signed clearance (NaN without a flank).
    """

    wave_generator_angle: np.ndarray
    q: np.ndarray
    phi1: np.ndarray
    tip_center: np.ndarray
    right_flank: np.ndarray
    left_flank: np.ndarray
    conjugate_s: list[np.ndarray]
    conjugate_segment: list[list[str]]
    nearest_s: np.ndarray
    gap: np.ndarray


def trajectory(model: DeformationModel, profile: DCAProfile, wave_generator_angles: np.ndarray,
               flank: FlankCurve | None = None, samples: int = 1200) -> Trajectory:
    """Path of FS tooth #1 (tip centre, both flanks) in the CS frame at the given WG angles
    (rad, <= 0 on the right flank's side), with its conjugate points and its clearance."""
    wg = np.asarray(wave_generator_angles, dtype=float)
    q = model.q_of_wave_generator_angle(wg)
    kin = model.kinematics(q)
    s = np.linspace(0.0, profile.length, samples)
    sample = profile.evaluate(s)
    placed_kin = model.kinematics(q[:, None])
    right = to_cs_frame(placed_kin, sample.point[None, :, :])
    left = to_cs_frame(placed_kin, (sample.point * [-1.0, 1.0])[None, :, :])
    tip_center = to_cs_frame(kin, np.array([0.0, profile.point(0.0)[1]]))
    # Conjugate points: sign changes of the meshing equation along s, all refined together by
    # bisection (50 halvings of a 0.4 um bracket: to rounding).
    f = kinematic_equation(sample.point[None, :, :], sample.normal[None, :, :], placed_kin)
    rows, cols = np.nonzero(np.sign(f[:, :-1]) * np.sign(f[:, 1:]) <= 0)
    lo, hi, f_lo = s[cols], s[cols + 1], f[rows, cols]
    kin_rows = model.kinematics(q[rows])
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        ev = profile.evaluate(mid)
        f_mid = kinematic_equation(ev.point, ev.normal, kin_rows)
        same = np.sign(f_mid) == np.sign(f_lo)
        lo, f_lo, hi = np.where(same, mid, lo), np.where(same, f_mid, f_lo), np.where(same, hi, mid)
    root = 0.5 * (lo + hi)
    conj_s, conj_seg = [], []
    for j in range(len(wg)):
        # A root exactly on a sample shows up in two neighbouring brackets: keep it once.
        found = np.unique(np.round(root[rows == j], 12))
        conj_s.append(found)
        conj_seg.append([SEGMENTS[int(i)] for i in profile.segment_index(found)])
    nearest = np.full(len(wg), np.nan)
    gap = np.full(len(wg), np.nan)
    if flank is not None:
        d = flank.signed_distance(right.reshape(-1, 2)).reshape(len(wg), -1)
        k = np.argmin(d, axis=1)
        nearest, gap = s[k], d[np.arange(len(wg)), k]
    return Trajectory(wave_generator_angle=wg, q=q, phi1=kin.phi1, tip_center=tip_center,
                      right_flank=right, left_flank=left, conjugate_s=conj_s,
                      conjugate_segment=conj_seg, nearest_s=nearest, gap=gap)


@dataclass(frozen=True)
class MeshingAnalysis:
    """Both principles solved, their swept regions, CS flanks and the four backlash tables.

    Keys: ``results``, ``boundaries``, ``spans`` (the CS tooth's radial span the CTP pieces
    were judged in), ``classes``, ``flanks`` and ``trajectories`` by principle ("exact",
    "approximate"); ``backlash`` by (CS principle, kinematics), so
    ``backlash["exact", "approximate"]`` is the CS made with the exact principle run on the
    approximate deformation model.
    """

    results: dict
    boundaries: dict
    spans: dict
    classes: dict
    flanks: dict
    flank_curves: dict
    teeth: int
    backlash: dict
    trajectories: dict
    seconds: float


def analyze(gear, solver=None, trajectory_step_deg: float = 0.5,
            band: tuple[float, float] | None = None, progress=None,
            cs_tip_radius: float | None = None, cs_root_radius: float = math.inf
            ) -> MeshingAnalysis:
    """Run the whole meshing analysis of ``gear`` (see the module docstring).

    The CS flank of each principle is the paper's two-arc flank fitted to the *active* CTP
    points only (those on the swept boundary to 0.1 um), so that nothing the FS would cut away
    is kept. The CTP pieces are judged within the CS tooth's radial span, from
    ``cs_tip_radius`` (default: the end of that principle's fitted flank, where the built CS
    ends) to ``cs_root_radius`` (mm; default: no limit, since every CS root clears the FS tip
    at the major axis, the top of the swept region). ``progress(done, total)``, when given, is
    called after each of its ten steps (two solves, two fits, four backlash tables, two
    trajectories).
    """
    import time

    from .fitting import sample_cs_flank
    from .params import SolverParams
    from .solver import solve
    from .swept import CSToothSpan, classify_pieces, fit_active_flank

    started = time.perf_counter()
    solver = solver or SolverParams()
    principles = PRINCIPLES
    steps = iter(range(1, 11))

    def step(value):
        if progress is not None:
            progress(next(steps), 10)
        return value

    results = {p: step(solve(gear, p, "kinematic", solver)) for p in principles}
    boundaries, spans, classes, flanks, curves = {}, {}, {}, {}, {}
    for p, result in results.items():
        fit = fit_active_flank(result)
        boundaries[p] = fit.boundary
        tip = float(np.hypot(*fit.flank.tip_point)) if cs_tip_radius is None else cs_tip_radius
        spans[p] = CSToothSpan(tip, cs_root_radius)
        classes[p] = classify_pieces(result, fit.boundary, spans[p])
        flanks[p] = fit.flank
        curves[p] = step(FlankCurve(sample_cs_flank(fit.flank)))
    exact = results["exact"]
    teeth = teeth_in_depth(exact.model, exact.profile, curves["exact"].tip_radius)
    tables = {(cs, kin): step(backlash(results[kin].model, results[kin].profile, curves[cs],
                                       teeth, band))
              for cs in principles for kin in principles}
    wg = -np.radians(np.arange(0.0, 90.0 + 1e-9, trajectory_step_deg))
    trajectories = {p: step(trajectory(results[p].model, results[p].profile, wg, curves[p]))
                    for p in principles}
    return MeshingAnalysis(results=results, boundaries=boundaries, spans=spans, classes=classes,
                           flanks=flanks, flank_curves=curves, teeth=teeth, backlash=tables,
                           trajectories=trajectories, seconds=time.perf_counter() - started)
