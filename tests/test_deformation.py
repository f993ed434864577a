"""Deformation of the flexspline (errata 4): the neutral curve of both wave generator laws,
the exact map phi = F(phi1), the approximate model, and the kinematics derivatives.

Independent references: the ellipse equation, scipy.integrate.quad of the arc length (in polar
and in eccentric-angle form), and central finite differences.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from strainwave.profiles import (REFERENCE_GEAR, ApproximateDeformation, ExactDeformation,
                                 WaveGeneratorParams, deformation_model, to_cs_frame)

PRINCIPLES = ("exact", "approximate")
LAWS = ("ellipse", "cosine")


def gear_with_law(law: str, coefficient: float = 1.0):
    """The reference gear with another wave generator law / deformation coefficient."""
    return dataclasses.replace(
        REFERENCE_GEAR,
        wave_generator=WaveGeneratorParams(deformation_coefficient=coefficient, law=law))


def independent_neutral_radius(gear) -> float:
    """r_m = m z1 / 2 - (h - h_a + d_s) (errata 4), from the primary inputs only."""
    t = gear.tooth
    return t.module * gear.flexspline_teeth / 2 - (t.whole_depth - t.addendum + t.root_distance)


def independent_w0(gear) -> float:
    """w0 = kappa m (z2 - z1) / 2 (errata 4)."""
    return (gear.wave_generator.deformation_coefficient * gear.tooth.module
            * (gear.circular_spline_teeth - gear.flexspline_teeth) / 2)


def five_point(f, x, h=1e-3):
    """Fourth-order central difference f'(x) (truncation ~ h^4 f^(5) / 30)."""
    return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)


R_M = independent_neutral_radius(REFERENCE_GEAR)
W0 = independent_w0(REFERENCE_GEAR)
Z_RATIO = 160 / 162
QUAD = dict(epsabs=1e-14, epsrel=1e-13, limit=200)
ANGLES = [-3.0, -1.3, -0.7, -0.2, 0.05, 0.4, 1.0, math.pi / 2, 2.0]


@pytest.fixture(scope="module")
def exact_ellipse():
    return ExactDeformation(REFERENCE_GEAR)


@pytest.fixture(scope="module")
def exact_cosine():
    return ExactDeformation(gear_with_law("cosine"))


def ellipse_axes(model):
    return model.curve.semi_major, model.curve.semi_minor


def ellipse_rho(psi, a, b):
    """Polar radius of x^2/b^2 + y^2/a^2 = 1 at polar angle psi from +Y, and d/dpsi."""
    k = a * a - b * b
    d = b * b + k * math.sin(psi) ** 2
    return a * b / math.sqrt(d), -a * b * k * math.sin(psi) * math.cos(psi) / d**1.5


def cosine_rho(psi):
    return R_M + W0 * math.cos(2 * psi), -2 * W0 * math.sin(2 * psi)


# --------------------------------------------------------------------------------------------
# The ellipse law


def test_reference_radii():
    assert R_M == pytest.approx(24.69, abs=1e-12)
    assert W0 == pytest.approx(0.3175, abs=1e-15)
    assert REFERENCE_GEAR.neutral_radius == pytest.approx(R_M, abs=1e-12)
    assert REFERENCE_GEAR.radial_deformation == pytest.approx(W0, abs=1e-15)


def test_ellipse_axes_and_perimeter(exact_ellipse):
    a, b = ellipse_axes(exact_ellipse)
    assert a == pytest.approx(R_M + W0, abs=1e-12)
    assert b < R_M
    # Arc length with the eccentric angle u: (x, y) = (-b sin u, a cos u).
    quarter, _ = quad(lambda u: math.hypot(a * math.sin(u), b * math.cos(u)), 0, math.pi / 2,
                      **QUAD)
    assert 4 * quarter == pytest.approx(2 * math.pi * R_M, rel=1e-13)


def test_ellipse_rho_satisfies_ellipse_equation(exact_ellipse):
    a, b = ellipse_axes(exact_ellipse)
    psi = np.linspace(-math.pi, math.pi, 181)
    rho, _, _ = exact_ellipse.curve.radius(psi)
    x, y = -rho * np.sin(psi), rho * np.cos(psi)       # major axis along +Y
    np.testing.assert_allclose(x**2 / b**2 + y**2 / a**2, 1.0, atol=1e-14)
    assert rho[90] == pytest.approx(a, abs=1e-12)                 # psi = 0: major axis
    assert rho[45] == pytest.approx(b, abs=1e-12)                 # psi = -pi/2: minor axis


