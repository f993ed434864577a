"""Sections (numpy, no CAD kernel), part dimensions and their design-file keys."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from strainwave.cad.flank import active_cs_flank
from strainwave.cad.outline import Arc, Line, circular_spline_outline, flexspline_outline
from strainwave.cad.params import (CircularSplineParams, ExportParams, FlexsplineParams,
                                   flexspline_root_radius, flexspline_tip_radius)
from strainwave.export.design import (DesignFileError, design_from_mapping, design_to_mapping,
                                      load_design)
from strainwave.profiles import REFERENCE_GEAR, DCAProfile, ParameterError
from strainwave.profiles.fitting import CircleFit

GEAR = REFERENCE_GEAR


@pytest.fixture(scope="module")
def flank():
    return active_cs_flank(GEAR).flank


def _rotation(angle: float) -> np.ndarray:
    return np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])


def assert_closed_loop(segments) -> None:
    for prev, seg in zip(segments, segments[1:] + segments[:1]):
        assert np.array_equal(prev.end, seg.start)
    for seg in segments:
        if isinstance(seg, Arc):
            for p in (seg.start, seg.end):
                assert abs(np.hypot(*(p - seg.center)) - seg.radius) < 1e-12


def test_flexspline_outline_is_the_rigidly_placed_dca_tooth():
    outline = flexspline_outline(GEAR)
    assert outline.teeth == 160 and len(outline.segments) == 160 * 8
    assert_closed_loop(list(outline.segments))
    profile = DCAProfile(GEAR.tooth)
    lift = np.array([0.0, GEAR.neutral_radius])
    # Tooth 7, right flank: the profile's arcs and line rotated by 7 pitches.
    rotation = _rotation(2 * math.pi * 7 / 160)
    concave, line, convex = outline.segments[7 * 8: 7 * 8 + 3]
    a, b, c, d = (rotation @ (profile.point(s) + lift) for s in profile.breakpoints)
    assert isinstance(line, Line)
    np.testing.assert_allclose([concave.start, concave.end, line.end, convex.end],
                               [d, c, b, a], atol=1e-12)
    np.testing.assert_allclose(concave.center, rotation @ (profile.concave_center + lift),
                               atol=1e-12)
    np.testing.assert_allclose(convex.center, rotation @ (profile.convex_center + lift),
                               atol=1e-12)
    assert (concave.radius, convex.radius) == (0.65, 0.60)
    tip, root = outline.segments[7 * 8 + 3], outline.segments[7 * 8 + 7]
    assert np.array_equal(tip.center, [0, 0]) and np.array_equal(root.center, [0, 0])
    assert tip.radius == pytest.approx(math.hypot(a[0], a[1]), abs=1e-12)
    # The design's radii, as documented: corner A and root end D on the ring.
    assert outline.tip_radius == pytest.approx(math.hypot(0.11186394, 24.69 + 0.9), abs=1e-8)
    assert outline.root_radius == pytest.approx(
        math.hypot(profile.point(profile.length)[0], 24.69 + 0.415), abs=1e-12)
    assert outline.tip_radius - (24.69 + 0.9) == pytest.approx(0.24e-3, abs=0.01e-3)
    assert outline.root_radius - (24.69 + 0.415) == pytest.approx(1.94e-3, abs=0.01e-3)


def test_outline_area_of_a_plain_circle_loop():
    """Green's theorem of the segment types against known areas (negative control too)."""
    top, bottom = np.array([0.0, 2.0]), np.array([0.0, -2.0])
    half_disc = [Arc(np.zeros(2), 2.0, bottom, top, ccw=True), Line(top, bottom)]
    from strainwave.cad.outline import loop_area
    assert loop_area(half_disc) == pytest.approx(2 * math.pi, rel=1e-14)
    clockwise = [Arc(np.zeros(2), 2.0, top, bottom, ccw=False), Line(bottom, top)]
    assert loop_area(clockwise) == pytest.approx(-2 * math.pi, rel=1e-14)
    off_centre = [Arc(np.array([3.0, 1.0]), 1.0, np.array([3.0, 0.0]), np.array([3.0, 0.0]),
                      ccw=True)]
    assert loop_area(off_centre) == 0.0     # a zero sweep, not a full circle


def test_the_solid_uses_the_flank_of_the_meshing_analysis(flank, reference_analysis):
    """Fitted to the active CTP points only, exactly as the analysis fits it."""
    analysed = reference_analysis.flanks["exact"]
    for name in ("root_point", "tangent_start", "tangent_end", "tip_point"):
        np.testing.assert_array_equal(getattr(flank, name), getattr(analysed, name))
    assert (flank.concave.radius, flank.convex.radius) == (analysed.concave.radius,
                                                           analysed.convex.radius)


