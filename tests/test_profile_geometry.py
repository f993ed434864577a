"""FS double-circular-arc tooth profile: G1 continuity, orientation, landmarks, derived centre
(errata 1), outward normals (errata 2) and the tooth thickness ratio (errata 3).

Expected values come from the paper/errata numbers or from geometry computed here from the
primary inputs, never from the code's own output.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from strainwave.profiles import REFERENCE_GEAR, DCAParams, DCAProfile, ParameterError

TOL_MM = 1e-9
TOL_RAD = 1e-9
T = REFERENCE_GEAR.tooth


def independent_centres(t: DCAParams):
    """Convex and (errata 1) derived concave centre, from the primary inputs only."""
    d = t.pressure_angle
    pitch_height = t.whole_depth - t.addendum + t.root_distance
    o_a = np.array([-t.convex_offset, pitch_height - t.convex_shift])
    o_f = (o_a + (t.convex_radius + t.concave_radius) * np.array([math.cos(d), math.sin(d)])
           + t.tangent_length * np.array([math.sin(d), -math.cos(d)]))
    return o_a, o_f


def angle_of(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[..., 1], v[..., 0])


def left_right(profile: DCAProfile, s0: float):
    """Samples just left of s0 (the previous segment's formula) and at s0 (the next one)."""
    left = np.nextafter(s0, -np.inf)
    assert profile.segment_index(left) + 1 == profile.segment_index(s0), \
        "the two sides of a breakpoint must be evaluated by different segments"
    return profile.evaluate(np.array([left, s0]))


# --------------------------------------------------------------------------------------------
# Derived concave centre and the paper's printed (rounded) values (errata 1)


def test_derived_concave_centre_matches_errata():
    cx, cy = T.concave_center
    assert cx == pytest.approx(0.820180, abs=1e-6)
    assert cy == pytest.approx(0.820082, abs=1e-6)
    _, o_f = independent_centres(T)
    np.testing.assert_allclose(T.concave_center, o_f, rtol=0, atol=1e-13)
    # Offsets relative to the paper's reference point (pi m / 2, h - h_a + d_s).
    assert T.derived_concave_offset == pytest.approx(o_f[0] - math.pi * T.module / 2, abs=1e-13)
    assert T.derived_concave_shift == pytest.approx(o_f[1] - 0.71, abs=1e-13)
    assert T.derived_tangent_length == pytest.approx(0.05, abs=1e-13)


def test_printed_concave_centre_misses_the_tangent():
    """The paper's rounded l_f, X_f: the concave arc misses the common tangent by 0.068 um."""
    d = T.pressure_angle
    o_a, _ = independent_centres(T)
    printed = np.array([math.pi * T.module / 2 + 0.3214, 0.71 + 0.11])
    normal_gap = (printed - o_a) @ np.array([math.cos(d), math.sin(d)])
    assert normal_gap == pytest.approx(1.249932, abs=1e-6)          # errata 1
    miss = normal_gap - (T.convex_radius + T.concave_radius)
    assert abs(miss) == pytest.approx(0.068e-3, abs=0.001e-3)
    assert abs(miss) > 1e-9

    with pytest.raises(ParameterError) as info:
        dataclasses.replace(T, tangent_length=None, concave_shift=0.11, concave_offset=0.3214)
    assert info.value.parameter == "tooth.concave_offset"
    assert "tooth.concave_offset" in str(info.value)
    assert info.value.value == 0.3214


def test_derived_concave_values_are_accepted_and_reproduce_the_profile(reference_profile):
    given_centre = dataclasses.replace(T, tangent_length=None,
                                       concave_shift=T.derived_concave_shift,
                                       concave_offset=T.derived_concave_offset)
    np.testing.assert_allclose(given_centre.concave_center, T.concave_center, atol=1e-14)
    other = DCAProfile(given_centre)
    np.testing.assert_allclose(other.breakpoints, reference_profile.breakpoints, atol=1e-13)
    s = np.linspace(0.0, reference_profile.length, 101)
    np.testing.assert_allclose(other.point(s), reference_profile.point(s), atol=1e-13)


def test_g1_check_detects_the_printed_rounding():
    """Negative control of the G1 test: accepted with a looser tolerance, the printed centre
    leaves a 0.068 um gap at C that the 1e-9 mm continuity check would catch."""
    loose = dataclasses.replace(T, tangent_length=None, concave_shift=0.11, concave_offset=0.3214,
                                tangency_tolerance=1e-4)
    profile = DCAProfile(loose)
    l2 = profile.breakpoints[2]
    sample = left_right(profile, l2)
    gap = float(np.hypot(*(sample.point[1] - sample.point[0])))
    assert gap == pytest.approx(0.0682e-3, abs=0.001e-3)
    assert gap > TOL_MM


# --------------------------------------------------------------------------------------------
# Breakpoints, landmarks and G1 continuity


def test_breakpoints_from_geometry(reference_profile):
    t = T
    alpha_a = math.asin((t.addendum + t.convex_shift) / t.convex_radius)
    _, o_f = independent_centres(t)
    theta_d = math.asin((o_f[1] - t.root_distance) / t.concave_radius)
    l1 = t.convex_radius * (alpha_a - t.pressure_angle)
    l2 = l1 + 0.05                                            # not l1 + (rho_a+rho_f) tan dL
    l3 = l2 + t.concave_radius * (theta_d - t.pressure_angle)
    np.testing.assert_allclose(reference_profile.breakpoints, [0, l1, l2, l3], atol=1e-13)
    assert reference_profile.length == pytest.approx(l3, abs=1e-13)
    # The paper's printed l2 formula gives a different (wrong) tangent length.
    assert abs((t.convex_radius + t.concave_radius) * math.tan(t.pressure_angle) - 0.05) > 0.2


def test_tip_and_root_landmarks(reference_profile):
    a = reference_profile.point(0.0)
    d = reference_profile.point(reference_profile.length)
    assert a[1] == pytest.approx(T.whole_depth + T.root_distance, abs=1e-12)   # h + d_s
    assert d[1] == pytest.approx(T.root_distance, abs=1e-12)                   # d_s
    assert a[0] > 0 and d[0] > a[0]                      # right flank, widening downwards
    assert T.tip_height == pytest.approx(0.9, abs=1e-15)


@pytest.mark.parametrize("index", [1, 2], ids=["B", "C"])
def test_g1_at_breakpoints_one_sided_limits(reference_profile, index):
    s0 = float(reference_profile.breakpoints[index])
    sample = left_right(reference_profile, s0)
    assert np.hypot(*(sample.point[1] - sample.point[0])) <= TOL_MM
    normal_jump = abs(math.remainder(angle_of(sample.normal[1]) - angle_of(sample.normal[0]),
                                     2 * math.pi))
    assert normal_jump <= TOL_RAD
    tangent_jump = abs(math.remainder(angle_of(sample.tangent[1]) - angle_of(sample.tangent[0]),
                                      2 * math.pi))
    assert tangent_jump <= TOL_RAD


@pytest.mark.parametrize("index", [1, 2], ids=["B", "C"])
@pytest.mark.parametrize("eps", [1e-4, 1e-6, 1e-8])
def test_g1_at_breakpoints_limit_from_both_sides(reference_profile, index, eps):
    """Points at s0 -+ eps, extrapolated to s0 along their own tangents, meet to 1e-9 mm
    (the extrapolation error is kappa eps^2 / 2); normals differ by at most eps / rho."""
    s0 = float(reference_profile.breakpoints[index])
    sample = reference_profile.evaluate(np.array([s0 - eps, s0 + eps]))
    assert list(sample.segment) == [index - 1, index]
    left = sample.point[0] + eps * sample.tangent[0]
    right = sample.point[1] - eps * sample.tangent[1]
    curvature = 1 / min(T.convex_radius, T.concave_radius)
    assert np.hypot(*(left - right)) <= TOL_MM + curvature * eps**2
    jump = abs(math.remainder(angle_of(sample.normal[1]) - angle_of(sample.normal[0]), 2 * math.pi))
    assert jump <= TOL_RAD + eps * curvature


def test_points_lie_on_their_circles_and_line(reference_profile):
    o_a, o_f = independent_centres(T)
    d = T.pressure_angle
    for segment in ("convex", "tangent", "concave"):
        lo, hi = reference_profile.segment_range(segment)
        s = np.linspace(lo, hi, 201)[1:-1]
        p = reference_profile.point(s)
        if segment == "convex":
            np.testing.assert_allclose(np.hypot(*(p - o_a).T), T.convex_radius, atol=1e-13)
        elif segment == "concave":
            np.testing.assert_allclose(np.hypot(*(p - o_f).T), T.concave_radius, atol=1e-13)
        else:
            line_normal = np.array([math.cos(d), math.sin(d)])
            # The common tangent is at distance rho_a from O_a and rho_f from O_f.
            np.testing.assert_allclose((p - o_a) @ line_normal, T.convex_radius, atol=1e-13)
            np.testing.assert_allclose((o_f - p) @ line_normal, T.concave_radius, atol=1e-13)


def test_s_is_arc_length(reference_profile):
    """A dense polyline through the points has the length of each segment's s range."""
    for segment in ("convex", "tangent", "concave"):
        lo, hi = reference_profile.segment_range(segment)
        p = reference_profile.point(np.linspace(lo, hi, 20001)[:-1])
        p = np.vstack([p, reference_profile.point(np.nextafter(hi, -np.inf))])
        assert np.hypot(*np.diff(p, axis=0).T).sum() == pytest.approx(hi - lo, abs=1e-9)


# --------------------------------------------------------------------------------------------
# Normals and tangents


def test_normals_are_unit_and_tangents_are_finite_differences(reference_profile):
    h = 1e-6
    for segment in ("convex", "tangent", "concave"):
        lo, hi = reference_profile.segment_range(segment)
        s = np.linspace(lo + 10 * h, hi - 10 * h, 57)
        sample = reference_profile.evaluate(s)
        np.testing.assert_allclose(np.hypot(*sample.normal.T), 1.0, atol=1e-14)
        np.testing.assert_allclose(np.hypot(*sample.tangent.T), 1.0, atol=1e-14)
        np.testing.assert_allclose(np.einsum("ij,ij->i", sample.normal, sample.tangent), 0.0,
                                   atol=1e-14)
        fd = (reference_profile.point(s + h) - reference_profile.point(s - h)) / (2 * h)
        np.testing.assert_allclose(sample.tangent, fd, atol=1e-9)
        # The outward normal is the tangent turned counter-clockwise by 90 deg: walking the
        # flank from tip to root the material is on the right.
        np.testing.assert_allclose(sample.normal, np.c_[-fd[:, 1], fd[:, 0]], atol=1e-9)


def test_normal_on_common_tangent_is_cos_sin_delta(reference_profile):
    lo, hi = reference_profile.segment_range("tangent")
    n = reference_profile.normal(np.linspace(lo, hi, 11)[:-1])
    d = T.pressure_angle
    np.testing.assert_allclose(n, np.tile([math.cos(d), math.sin(d)], (10, 1)), atol=1e-15)


def _flank_x(profile: DCAProfile, y: float) -> float:
    s = brentq(lambda s: profile.point(s)[1] - y, 0.0, profile.length, xtol=1e-15)
    return float(profile.point(s)[0])


def _inside_tooth(profile: DCAProfile, p: np.ndarray) -> bool:
    """Tooth material: below the tip, and inside the two flanks or below the root line (rim)."""
    if p[1] > T.tip_height:
        return False
    if p[1] < T.root_distance:
        return True
    return abs(p[0]) < _flank_x(profile, p[1])


def test_flank_height_is_monotone(reference_profile):
    y = reference_profile.point(np.linspace(0.0, reference_profile.length, 2001))[:, 1]
    assert np.all(np.diff(y) < 0)


@pytest.mark.parametrize("segment", ["convex", "tangent", "concave"])
def test_normals_point_out_of_the_tooth_material(reference_profile, segment):
    """Errata 2: the normal is outward from the material on every segment."""
    lo, hi = reference_profile.segment_range(segment)
    eps = 1e-5
    for s in np.linspace(lo, hi, 9):
        s = min(float(s), reference_profile.length)
        p, n = reference_profile.point(s), reference_profile.normal(s)
        assert not _inside_tooth(reference_profile, p + eps * n), (segment, s)
        assert _inside_tooth(reference_profile, p - eps * n), (segment, s)


def test_left_flank_is_the_mirror(reference_profile):
    s = np.linspace(0.0, reference_profile.length, 31)
    p, n = reference_profile.left_flank(s)
    np.testing.assert_allclose(p, reference_profile.point(s) * [-1, 1], atol=0)
    assert np.all(n[:, 0] < 0)            # outward on the left flank points to -x


# --------------------------------------------------------------------------------------------
# Tooth thickness ratio (errata 3)


def test_tooth_thickness_ratio_at_pitch_line(reference_profile):
    y_pitch = T.whole_depth - T.addendum + T.root_distance
    assert T.pitch_height == pytest.approx(y_pitch, abs=1e-15)
    half = _flank_x(reference_profile, y_pitch)
    tooth = 2 * half
    space = math.pi * T.module - tooth
    assert tooth == pytest.approx(0.3581, abs=5e-5)
    assert space == pytest.approx(0.6393, abs=5e-5)
    assert space / tooth == pytest.approx(1.785, abs=5e-4)
    assert abs(space / tooth - 1.7751) > 5e-3       # the paper's k is not reproduced (errata 3)


# --------------------------------------------------------------------------------------------
# G1 over a family of designs (property test)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(tangent_length=st.floats(0.005, 0.2), pressure_deg=st.floats(6.0, 20.0),
       convex_radius=st.floats(0.45, 0.8), concave_radius=st.floats(0.45, 0.9),
       convex_offset=st.floats(0.3, 0.5))
def test_g1_for_random_designs(tangent_length, pressure_deg, convex_radius, concave_radius,
                               convex_offset):
    try:
        t = dataclasses.replace(T, tangent_length=tangent_length,
                                pressure_angle=math.radians(pressure_deg),
                                convex_radius=convex_radius, concave_radius=concave_radius,
                                convex_offset=convex_offset)
    except ParameterError:
        assume(False)
        return
    profile = DCAProfile(t)
    _, o_f = independent_centres(t)
    np.testing.assert_allclose(t.concave_center, o_f, atol=1e-12)
    assert profile.breakpoints[2] - profile.breakpoints[1] == pytest.approx(tangent_length,
                                                                            abs=1e-12)
    for index in (1, 2):
        sample = left_right(profile, float(profile.breakpoints[index]))
        assert np.hypot(*(sample.point[1] - sample.point[0])) <= TOL_MM
        assert abs(angle_of(sample.normal[1]) - angle_of(sample.normal[0])) <= TOL_RAD
    assert profile.point(0.0)[1] == pytest.approx(t.whole_depth + t.root_distance, abs=1e-12)
    assert profile.point(profile.length)[1] == pytest.approx(t.root_distance, abs=1e-12)
