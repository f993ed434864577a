"""Deformation of the flexspline by the wave generator, and the placement of an FS tooth.

Symbols (errata 4 fixes what the paper leaves open):

===============  ===========================================================================
symbol           meaning
===============  ===========================================================================
r_m              neutral-layer radius of the undeformed FS (mm)
w0               radial deformation at the major axis (mm)
phi              angle of a material point on the undeformed neutral circle (rad)
phi1             polar angle of the same point on the deformed neutral curve (rad), from the
                 WG major axis, counter-clockwise positive
rho              polar radius of the deformed neutral curve, r_m + w (mm)
w, v             radial and tangential displacement (mm)
mu               angle between the radius and the normal of the neutral curve (rad)
F                phi = F(phi1) = integral_0^phi1 sqrt(rho^2 + rho'^2) / r_m (inextensible)
phi_H            wave generator angle, (z1/z2) * phi (CS fixed, FS output)
delta_phi        polar angle of the tooth's neutral point in the CS frame, phi1 - phi_H
beta             rotation of the tooth frame in the CS frame, delta_phi - mu
===============  ===========================================================================

FS tooth frame -> CS frame: r2 = R(beta) r1 + rho * (-sin(delta_phi), cos(delta_phi)).

Two models share one interface, :class:`DeformationModel`, evaluated at the *solver
parameter* q:

* ``exact``: q = phi1; rho(phi1) is the law's polar radius at polar angle phi1,
  mu = atan(rho'/rho), delta_phi = phi1 - (z1/z2) F(phi1).
* ``approximate``: q = phi (the paper's small-derivative model); rho = r_m + w(phi),
  mu = w'(phi)/r_m, v = -integral_0^phi w, delta_phi = (z2-z1)/z2 phi + v/r_m and the
  deformed-curve angle reported for it is phi1 = phi + v/r_m.

Integrals of the periodic laws are evaluated as Fourier series (spectrally accurate, about
1e-16 rad), so F, its inverse and v are exact to rounding and vectorised.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, fields
from typing import Callable

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe

from .errors import DesignError
from .keys import PRINCIPLES, WAVE_GENERATOR_LAWS, Principle
from .params import GearParams
from .tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = [
    "Kinematics",
    "NeutralCurve",
    "DeformationModel",
    "ExactDeformation",
    "ApproximateDeformation",
    "deformation_model",
    "to_cs_frame",
    "rotate_to_cs_frame",
]


class NeutralCurve:
    """Polar radius rho(psi) of the deformed neutral layer and its first two derivatives.

    ``ellipse``: semi-major a = r_m + w0 on the major axis (psi = 0), semi-minor b solved so
    that the perimeter is 2*pi*r_m. ``cosine``: rho = r_m + w0*cos(2*psi).
    """

    def __init__(self, neutral_radius: float, radial_deformation: float, law: str) -> None:
        self.neutral_radius = neutral_radius
        self.radial_deformation = radial_deformation
        self.law = law
        if law == "ellipse":
            a = neutral_radius + radial_deformation
            target = 2 * math.pi * neutral_radius
            # Perimeter 4 a E(1 - b^2/a^2) grows with b; it equals 2 pi r_m between b = r_m - 2 w0
            # (too short for small w0) and b = r_m (too long).
            self.semi_major = a
            self.semi_minor = brentq(lambda b: 4 * a * ellipe(1 - (b / a) ** 2) - target,
                                     max(neutral_radius - 3 * radial_deformation, 1e-9 * a),
                                     neutral_radius, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        elif law != "cosine":
            raise DesignError(f"law = {law!r}: must be one of {list(WAVE_GENERATOR_LAWS)}")

    def radius(self, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """rho, d rho/d psi, d^2 rho/d psi^2 at polar angles ``psi`` (rad) from the major axis."""
        psi = np.asarray(psi, dtype=float)
        if self.law == "cosine":
            w0 = self.radial_deformation
            c2, s2 = np.cos(2 * psi), np.sin(2 * psi)
            return self.neutral_radius + w0 * c2, -2 * w0 * s2, -4 * w0 * c2
        a, b = self.semi_major, self.semi_minor
        k = a * a - b * b
        d = b * b + k * np.sin(psi) ** 2          # rho = a b d^(-1/2)
        dd = k * np.sin(2 * psi)
        ddd = 2 * k * np.cos(2 * psi)
        ab = a * b
        rho = ab / np.sqrt(d)
        drho = -0.5 * ab * dd * d ** -1.5
        ddrho = 0.75 * ab * dd**2 * d ** -2.5 - 0.5 * ab * ddd * d ** -1.5
        return rho, drho, ddrho


class _EvenPeriodicIntegral:
    """integral_0^psi f for an even, pi-periodic, smooth f, as a truncated Fourier series.

    f = c0 + sum_k c_k cos(2 k psi)  =>  integral = c0 psi + sum_k c_k sin(2 k psi) / (2 k).
    """

    def __init__(self, f: Callable[[np.ndarray], np.ndarray]) -> None:
        for n in (64, 128, 256, 512, 1024, 2048):
            grid = np.linspace(0.0, math.pi, n, endpoint=False)
            spectrum = np.fft.rfft(f(grid)) / n
            coeffs = 2 * spectrum.real
            coeffs[0] = spectrum[0].real
            scale = abs(coeffs[0]) + np.abs(coeffs[1:]).sum()
            tail = np.abs(coeffs[n // 4:]).max()
            if tail <= 8 * np.finfo(float).eps * scale:
                break
        else:
            raise DesignError("the wave generator law is not smooth enough to integrate "
                              "to rounding with 2048 Fourier terms")
        significant = np.nonzero(np.abs(coeffs) > np.finfo(float).eps * scale)[0]
        keep = int(significant.max()) + 1 if significant.size else 1
        self.mean = float(coeffs[0])
        self._coeffs = coeffs[1:keep]
        self._two_k = 2.0 * np.arange(1, keep)

    def __call__(self, psi: np.ndarray) -> np.ndarray:
        psi = np.asarray(psi, dtype=float)
        if self._coeffs.size == 0:
            return self.mean * psi
        waves = np.sin(np.multiply.outer(psi, self._two_k)) @ (self._coeffs / self._two_k)
        return self.mean * psi + waves


@dataclass(frozen=True)
class Kinematics:
    """Placement of the FS tooth frame in the CS frame at solver parameters ``q``.

    All arrays share the shape of ``q``; ``d*`` are derivatives with respect to q, and
    ``dphi`` = d phi / d q is the factor that turns them into rates per unit WG turn
    (phi_H = (z1/z2) phi is proportional to time).
    """

    q: np.ndarray
    rho: np.ndarray
    drho: np.ndarray
    mu: np.ndarray
    dmu: np.ndarray
    delta_phi: np.ndarray
    d_delta_phi: np.ndarray
    phi1: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    wave_generator_angle: np.ndarray

    @property
    def beta(self) -> np.ndarray:
        """Rotation of the tooth frame in the CS frame, delta_phi - mu (rad)."""
        return self.delta_phi - self.mu

    @property
    def dbeta(self) -> np.ndarray:
        return self.d_delta_phi - self.dmu

    def __getitem__(self, index) -> "Kinematics":
        """The kinematics at ``q[index]``: every array indexed alike."""
        return Kinematics(**{f.name: getattr(self, f.name)[index] for f in fields(self)})


class DeformationModel(ABC):
    """Common interface of the exact and the approximate deformation model."""

    name: Principle
    #: What the solver parameter q is: "phi1" (exact) or "phi" (approximate).
    parameter: str

    def __init__(self, gear: GearParams, tolerances: Tolerances = DEFAULT_TOLERANCES) -> None:
        self.gear = gear
        self.tolerances = tolerances
        self.neutral_radius = gear.neutral_radius
        self.teeth_ratio = gear.teeth_ratio
        self.curve = NeutralCurve(gear.neutral_radius, gear.radial_deformation,
                                  gear.wave_generator.law)

    @abstractmethod
    def kinematics(self, q: np.ndarray) -> Kinematics:
        """Tooth placement at solver parameters ``q`` (rad)."""

    @abstractmethod
    def q_of_phi(self, phi: np.ndarray) -> np.ndarray:
        """Solver parameter of the tooth whose undeformed angle (from the major axis) is phi."""

    def q_of_wave_generator_angle(self, angle: np.ndarray) -> np.ndarray:
        """Solver parameter of FS tooth #1 when the WG has turned by ``angle`` (rad)."""
        return self.q_of_phi(np.asarray(angle, dtype=float) / self.teeth_ratio)

    def transform(self, q: np.ndarray, points: np.ndarray) -> np.ndarray:
        """FS tooth-frame points (..., 2) -> CS frame at parameters ``q``.

        The shape of ``q`` broadcasts against ``points.shape[:-1]``: pass q of shape (n,) with
        points (n, 2) for one point per parameter, or q[:, None] with points (m, 2) for every
        point at every parameter.
        """
        return to_cs_frame(self.kinematics(np.asarray(q, dtype=float)), points)