@pytest.mark.parametrize("law", LAWS)
def test_rho_derivatives_match_finite_differences(law):
    curve = ExactDeformation(gear_with_law(law)).curve
    psi = np.linspace(-1.5, 1.5, 31)
    h = 1e-4
    rho, drho, ddrho = curve.radius(psi)
    rp, drp, _ = curve.radius(psi + h)
    rm, drm, _ = curve.radius(psi - h)
    np.testing.assert_allclose(drho, (rp - rm) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(ddrho, (drp - drm) / (2 * h), atol=1e-7)
    if law == "ellipse":
        a, b = curve.semi_major, curve.semi_minor
        closed = np.array([ellipse_rho(p, a, b) for p in psi])
    else:
        closed = np.array([cosine_rho(p) for p in psi])
    np.testing.assert_allclose(rho, closed[:, 0], atol=1e-12)
    np.testing.assert_allclose(drho, closed[:, 1], atol=1e-12)


@pytest.mark.parametrize("law", LAWS)
def test_mu_is_angle_between_radius_and_curve_normal(law):
    """mu = (polar angle of the radius) - (polar angle of the outward curve normal), with the
    normal taken from a finite-difference tangent of the curve points."""
    model = ExactDeformation(gear_with_law(law))
    psi = np.linspace(-1.5, 1.5, 41)
    h = 1e-6

    def curve_point(p):
        rho = model.curve.radius(p)[0]
        return np.stack([-rho * np.sin(p), rho * np.cos(p)], axis=-1)

    tangent = (curve_point(psi + h) - curve_point(psi - h)) / (2 * h)   # counter-clockwise
    normal = np.c_[tangent[:, 1], -tangent[:, 0]]                        # outward
    normal_angle = np.arctan2(-normal[:, 0], normal[:, 1])               # from +Y, ccw
    mu = model.kinematics(psi).mu
    np.testing.assert_allclose(mu, psi - normal_angle, atol=1e-9)
    if law == "ellipse":
        a, b = ellipse_axes(model)
        p = curve_point(psi)
        grad = np.c_[p[:, 0] / b**2, p[:, 1] / a**2]                     # exact normal
        np.testing.assert_allclose(mu, psi - np.arctan2(-grad[:, 0], grad[:, 1]), atol=1e-13)
    assert np.all(mu[psi > 0.01] < 0) and np.all(mu[psi < -0.01] > 0)


# --------------------------------------------------------------------------------------------
# The exact map F


def test_F_of_quarter_turn_is_quarter_turn_for_equal_perimeter_ellipse(exact_ellipse):
    assert float(exact_ellipse.F(math.pi / 2)) == pytest.approx(math.pi / 2, abs=1e-12)
    assert float(exact_ellipse.F(-math.pi / 2)) == pytest.approx(-math.pi / 2, abs=1e-12)
    assert float(exact_ellipse.F(math.pi)) == pytest.approx(math.pi, abs=1e-12)


def test_F_stretch_of_cosine_law(exact_cosine):
    """Errata 4: w0 cos(2 phi1) stretches the neutral layer, F(pi/2) - pi/2 = 2.6e-4 rad."""
    value, _ = quad(lambda p: math.hypot(*cosine_rho(p)) / R_M, 0, math.pi / 2, **QUAD)
    stretch = value - math.pi / 2
    assert float(f"{stretch:.1e}") == 2.6e-4                 # two significant digits
    assert float(exact_cosine.F(math.pi / 2)) - math.pi / 2 == pytest.approx(stretch, abs=1e-12)


@pytest.mark.parametrize("phi1", ANGLES)
def test_F_matches_quad_ellipse(exact_ellipse, phi1):
    a, b = ellipse_axes(exact_ellipse)
    polar, _ = quad(lambda p: math.hypot(*ellipse_rho(p, a, b)) / R_M, 0, phi1, **QUAD)
    # Same arc length, integrated over the eccentric angle u, tan(phi1) = (b/a) tan(u).
    u1 = math.atan2(a * math.sin(phi1), b * math.cos(phi1))
    eccentric, _ = quad(lambda u: math.hypot(a * math.sin(u), b * math.cos(u)) / R_M, 0, u1,
                        **QUAD)
    assert polar == pytest.approx(eccentric, abs=1e-13)
    assert float(exact_ellipse.F(phi1)) == pytest.approx(polar, abs=1e-12)


@pytest.mark.parametrize("phi1", ANGLES)
def test_F_matches_quad_cosine(exact_cosine, phi1):
    value, _ = quad(lambda p: math.hypot(*cosine_rho(p)) / R_M, 0, phi1, **QUAD)
    assert float(exact_cosine.F(phi1)) == pytest.approx(value, abs=1e-12)


@pytest.mark.parametrize("law", LAWS)
def test_F_inverse_round_trip(law):
    model = ExactDeformation(gear_with_law(law))
    x = np.linspace(-math.pi, math.pi, 201)
    np.testing.assert_allclose(model.F_inverse(model.F(x)), x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.F(model.F_inverse(x)), x, rtol=0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-6.0, 6.0))
