"""Where a rigidly placed DCA flank crosses circles about the gear centre, in closed form.

A tooth placed by a deformation model is a rigid motion of the tooth frame (errata 4):
r2 = R(beta) r1 + t with t = rho (-sin dphi, cos dphi). The circle |r2| = r about the gear
centre is, in the tooth frame, the circle of radius r about c = -R(beta)^T t, so its crossing
with each segment of the flank is a circle-circle or circle-line intersection:

=========  =====================================  ==========================================
segment    tooth-frame curve                      crossing with |p - c| = r
=========  =====================================  ==========================================
convex     O_a + rho_a (cos u, sin u), u from     w . (cos u, sin u) = (r^2 - rho_a^2 - |w|^2)
           alpha_a (A) down to delta_L (B)        / (2 rho_a), w = O_a - c
tangent    B + v (sin delta_L, -cos delta_L),     v^2 + 2 v (B - c).tau + |B - c|^2 - r^2 = 0
           v in [0, h_l]
concave    O_f - rho_f (cos u, sin u), u from     w . (cos u, sin u) = (|w|^2 + rho_f^2 - r^2)
           delta_L (C) up to theta_D (D)          / (2 rho_f), w = O_f - c
=========  =====================================  ==========================================

w . (cos u, sin u) = |w| cos(u - angle(w)) gives two candidate angles; the one on the
segment is kept. The radius falls monotonically along a working flank from A to D, so each
circle meets it at most once, on the segment whose end radii bracket r. One Newton step on
s then polishes the root (it matters only where a circle is nearly tangent to an arc, where
the arccosine loses half the digits).
"""

from __future__ import annotations

import numpy as np

from .deformation import Kinematics
from .tooth import DCAProfile

__all__ = ["flank_circle_crossing"]


def _pick(candidates: tuple[np.ndarray, np.ndarray], lo: float, hi: float) -> np.ndarray:
    """Of two candidate parameters the one on [lo, hi] (the nearer one when rounding puts
    both just outside), clipped to it."""
    outside = [np.maximum(lo - c, 0.0) + np.maximum(c - hi, 0.0) for c in candidates]
    return np.clip(np.where(outside[0] <= outside[1], *candidates), lo, hi)


def _arc_angles(w: np.ndarray, k: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The angle u on [lo, hi] with w . (cos u, sin u) = k."""
    length = np.hypot(w[..., 0], w[..., 1])
    phase = np.arctan2(w[..., 1], w[..., 0])
    half = np.arccos(np.clip(k / length, -1.0, 1.0))
    mid = 0.5 * (lo + hi)
    # Both candidates brought to the turn nearest the segment.
    first = mid + np.remainder(phase + half - mid + np.pi, 2 * np.pi) - np.pi
    second = mid + np.remainder(phase - half - mid + np.pi, 2 * np.pi) - np.pi
    return _pick((first, second), lo, hi)


def flank_circle_crossing(profile: DCAProfile, kin: Kinematics,
                          radii: np.ndarray) -> np.ndarray:
    """Arc length s (mm) at which the right flank, placed by ``kin``, crosses the circle of
    radius ``radii`` about the gear centre; NaN where the flank does not reach that radius.
    ``kin`` and ``radii`` broadcast against each other."""
    radii = np.asarray(radii, dtype=float)
    shape = np.broadcast_shapes(np.shape(kin.beta), radii.shape)
    cos_b, sin_b = np.cos(kin.beta), np.sin(kin.beta)
    tx, ty = -kin.rho * np.sin(kin.delta_phi), kin.rho * np.cos(kin.delta_phi)
    # The gear centre in the tooth frame: c = -R(beta)^T t.
    centre = np.stack(np.broadcast_arrays(-(cos_b * tx + sin_b * ty),
                                          -(-sin_b * tx + cos_b * ty)), axis=-1)
    centre = np.broadcast_to(centre, shape + (2,))
    r = np.broadcast_to(radii, shape)
    corners = profile.point(profile.breakpoints)                     # A, B, C, D
    corner_radius = [np.hypot(*np.moveaxis(corner - centre, -1, 0)) for corner in corners]
    on_flank = (corner_radius[0] >= r) & (corner_radius[3] <= r)
    _, l1, l2, l3 = profile.breakpoints
    delta = profile.pressure_angle

    w = profile.convex_center - centre
    k = (r**2 - profile.convex_radius**2 - np.sum(w * w, axis=-1)) / (2 * profile.convex_radius)
    convex_s = profile.convex_radius * (profile.tip_angle
                                        - _arc_angles(w, k, delta, profile.tip_angle))

    tau = np.array([np.sin(delta), -np.cos(delta)])
    b_minus_c = corners[1] - centre
    half_b = np.sum(b_minus_c * tau, axis=-1)
    root = np.sqrt(np.maximum(half_b**2 - (np.sum(b_minus_c**2, axis=-1) - r**2), 0.0))
    tangent_s = l1 + _pick((-half_b - root, -half_b + root), 0.0, l2 - l1)

    w = profile.concave_center - centre
    k = (np.sum(w * w, axis=-1) + profile.concave_radius**2 - r**2) / (2 * profile.concave_radius)
    concave_s = l2 + profile.concave_radius * (_arc_angles(w, k, delta, profile.root_angle)
                                               - delta)

    s = np.where(r >= corner_radius[1], convex_s,
                 np.where(r >= corner_radius[2], tangent_s, concave_s))
    # One Newton step on |p(s) - c| = r (dr/ds = (p - c) . tangent / |p - c|), kept on the
    # flank and only where it brings the radius closer.
    sample = profile.evaluate(s.ravel())
    offset = sample.point.reshape(shape + (2,)) - centre
    now = np.hypot(offset[..., 0], offset[..., 1])
    slope = np.sum(offset * sample.tangent.reshape(shape + (2,)), axis=-1) / now
    with np.errstate(divide="ignore", invalid="ignore"):
        polished = np.clip(s - (now - r) / slope, 0.0, l3)
    moved = profile.point(polished.ravel()).reshape(shape + (2,)) - centre
    better = np.abs(np.hypot(moved[..., 0], moved[..., 1]) - r) < np.abs(now - r)
    s = np.where(better & np.isfinite(polished), polished, s)
    return np.where(on_flank, s, np.nan)