def test_circular_spline_outline_extends_the_fitted_flank(flank):
    dims = CircularSplineParams().resolve(GEAR, FlexsplineParams().resolve(GEAR))
    outline = circular_spline_outline(GEAR, flank, dims)
    assert outline.teeth == 162 and len(outline.segments) == 162 * 8
    assert_closed_loop(list(outline.segments))
    concave, line, convex = outline.flank
    np.testing.assert_array_equal(concave.center, flank.concave.center)
    np.testing.assert_array_equal(convex.center, flank.convex.center)
    assert np.hypot(*concave.start) == pytest.approx(dims.root_radius, abs=1e-12)
    np.testing.assert_allclose(convex.end, flank.tip_point, atol=1e-12)   # default tip
    assert outline.tip_radius == pytest.approx(np.hypot(*flank.tip_point), abs=1e-15)
    # The extension follows the fitted circle past the CTP end, towards the space axis.
    assert np.hypot(*concave.start) > np.hypot(*flank.root_point)
    assert 0 < concave.start[0] < flank.root_point[0]
    # A tip radius inside the fitted span trims the convex arc.
    trimmed = circular_spline_outline(GEAR, flank, dataclasses.replace(dims, tip_radius=25.6))
    assert np.hypot(*trimmed.flank[2].end) == pytest.approx(25.6, abs=1e-12)


@pytest.mark.parametrize(("change", "key", "says"), [
    ({"root_radius": 25.9}, "circular_spline.root_radius", "FS tip at the major axis"),
    ({"root_radius": 25.72}, "circular_spline.root_radius", "must exceed"),
    ({"root_radius": 26.1}, "circular_spline.root_radius", "would cross"),
    ({"root_radius": 26.3}, "circular_spline.root_radius", "beyond the CS concave arc"),
    ({"tip_radius": 25.42}, "circular_spline.tip_radius", "FS root at the major axis"),
    ({"tip_radius": 25.69}, "circular_spline.tip_radius", "common tangent"),
])
def test_circular_spline_radii_are_checked(flank, change, key, says):
    dims = CircularSplineParams().resolve(GEAR, FlexsplineParams().resolve(GEAR))
    with pytest.raises(ParameterError) as err:
        circular_spline_outline(GEAR, flank, dataclasses.replace(dims, **change))
    assert err.value.parameter == key and says in str(err.value)


def _rotated_flank(flank, angle: float):
    rotation = _rotation(angle)

    def fit(f):
        return CircleFit(center=rotation @ f.center, radius=f.radius, residual_um=f.residual_um)

    return dataclasses.replace(
        flank, concave=fit(flank.concave), convex=fit(flank.convex),
        root_point=rotation @ flank.root_point, tangent_start=rotation @ flank.tangent_start,
        tangent_end=rotation @ flank.tangent_end, tip_point=rotation @ flank.tip_point,
        space_normal=rotation @ flank.space_normal)


def test_flanks_that_cross_in_a_tooth_or_a_space_are_refused(flank):
    """A flank turned towards the tooth centre line (or the space axis) makes the tooth
    (space) close before the tip (root) radius: refused, where the original passes."""
    dims = CircularSplineParams().resolve(GEAR, FlexsplineParams().resolve(GEAR))
    circular_spline_outline(GEAR, flank, dims)
    with pytest.raises(ParameterError, match="one CS tooth would cross") as err:
        circular_spline_outline(GEAR, _rotated_flank(flank, math.radians(-0.6)), dims)
    assert err.value.parameter == "circular_spline.tip_radius"
    with pytest.raises(ParameterError, match="one tooth space would cross") as err:
        circular_spline_outline(GEAR, _rotated_flank(flank, math.radians(0.3)), dims)
    assert err.value.parameter == "circular_spline.root_radius"


@settings(max_examples=25, deadline=None)
@given(z1=st.integers(60, 400), lobes=st.sampled_from([2, 4]))
def test_flexspline_outline_closes_for_any_tooth_count(z1, lobes):
    gear = dataclasses.replace(GEAR, flexspline_teeth=z1, circular_spline_teeth=z1 + lobes)
    outline = flexspline_outline(gear)
    assert len(outline.segments) == 8 * z1
    assert_closed_loop(list(outline.segments))
    assert math.pi * outline.root_radius**2 < outline.area < math.pi * outline.tip_radius**2
    dims = FlexsplineParams().resolve(gear)
    assert 0 < dims.bore_radius < outline.root_radius


