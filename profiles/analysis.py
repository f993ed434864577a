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

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .deformation import DeformationModel, to_cs_frame
from .flank import FlankCurve, FlankFit, fit_principles
from .keys import PRINCIPLES
from .meshing import kinematic_equation
from .planar import polar_angle
from .swept import CSToothSpan, classify_pieces
from .tooth import SEGMENTS, DCAProfile

__all__ = ["BacklashTable", "backlash", "teeth_in_depth", "Trajectory", "trajectory",
           "MeshingAnalysis", "analyze", "analyze_fits"]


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
        theta = polar_angle(placed[i])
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
    """Both principles solved and fitted, their undercut classes and the four backlash tables.

    Keys: ``fits`` (the :class:`~strainwave.profiles.flank.FlankFit` of the active points,
    which holds the solution, the swept boundary, the flank and its polyline), ``spans``
    (the CS tooth's radial span the CTP pieces were judged in), ``classes`` and
    ``trajectories`` by principle ("exact", "approximate"); ``backlash`` by (CS principle,
    kinematics), so ``backlash["exact", "approximate"]`` is the CS made with the exact
    principle run on the approximate deformation model. ``results``, ``boundaries``,
    ``flanks`` and ``flank_curves`` read the fits.
    """

    fits: dict[str, FlankFit]
    spans: dict
    classes: dict
    teeth: int
    backlash: dict
    trajectories: dict
    seconds: float

    @property
    def results(self) -> dict:
        return {p: fit.result for p, fit in self.fits.items()}

    @property
    def boundaries(self) -> dict:
        return {p: fit.boundary for p, fit in self.fits.items()}

    @property
    def flanks(self) -> dict:
        return {p: fit.flank for p, fit in self.fits.items()}

    @property
    def flank_curves(self) -> dict:
        return {p: fit.curve for p, fit in self.fits.items()}


def analyze(gear, solver=None, trajectory_step_deg: float = 0.5,
            band: tuple[float, float] | None = None, progress=None,
            cs_tip_radius: float | None = None, cs_root_radius: float = math.inf
            ) -> MeshingAnalysis:
    """Run the whole meshing analysis of ``gear`` (see the module docstring): solve and fit
    both principles (:func:`~strainwave.profiles.flank.fit_principles`), then
    :func:`analyze_fits` (``cs_tip_radius``, ``cs_root_radius``: see there).
    ``progress(done, total)``, when given, is called after each of its eight steps (two
    solves with their fits, four backlash tables, two trajectories).

    Raises
    ------
    DesignError
        When a solution fails or a flank cannot be fitted.
    """
    started = time.perf_counter()

    def first(done: int, total: int) -> None:
        progress(done, total + 6)

    def then(done: int, total: int) -> None:
        progress(done + 2, total + 2)

    fits = fit_principles(gear, solver, first if progress is not None else None)
    analysis = analyze_fits(fits, trajectory_step_deg, band,
                            then if progress is not None else None, cs_tip_radius,
                            cs_root_radius)
    return dataclasses.replace(analysis, seconds=time.perf_counter() - started)


def analyze_fits(fits: dict[str, FlankFit], trajectory_step_deg: float = 0.5,
                 band: tuple[float, float] | None = None, progress=None,
                 cs_tip_radius: float | None = None,
                 cs_root_radius: float = math.inf) -> MeshingAnalysis:
    """The meshing analysis of both principles' active-point fits (``fits`` by principle,
    as :func:`~strainwave.profiles.flank.fit_principles` makes them).

    The CS flank of each principle is the paper's two-arc flank fitted to the *active* CTP
    points only (those on the swept boundary to 0.1 um), so that nothing the FS would cut away
    is kept. The CTP pieces are judged within the CS tooth's radial span, from
    ``cs_tip_radius`` (default: the end of that principle's fitted flank, where the built CS
    ends) to ``cs_root_radius`` (mm; default: no limit, since every CS root clears the FS tip
    at the major axis, the top of the swept region). ``progress(done, total)``, when given,
    is called after each of its six steps (four backlash tables, two trajectories).
    """
    started = time.perf_counter()
    principles = PRINCIPLES
    steps = iter(range(1, 7))

    def step(value):
        if progress is not None:
            progress(next(steps), 6)
        return value

    results = {p: fit.result for p, fit in fits.items()}
    curves = {p: fit.curve for p, fit in fits.items()}
    spans = {p: CSToothSpan(float(np.hypot(*fit.flank.tip_point)) if cs_tip_radius is None
                            else cs_tip_radius, cs_root_radius)
             for p, fit in fits.items()}
    classes = {p: classify_pieces(fit.result, fit.boundary, spans[p]) for p, fit in fits.items()}
    exact = results["exact"]
    teeth = teeth_in_depth(exact.model, exact.profile, curves["exact"].tip_radius)
    tables = {(cs, kin): step(backlash(results[kin].model, results[kin].profile, curves[cs],
                                       teeth, band))
              for cs in principles for kin in principles}
    wg = -np.radians(np.arange(0.0, 90.0 + 1e-9, trajectory_step_deg))
    trajectories = {p: step(trajectory(results[p].model, results[p].profile, wg, curves[p]))
                    for p in principles}
    return MeshingAnalysis(fits=dict(fits), spans=spans, classes=classes, teeth=teeth,
                           backlash=tables,
                           trajectories=trajectories, seconds=time.perf_counter() - started)