def test_F_inverse_round_trip_property(exact_cosine, x):
    assert float(exact_cosine.F_inverse(exact_cosine.F(x))) == pytest.approx(x, abs=1e-12)


def test_dF_is_derivative_of_F(exact_ellipse):
    x = np.linspace(-1.5, 1.5, 31)
    h = 1e-5
    fd = (exact_ellipse.F(x + h) - exact_ellipse.F(x - h)) / (2 * h)
    np.testing.assert_allclose(exact_ellipse.dF(x), fd, atol=1e-10)


# --------------------------------------------------------------------------------------------
# The approximate model


@pytest.mark.parametrize("law", LAWS)
def test_approximate_tangential_displacement(law):
    model = ApproximateDeformation(gear_with_law(law))
    phi = np.linspace(-1.5, 1.5, 31)
    w = model.curve.radius(phi)[0] - R_M
    np.testing.assert_allclose(five_point(model.tangential_displacement, phi), -w,
                               atol=1e-10)                               # v' = -w
    assert float(model.tangential_displacement(0.0)) == 0.0
    if law == "cosine":   # v = -w0 sin(2 phi) / 2 in closed form
        np.testing.assert_allclose(model.tangential_displacement(phi), -W0 * np.sin(2 * phi) / 2,
                                   atol=1e-14)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("kappa", [0.01, 0.1, 0.3, 0.5, 1.0, 3.0])
@pytest.mark.parametrize("principle", PRINCIPLES)
def test_models_work_for_every_valid_deformation(principle, law, kappa):
    """Any deformation coefficient that GearParams accepts gives a working model."""
    gear = gear_with_law(law, kappa)
    model = deformation_model(gear, principle)
    phi = np.linspace(-1.5, 1.5, 13)
    kin = model.kinematics(model.q_of_phi(phi))
    np.testing.assert_allclose(kin.phi, phi, atol=1e-12)
    if principle == "approximate":
        w = model.curve.radius(phi)[0] - independent_neutral_radius(gear)
        np.testing.assert_allclose(five_point(model.tangential_displacement, phi), -w,
                                   atol=1e-10)


@pytest.mark.parametrize("law", LAWS)
def test_approximate_model_formulas(law):
    """mu ~ w'/r_m, delta_phi ~ (z2 - z1)/z2 phi + v/r_m (paper), q = phi."""
    model = ApproximateDeformation(gear_with_law(law))
    phi = np.linspace(-1.5, 1.5, 31)
    kin = model.kinematics(phi)
    if law == "cosine":
        w, dw = W0 * np.cos(2 * phi), -2 * W0 * np.sin(2 * phi)
        v = -W0 * np.sin(2 * phi) / 2
        np.testing.assert_allclose(kin.rho, R_M + w, atol=1e-12)
        np.testing.assert_allclose(kin.mu, dw / R_M, atol=1e-15)
        np.testing.assert_allclose(kin.delta_phi, 2 / 162 * phi + v / R_M, atol=1e-14)
    np.testing.assert_allclose(kin.phi, phi, atol=0)
    np.testing.assert_allclose(kin.wave_generator_angle, Z_RATIO * phi, atol=1e-15)