def test_part_defaults_follow_the_gear():
    fs = FlexsplineParams().resolve(GEAR)
    d = 0.3175 * 160
    assert (fs.shape, fs.face_width, fs.cup_length) == ("cup", 0.16 * d, 0.8 * d)
    assert fs.wall_thickness == pytest.approx(2 * 0.415)
    assert fs.bore_radius == pytest.approx(flexspline_root_radius(GEAR) - 0.83)
    bigger = dataclasses.replace(GEAR, flexspline_teeth=200, circular_spline_teeth=202)
    assert FlexsplineParams().resolve(bigger).face_width == pytest.approx(0.16 * 0.3175 * 200)
    cs = CircularSplineParams().resolve(GEAR, fs)
    assert cs.face_width == fs.face_width
    assert cs.root_radius == pytest.approx(flexspline_tip_radius(GEAR) + 0.3175 + 0.25 * 0.3175)
    assert cs.tip_radius is None and cs.bolt_holes == 0


@pytest.mark.parametrize(("data", "named"), [
    ({"flexspline": {"colour": "red"}}, "flexspline.colour"),
    ({"flexspline": {"shape": "cone"}}, "flexspline.shape"),
    ({"flexspline": {"face_width": -1.0}}, "flexspline.face_width"),
    ({"flexspline": {"face_width": "wide"}}, "flexspline.face_width"),
    ({"flexspline": {"wall_thickness": 30.0}}, "flexspline.wall_thickness"),
    ({"flexspline": {"hub_bore_diameter": 25.0}}, "flexspline.hub_bore_diameter"),
    ({"flexspline": {"hub_diameter": 49.0}}, "flexspline.hub_diameter"),
    ({"flexspline": {"cup_length": 8.5}}, "flexspline.cup_length"),
    ({"flexspline": {"shape": "hat", "flange_diameter": 52.0}}, "flexspline.flange_diameter"),
    ({"circular_spline": {"outer_diameter": 52.0}}, "circular_spline.outer_diameter"),
    ({"circular_spline": {"root_radius": 26.0, "outer_diameter": 52.1}},
     "circular_spline.outer_diameter"),
    ({"circular_spline": {"bolt_holes": -1}}, "circular_spline.bolt_holes"),
    ({"circular_spline": {"bolt_holes": 2.5}}, "circular_spline.bolt_holes"),
    ({"circular_spline": {"bolt_holes": 400}}, "circular_spline.bolt_holes"),
    ({"circular_spline": {"bolt_holes": 8, "bolt_hole_diameter": 9.0}},
     "circular_spline.bolt_hole_diameter"),
    ({"circular_spline": {"bolt_holes": 8, "bolt_circle_diameter": 53.0}},
     "circular_spline.bolt_circle_diameter"),
    ({"export": {"stl_tolerance": 0.0}}, "export.stl_tolerance"),
    ({"export": {"stl_angular_tolerance_deg": 90.0}}, "export.stl_angular_tolerance_deg"),
    ({"export": {"stl_angular_tolerance": 0.1}}, "export.stl_angular_tolerance"),
])
def test_bad_part_keys_are_refused_by_name(data, named):
    with pytest.raises(DesignFileError) as err:
        design_from_mapping(data)
    assert named in str(err.value)


def test_part_sections_round_trip_and_keep_defaults_open(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text('[flexspline]\nshape = "hat"\nface_width = 7\n'
                    '[circular_spline]\nbolt_holes = 12\ntip_radius = 25.6\n'
                    '[export]\nstl_tolerance = 0.002\nstl_angular_tolerance_deg = 10\n')
    design = load_design(path)
    assert design.flexspline == FlexsplineParams(shape="hat", face_width=7.0)
    assert design.circular_spline == CircularSplineParams(bolt_holes=12, tip_radius=25.6)
    assert design.export == ExportParams(stl_tolerance=0.002,
                                         stl_angular_tolerance=math.radians(10))
    mapping = design_to_mapping(design)
    assert mapping["flexspline"] == {"shape": "hat", "face_width": 7.0}
    assert design_from_mapping(mapping) == design
    # Keys left to their defaults follow a later change of the gear.
    again = load_design(path, overrides=["gear.flexspline_teeth=200",
                                         "gear.circular_spline_teeth=202"])
    assert again.flexspline.cup_length is None
    assert load_design().export == ExportParams()