def to_cs_frame(kin: Kinematics, points: np.ndarray) -> np.ndarray:
    """r2 = R(beta) r1 + rho (-sin delta_phi, cos delta_phi), broadcasting as in
    :meth:`DeformationModel.transform`."""
    c, s = np.cos(kin.beta), np.sin(kin.beta)
    x, y = points[..., 0], points[..., 1]
    return np.stack([c * x - s * y - kin.rho * np.sin(kin.delta_phi),
                     s * x + c * y + kin.rho * np.cos(kin.delta_phi)], axis=-1)


def rotate_to_cs_frame(kin: Kinematics, vectors: np.ndarray) -> np.ndarray:
    """R(beta) v: tooth-frame directions (normals, tangents) in the CS frame."""
    c, s = np.cos(kin.beta), np.sin(kin.beta)
    x, y = vectors[..., 0], vectors[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


class ExactDeformation(DeformationModel):
    """Exact model: q = phi1, inextensible map phi = F(phi1) evaluated without approximation."""

    name = "exact"
    parameter = "phi1"

    def __init__(self, gear: GearParams, tolerances: Tolerances = DEFAULT_TOLERANCES) -> None:
        super().__init__(gear, tolerances)
        self._F = _EvenPeriodicIntegral(self.dF)

    def dF(self, phi1: np.ndarray) -> np.ndarray:
        """d phi / d phi1 = sqrt(rho^2 + rho'^2) / r_m."""
        rho, drho, _ = self.curve.radius(phi1)
        return np.hypot(rho, drho) / self.neutral_radius

    def F(self, phi1: np.ndarray) -> np.ndarray:
        """phi = F(phi1): undeformed angle of the material point at deformed polar angle phi1."""
        return self._F(phi1)

    def F_inverse(self, phi: np.ndarray) -> np.ndarray:
        """phi1 = F^-1(phi), Newton iterations on the monotone F to ``map_rad``."""
        phi = np.asarray(phi, dtype=float)
        phi1 = phi.copy()
        for _ in range(50):
            step = (self.F(phi1) - phi) / self.dF(phi1)
            phi1 = phi1 - step
            if np.all(np.abs(step) <= 0.1 * self.tolerances.map_rad):
                return phi1
        raise DesignError("the inverse deformation map phi1(phi) did not converge")

    def q_of_phi(self, phi: np.ndarray) -> np.ndarray:
        return self.F_inverse(phi)

    def kinematics(self, q: np.ndarray) -> Kinematics:
        phi1 = np.asarray(q, dtype=float)
        rho, drho, ddrho = self.curve.radius(phi1)
        phi = self.F(phi1)
        dphi = np.hypot(rho, drho) / self.neutral_radius
        return Kinematics(
            q=phi1, rho=rho, drho=drho,
            mu=np.arctan(drho / rho),
            dmu=(ddrho * rho - drho**2) / (rho**2 + drho**2),
            delta_phi=phi1 - self.teeth_ratio * phi,
            d_delta_phi=1.0 - self.teeth_ratio * dphi,
            phi1=phi1, phi=phi, dphi=dphi, wave_generator_angle=self.teeth_ratio * phi,
        )


class ApproximateDeformation(DeformationModel):
    """The paper's approximate model: q = phi, small derivatives, rho ~ r_m in mu and v."""

    name = "approximate"
    parameter = "phi"

    def __init__(self, gear: GearParams, tolerances: Tolerances = DEFAULT_TOLERANCES) -> None:
        super().__init__(gear, tolerances)
        # Integrate rho itself, not w = rho - r_m: w carries the rounding noise of r_m
        # (eps * r_m), which for a small w0 stays above any relative test on w's spectrum.
        self._integral_rho = _EvenPeriodicIntegral(lambda phi: self.curve.radius(phi)[0])

    def tangential_displacement(self, phi: np.ndarray) -> np.ndarray:
        """v(phi) = -integral_0^phi w (inextensibility, v' = -w) (mm)."""
        phi = np.asarray(phi, dtype=float)
        return self.neutral_radius * phi - self._integral_rho(phi)

    def q_of_phi(self, phi: np.ndarray) -> np.ndarray:
        return np.asarray(phi, dtype=float)

    def kinematics(self, q: np.ndarray) -> Kinematics:
        phi = np.asarray(q, dtype=float)
        rho, dw, ddw = self.curve.radius(phi)
        w = rho - self.neutral_radius
        v = self.tangential_displacement(phi)
        r_m = self.neutral_radius
        return Kinematics(
            q=phi, rho=rho, drho=dw,
            mu=dw / r_m, dmu=ddw / r_m,
            delta_phi=(1.0 - self.teeth_ratio) * phi + v / r_m,
            d_delta_phi=(1.0 - self.teeth_ratio) - w / r_m,
            phi1=phi + v / r_m, phi=phi, dphi=np.ones_like(phi),
            wave_generator_angle=self.teeth_ratio * phi,
        )


def deformation_model(gear: GearParams, principle: Principle,
                      tolerances: Tolerances = DEFAULT_TOLERANCES) -> DeformationModel:
    """The deformation model of a conjugate principle, by name ("exact" or "approximate")."""
    if principle == "exact":
        return ExactDeformation(gear, tolerances)
    if principle == "approximate":
        return ApproximateDeformation(gear, tolerances)
    raise DesignError(f"principle = {principle!r}: must be one of {list(PRINCIPLES)}")
