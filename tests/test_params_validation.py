"""Validation of the inputs: degenerate designs and bad parameters are refused with an error
that names the parameter (in the message and in ``.parameter``), and valid neighbours of each
refused value are accepted (negative controls)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from strainwave.cad.params import (CheckParams, CircularSplineParams, ExportParams,
                                   FlexsplineParams)
from strainwave.profiles import (REFERENCE_GEAR, DCAParams, DesignError, GearParams,
                                 ParameterError, SolverParams, WaveGeneratorParams)
from strainwave.profiles.params import (FLEXSPLINE_TEETH_RANGE, SOLVER_GRID_LIMIT,
                                        WHOLE_DEPTH_MODULES)

T = REFERENCE_GEAR.tooth
NAN, INF = float("nan"), float("inf")


def tooth(**changes):
    return dataclasses.replace(T, **changes)


def gear(**changes):
    return dataclasses.replace(REFERENCE_GEAR, **changes)


def check(error: ParameterError, parameter: str) -> None:
    assert isinstance(error, ValueError)
    assert error.parameter == parameter
    assert parameter in str(error)
    assert str(error).startswith(parameter)
    assert error.requirement and error.requirement in str(error)     # says what is allowed


# --------------------------------------------------------------------------------------------
# Degenerate designs


@pytest.mark.parametrize("coefficient", [0, 0.0, -0.5, -1e-12])
def test_no_deformation_is_refused(coefficient):
    with pytest.raises(ParameterError) as info:
        WaveGeneratorParams(deformation_coefficient=coefficient)
    check(info.value, "wave_generator.deformation_coefficient")
    assert "> 0" in str(info.value)


@pytest.mark.parametrize("z2", [160, 158, 100])
def test_cs_must_have_more_teeth(z2):
    with pytest.raises(ParameterError) as info:
        gear(circular_spline_teeth=z2)
    check(info.value, "gear.circular_spline_teeth")
    assert "160" in str(info.value)


@pytest.mark.parametrize("z2", [161, 163, 165])
def test_odd_tooth_difference_is_refused(z2):
    with pytest.raises(ParameterError) as info:
        gear(circular_spline_teeth=z2)
    check(info.value, "gear.circular_spline_teeth")
    assert "even" in str(info.value)


@pytest.mark.parametrize("z2", [162, 164])
def test_even_tooth_difference_is_accepted(z2):
    assert gear(circular_spline_teeth=z2).circular_spline_teeth == z2


@pytest.mark.parametrize("field,value", [("flexspline_teeth", 160.0), ("flexspline_teeth", True),
                                         ("circular_spline_teeth", 162.5),
                                         ("flexspline_teeth", 10)])
def test_tooth_counts_are_whole_numbers(field, value):
    with pytest.raises(ParameterError) as info:
        gear(**{field: value})
    check(info.value, "gear." + field)


def test_excessive_deformation_is_refused():
    # w0 = kappa * 0.3175 must stay below 10 % of r_m = 2.469 mm: kappa < 7.776...
    assert gear(wave_generator=WaveGeneratorParams(7.7)).radial_deformation < 2.469
    with pytest.raises(ParameterError) as info:
        gear(wave_generator=WaveGeneratorParams(7.8))
    check(info.value, "wave_generator.deformation_coefficient")


# --------------------------------------------------------------------------------------------
# Bad tooth parameters


@pytest.mark.parametrize("field", ["module", "addendum", "whole_depth", "root_distance",
                                   "convex_radius", "concave_radius", "tangent_length"])
@pytest.mark.parametrize("value", [0.0, -0.6])
def test_lengths_must_be_positive(field, value):
    with pytest.raises(ParameterError) as info:
        tooth(**{field: value})
    check(info.value, "tooth." + field)
    assert "> 0" in str(info.value)


@pytest.mark.parametrize("field", ["module", "addendum", "whole_depth", "root_distance",
                                   "convex_radius", "convex_shift", "convex_offset",
                                   "concave_radius", "pressure_angle", "tangent_length"])
@pytest.mark.parametrize("value", [NAN, INF, -INF])
def test_non_finite_values_are_refused(field, value):
    with pytest.raises(ParameterError) as info:
        tooth(**{field: value})
    check(info.value, "tooth." + field)
    assert "finite" in str(info.value)


@pytest.mark.parametrize("field", ["concave_shift", "concave_offset"])
@pytest.mark.parametrize("value", [NAN, INF])
def test_non_finite_concave_centre_is_refused(field, value):
    given = {"concave_shift": T.derived_concave_shift, "concave_offset": T.derived_concave_offset}
    given[field] = value
    with pytest.raises(ParameterError) as info:
        tooth(tangent_length=None, **given)
    check(info.value, "tooth." + field)


@pytest.mark.parametrize("degrees", [0.0, -5.0, 90.0, 120.0])
def test_pressure_angle_range(degrees):
    with pytest.raises(ParameterError) as info:
        tooth(pressure_angle=math.radians(degrees))
    check(info.value, "tooth.pressure_angle")
    assert "deg" in str(info.value)


@pytest.mark.parametrize("whole_depth", [0.19, 0.1])
def test_whole_depth_must_exceed_addendum(whole_depth):
    with pytest.raises(ParameterError) as info:
        tooth(whole_depth=whole_depth)
    check(info.value, "tooth.whole_depth")
    assert "tooth.addendum" in str(info.value)


@pytest.mark.parametrize("changes,parameter", [
    # (h_a + X_a) / rho_a outside (-1, 1]: asin undefined
    ({"convex_shift": 0.5}, "tooth.convex_shift"),
    ({"convex_shift": -0.9}, "tooth.convex_shift"),
    ({"convex_radius": 0.25}, "tooth.convex_shift"),
    # the convex arc starts below the common tangent: asin(...) <= delta_L
    ({"convex_shift": -0.1}, "tooth.convex_shift"),
    # (y_of - d_s) / rho_f > 1: the concave arc does not reach the root line
    ({"concave_radius": 0.1}, "tooth.concave_radius"),
    # the common tangent ends below the root line
    ({"tangent_length": 0.5}, "tooth.concave_radius"),
    # pointed tooth tip
    ({"convex_offset": 0.8}, "tooth.convex_offset"),
])
def test_arc_geometry_violations(changes, parameter):
    with pytest.raises(ParameterError) as info:
        tooth(**changes)
    check(info.value, parameter)


def test_convex_arc_start_boundary_computed_independently():
    """asin((h_a + X_a)/rho_a) must exceed delta_L: X_a > rho_a sin(delta_L) - h_a."""
    limit = T.convex_radius * math.sin(T.pressure_angle) - T.addendum
    tooth(convex_shift=limit + 1e-6, convex_offset=0.5)
    with pytest.raises(ParameterError) as info:
        tooth(convex_shift=limit - 1e-6, convex_offset=0.5)
    check(info.value, "tooth.convex_shift")


def test_convex_arcsin_domain_boundary():
    """(h_a + X_a)/rho_a just above 1 is an arcsin domain error of tooth.convex_shift."""
    with pytest.raises(ParameterError) as info:
        tooth(convex_shift=T.convex_radius - T.addendum + 1e-9)
    check(info.value, "tooth.convex_shift")
    assert "(-1, 1]" in str(info.value)


def test_tooth_must_fit_the_pitch():
    """Root half width x_of - rho_f cos(theta_D), computed here, against pi m / 2."""
    o_a = (-T.convex_offset, 0.71 - T.convex_shift)
    d = T.pressure_angle
    x_of = o_a[0] + 1.25 * math.cos(d) + 0.05 * math.sin(d)
    y_of = o_a[1] + 1.25 * math.sin(d) - 0.05 * math.cos(d)
    theta_d = math.asin((y_of - T.root_distance) / T.concave_radius)
    half_root = x_of - T.concave_radius * math.cos(theta_d)
    module_limit = 2 * half_root / math.pi
    tooth(module=module_limit * (1 + 1e-6))
    with pytest.raises(ParameterError) as info:
        tooth(module=module_limit * (1 - 1e-6))
    check(info.value, "tooth.concave_radius")
    assert "pitch" in str(info.value)


def test_unknown_wave_generator_law():
    with pytest.raises(ParameterError) as info:
        WaveGeneratorParams(law="sine")
    check(info.value, "wave_generator.law")
    assert "ellipse" in str(info.value) and "cosine" in str(info.value)


def test_missing_tangent_length_and_concave_centre():
    with pytest.raises(ParameterError) as info:
        tooth(tangent_length=None)
    check(info.value, "tooth.tangent_length")
    assert "tooth.concave_shift" in str(info.value)


@pytest.mark.parametrize("given,missing", [({"concave_shift": 0.11}, "tooth.concave_offset"),
                                           ({"concave_offset": 0.32}, "tooth.concave_shift")])
def test_half_a_concave_centre_is_refused(given, missing):
    """The error names the half that was given, with its value, and asks for the other."""
    with pytest.raises(ParameterError) as info:
        tooth(tangent_length=None, **given)
    (key, value), = given.items()
    check(info.value, "tooth." + key)
    assert info.value.value == value and missing in str(info.value)


def test_arcs_not_tangent_to_one_line_are_refused():
    """The paper's rounded concave centre (X_f = 0.1100, l_f = 0.3214) misses the common
    tangent by 0.068 um; the exact derived centre, and one 1e-10 mm off, are tangent."""
    with pytest.raises(ParameterError) as info:
        tooth(tangent_length=None, concave_shift=0.1100, concave_offset=0.3214)
    check(info.value, "tooth.concave_offset")
    assert "not tangent" in str(info.value)
    for nudge in (0.0, 1e-10):
        tooth(tangent_length=None, concave_shift=T.derived_concave_shift,
              concave_offset=T.derived_concave_offset + nudge)


def test_tangent_length_must_agree_with_given_centre():
    ok = tooth(concave_shift=T.derived_concave_shift, concave_offset=T.derived_concave_offset)
    assert ok.derived_tangent_length == pytest.approx(0.05, abs=1e-12)
    with pytest.raises(ParameterError) as info:
        tooth(tangent_length=0.06, concave_shift=T.derived_concave_shift,
              concave_offset=T.derived_concave_offset)
    check(info.value, "tooth.tangent_length")


def test_error_message_shows_value_and_unit():
    with pytest.raises(ParameterError) as info:
        tooth(convex_radius=-0.6)
    assert info.value.value == -0.6 and info.value.unit == "mm"
    assert "-0.6 mm" in str(info.value)
    with pytest.raises(ParameterError) as info:
        tooth(pressure_angle=math.pi / 2)
    assert "90 deg" in str(info.value)


def test_parameter_error_is_a_design_error():
    assert issubclass(ParameterError, DesignError) and issubclass(DesignError, ValueError)


def test_reference_is_valid_and_frozen():
    DCAParams(**{f.name: getattr(T, f.name) for f in dataclasses.fields(T)})
    GearParams(tooth=T, flexspline_teeth=160, circular_spline_teeth=162)
    with pytest.raises(dataclasses.FrozenInstanceError):
        T.module = 1.0  # type: ignore[misc]


# --------------------------------------------------------------------------------------------
# Solver parameters


@pytest.mark.parametrize("changes,parameter", [
    ({"angle_grid_points": 100}, "solver.angle_grid_points"),
    ({"angle_grid_points": 2881.0}, "solver.angle_grid_points"),
    ({"profile_samples": 10}, "solver.profile_samples"),
    ({"min_segment_samples": 5}, "solver.min_segment_samples"),
    ({"profile_samples": 200, "min_segment_samples": 100}, "solver.profile_samples"),
])
def test_bad_solver_params(changes, parameter):
    with pytest.raises(ParameterError) as info:
        SolverParams(**changes)
    check(info.value, parameter)


# --------------------------------------------------------------------------------------------
# Rules added with strainwave init (issue 6): whole depth vs module, tooth-count range, solver
# grid size. Each is refused just past its limit and accepted just inside it.


def test_whole_depth_must_be_half_to_two_and_a_half_modules():
    low, high = WHOLE_DEPTH_MODULES
    assert (low, high) == (0.5, 2.5)
    tooth(whole_depth=0.5)                                         # a nearby good value
    with pytest.raises(ParameterError) as info:                    # a depth in the wrong unit
        tooth(whole_depth=4.85)
    check(info.value, "tooth.whole_depth")
    assert "modules" in str(info.value) and "0.79375 mm" in str(info.value)
    # Lower limit: h = 0.485 mm is half a module for m = 0.97 mm.
    tooth(module=0.485 / low * (1 - 1e-9))
    with pytest.raises(ParameterError) as info:
        tooth(module=0.485 / low * (1 + 1e-9))
    check(info.value, "tooth.whole_depth")
    # Upper limit: 2.5 modules for m = 0.194 mm; just above it the next rule (the root must
    # fit the pitch) refuses this tooth, so the depth rule is the one that speaks below it.
    with pytest.raises(ParameterError) as info:
        tooth(module=0.485 / high * (1 - 1e-9))
    check(info.value, "tooth.whole_depth")
    with pytest.raises(ParameterError) as info:
        tooth(module=0.485 / high * (1 + 1e-9))
    check(info.value, "tooth.concave_radius")


def test_whole_depth_rule_comes_before_the_arc_rules():
    """h = 1 mm (3.1 modules) used to be blamed on tooth.concave_radius."""
    with pytest.raises(ParameterError) as info:
        tooth(whole_depth=1.0)
    check(info.value, "tooth.whole_depth")


@pytest.mark.parametrize(("z1", "good"), [(19, False), (20, None), (1000, True), (1002, False),
                                          (10**6, False)])
def test_flexspline_teeth_range(z1, good):
    low, high = FLEXSPLINE_TEETH_RANGE
    assert (low, high) == (20, 1000)
    if good is None:
        # z1 = 20 passes the count rule; the reference's w0 = m is then over 10 % of r_m.
        with pytest.raises(ParameterError) as info:
            gear(flexspline_teeth=z1, circular_spline_teeth=z1 + 2)
        check(info.value, "wave_generator.deformation_coefficient")
        gear(flexspline_teeth=z1, circular_spline_teeth=z1 + 2,
             wave_generator=WaveGeneratorParams(0.5))
    elif good:
        assert gear(flexspline_teeth=z1, circular_spline_teeth=z1 + 2).flexspline_teeth == z1
    else:
        with pytest.raises(ParameterError) as info:
            gear(flexspline_teeth=z1, circular_spline_teeth=z1 + 2)
        check(info.value, "gear.flexspline_teeth")
        assert "from 20 to 1000" in str(info.value)


def test_solver_grid_size_is_bounded():
    assert SOLVER_GRID_LIMIT == 20_000_000
    SolverParams()
    SolverParams(profile_samples=SOLVER_GRID_LIMIT // 1441, angle_grid_points=1441)
    with pytest.raises(ParameterError) as info:
        SolverParams(profile_samples=SOLVER_GRID_LIMIT // 1441 + 1, angle_grid_points=1441)
    check(info.value, "solver.profile_samples")
    assert "solver.angle_grid_points = 1441" in str(info.value)
    with pytest.raises(ParameterError) as info:
        SolverParams(profile_samples=10**8)
    check(info.value, "solver.profile_samples")


def test_teeth_that_overlap_their_neighbours_at_the_root_are_refused():
    """The tooth-frame rule (root half width < pi m / 2) passes at m = 0.21 mm, but on a ring
    of 20 teeth the root circle (r_m + d_s = 1.805 mm) is much smaller than the pitch circle:
    the angular half width atan(0.3118 / 1.805) exceeds pi / 20."""
    wave = WaveGeneratorParams(0.5)          # w0 small enough for so small a ring
    with pytest.raises(ParameterError) as info:
        GearParams(tooth(module=0.21), 20, 22, wave)
    check(info.value, "gear.flexspline_teeth")
    assert "neighbours" in str(info.value)
    GearParams(tooth(module=0.24), 20, 22, wave)
    GearParams(tooth(module=0.21), 60, 62, wave)          # a bigger ring of the same teeth


# --------------------------------------------------------------------------------------------
# Part, check and export parameters (strainwave.cad.params; validated without a CAD kernel)

FS_DIMS = FlexsplineParams().resolve(REFERENCE_GEAR)


@pytest.mark.parametrize(("make", "parameter"), [
    (lambda: CheckParams(tolerance=0.0), "check.tolerance"),
    (lambda: CheckParams(tolerance=0.2), "check.tolerance"),
    (lambda: CheckParams(tolerance=NAN), "check.tolerance"),
    (lambda: CheckParams(angles=0), "check.angles"),
    (lambda: CheckParams(angles=100_001), "check.angles"),
    (lambda: CheckParams(angles=720.0), "check.angles"),
    (lambda: CheckParams(principle="rough"), "check.principle"),
    (lambda: ExportParams(stl_tolerance=0.0), "export.stl_tolerance"),
    (lambda: ExportParams(stl_tolerance=0.5), "export.stl_tolerance"),
    (lambda: ExportParams(stl_angular_tolerance=math.radians(60)), "export.stl_angular_tolerance"),
    (lambda: FlexsplineParams(shape="cone"), "flexspline.shape"),
    (lambda: FlexsplineParams(face_width=0.0), "flexspline.face_width"),
    (lambda: FlexsplineParams(cup_length=-1.0), "flexspline.cup_length"),
    (lambda: CircularSplineParams(bolt_holes=True), "circular_spline.bolt_holes"),
    (lambda: CircularSplineParams(flank_offset=0.06), "circular_spline.flank_offset"),
    (lambda: CircularSplineParams(outer_diameter=50.0).resolve(REFERENCE_GEAR, FS_DIMS),
     "circular_spline.outer_diameter"),
    # 100 holes of 2.286 mm on a 59.6 mm circle: 1.87 mm apart, they overlap each other.
    (lambda: CircularSplineParams(bolt_holes=100).resolve(REFERENCE_GEAR, FS_DIMS),
     "circular_spline.bolt_holes"),
    # A bolt circle just outside the CS root circle: the holes cut into the tooth spaces.
    (lambda: CircularSplineParams(bolt_holes=12, bolt_circle_diameter=53.0)
     .resolve(REFERENCE_GEAR, FS_DIMS), "circular_spline.bolt_circle_diameter"),
])
def test_bad_part_check_and_export_values(make, parameter):
    with pytest.raises(ParameterError) as info:
        make()
    check(info.value, parameter)


def test_good_part_check_and_export_values_near_the_limits():
    CheckParams(tolerance=0.1, angles=100_000, principle="approximate")
    ExportParams(stl_tolerance=1e-5, stl_angular_tolerance=math.radians(45))
    cs = CircularSplineParams(bolt_holes=70).resolve(REFERENCE_GEAR, FS_DIMS)
    assert cs.bolt_circle_diameter * math.sin(math.pi / 70) > cs.bolt_hole_diameter + 0.1
    CircularSplineParams(bolt_holes=12, bolt_circle_diameter=57.0).resolve(REFERENCE_GEAR,
                                                                          FS_DIMS)
    CircularSplineParams(outer_diameter=53.0).resolve(REFERENCE_GEAR, FS_DIMS)