@pytest.mark.parametrize("law", LAWS)
def test_approximate_delta_phi_approaches_exact_for_small_deformation(law):
    """At the same material point phi the two models differ by O(w0^2)."""
    phi = np.linspace(-1.5, 1.5, 61)
    errors = {}
    for kappa in (0.04, 0.02, 0.01):
        gear = gear_with_law(law, kappa)
        exact, approx = ExactDeformation(gear), ApproximateDeformation(gear)
        ke = exact.kinematics(exact.F_inverse(phi))
        ka = approx.kinematics(phi)
        np.testing.assert_allclose(ke.phi, phi, atol=1e-12)
        w0 = independent_w0(gear)
        errors[kappa] = (np.abs(ke.delta_phi - ka.delta_phi).max(),
                         np.abs(ke.mu - ka.mu).max(), np.abs(ke.phi1 - ka.phi1).max(), w0)
    for kappa, (e_delta, e_mu, e_phi1, w0) in errors.items():
        # First-order terms are ~ w0 / r_m; the difference must be far smaller.
        assert e_delta < 0.05 * w0 / R_M
        assert e_mu < 0.05 * w0 / R_M
        assert e_phi1 < 0.05 * w0 / R_M
    # Second order: halving w0 quarters the difference.
    for big, small in ((0.04, 0.02), (0.02, 0.01)):
        ratio = errors[big][0] / errors[small][0]
        assert 3.0 < ratio < 5.0, ratio


# --------------------------------------------------------------------------------------------
# Kinematics derivatives, both models and both laws


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("principle", PRINCIPLES)
def test_kinematics_derivatives_match_finite_differences(models, principle, law):
    model = models[(principle, law)]
    q = np.linspace(-1.45, 1.45, 29)
    h = 1e-5
    k, kp, km = model.kinematics(q), model.kinematics(q + h), model.kinematics(q - h)

    def fd(name):
        return (getattr(kp, name) - getattr(km, name)) / (2 * h)

    np.testing.assert_allclose(k.drho, fd("rho"), atol=1e-8)
    np.testing.assert_allclose(k.dmu, fd("mu"), atol=1e-10)
    np.testing.assert_allclose(k.d_delta_phi, fd("delta_phi"), atol=1e-10)
    np.testing.assert_allclose(k.dbeta, fd("beta"), atol=1e-10)
    np.testing.assert_allclose(k.dphi, fd("phi"), atol=1e-10)
    np.testing.assert_allclose(k.beta, k.delta_phi - k.mu, atol=0)
    np.testing.assert_allclose(k.wave_generator_angle, Z_RATIO * k.phi, atol=1e-15)


@pytest.mark.parametrize("law", LAWS)
def test_exact_kinematics_closed_form(models, law):
    """Exact model: rho(phi1) polar radius, mu = atan(rho'/rho), delta_phi = phi1 - z1/z2 F."""
    model = models[("exact", law)]
    q = np.linspace(-1.4, 1.4, 15)
    kin = model.kinematics(q)
    for i, phi1 in enumerate(q):
        if law == "ellipse":
            rho, drho = ellipse_rho(phi1, *ellipse_axes(model))
        else:
            rho, drho = cosine_rho(phi1)
        F, _ = quad(lambda p: math.hypot(*(ellipse_rho(p, *ellipse_axes(model)) if law == "ellipse"
                                           else cosine_rho(p))) / R_M, 0, phi1, **QUAD)
        assert kin.rho[i] == pytest.approx(rho, abs=1e-12)
        assert kin.mu[i] == pytest.approx(math.atan(drho / rho), abs=1e-14)
        assert kin.delta_phi[i] == pytest.approx(phi1 - Z_RATIO * F, abs=1e-12)
        assert kin.phi1[i] == phi1


def test_tooth_frame_placement(exact_ellipse):
    """The tooth origin lands on the neutral curve (radius rho at CS angle delta_phi) and the
    tooth axis along the curve normal, rotated by beta = delta_phi - mu."""
    q = np.linspace(-1.2, 1.2, 13)
    kin = exact_ellipse.kinematics(q)
    origin = to_cs_frame(kin, np.zeros((q.size, 2)))
    np.testing.assert_allclose(np.hypot(*origin.T), kin.rho, atol=1e-12)
    np.testing.assert_allclose(np.arctan2(-origin[:, 0], origin[:, 1]), kin.delta_phi, atol=1e-14)
    axis = to_cs_frame(kin, np.tile([0.0, 1.0], (q.size, 1))) - origin
    np.testing.assert_allclose(np.arctan2(-axis[:, 0], axis[:, 1]), kin.delta_phi - kin.mu,
                               atol=1e-13)


def test_deformation_model_by_name():
    assert isinstance(deformation_model(REFERENCE_GEAR, "exact"), ExactDeformation)
    assert isinstance(deformation_model(REFERENCE_GEAR, "approximate"), ApproximateDeformation)
