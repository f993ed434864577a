"""Design files: the reference preset round-trips, keys map to parameters, overrides apply."""

from __future__ import annotations

import math

import pytest

from strainwave.export.design import (SCHEMA, Design, DesignFileError, design_from_mapping,
                                      design_to_mapping, load_design, parse_override)
from strainwave.profiles import REFERENCE_GEAR, SolverParams


def test_reference_preset_round_trips():
    design = load_design()
    assert design.gear == REFERENCE_GEAR and design.name == "reference"
    again = design_from_mapping(design_to_mapping(design))
    assert again == design


def test_degrees_at_the_edge(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text("[tooth]\npressure_angle_deg = 11.5\n")
    design = load_design(path)
    assert design.gear.tooth.pressure_angle == pytest.approx(math.radians(11.5), rel=1e-15)
    assert design.name == "g"


def test_override_types():
    assert parse_override("tooth.addendum=0.2") == ("tooth", "addendum", 0.2)
    assert parse_override("wave_generator.law=cosine") == ("wave_generator", "law", "cosine")
    assert parse_override('wave_generator.law="cosine"') == ("wave_generator", "law", "cosine")
    design = load_design(overrides=["gear.flexspline_teeth=200", "gear.circular_spline_teeth=202"])
    assert design.gear.flexspline_teeth == 200 and design.gear.circular_spline_teeth == 202


def test_given_concave_centre_replaces_tangent_length():
    t = REFERENCE_GEAR.tooth
    design = load_design(overrides=[f"tooth.concave_shift={t.derived_concave_shift!r}",
                                    f"tooth.concave_offset={t.derived_concave_offset!r}"])
    assert design.gear.tooth.tangent_length is None
    assert design.gear.tooth.derived_tangent_length == pytest.approx(0.05, abs=1e-12)


@pytest.mark.parametrize(("data", "named"), [
    ({"gear": {"module": True}}, "gear.module"),
    ({"gear": {"module": -0.3}}, "gear.module"),
    ({"tooth": {"pressure_angle_deg": 0.0}}, "tooth.pressure_angle_deg"),
    ({"tooth": {"whole_depth": 0.1}}, "tooth.whole_depth"),
    ({"solver": {"profile_samples": 5}}, "solver.profile_samples"),
    ({"wave_generator": 3}, "wave_generator"),
    ({"extra": {}}, "extra"),
    ({"name": "a/b"}, "name"),
])
def test_invalid_mappings_name_the_key(data, named):
    with pytest.raises(DesignFileError) as err:
        design_from_mapping(data)
    assert named in str(err.value)


def test_design_is_frozen():
    design = Design(name="x", gear=REFERENCE_GEAR, solver=SolverParams())
    with pytest.raises(AttributeError):
        design.name = "y"  # type: ignore[misc]


@pytest.mark.parametrize("name", [".", "..", ".hidden", " padded", "tab\there", "", "a/b",
                                  "a\\b", 3])
def test_names_that_cannot_be_an_output_folder_are_refused(name):
    """The name becomes out/<name>/: "." or ".." would write into out/ or its parent."""
    with pytest.raises(DesignFileError) as err:
        design_from_mapping({"name": name})
    assert str(err.value).startswith(f"name = {name!r}: ")


@pytest.mark.parametrize("name", ["my-gear_2", "gear v1.2", "Zahnrad-ä"])
def test_plain_names_are_accepted(name):
    assert design_from_mapping({"name": name}).name == name


def test_unknown_keys_show_the_value_and_the_keys_of_their_section():
    with pytest.raises(DesignFileError) as err:
        design_from_mapping({"tooth": {"colour": "red"}})
    assert str(err.value).startswith("tooth.colour = 'red': unknown key")
    assert "'convex_radius'" in str(err.value)
    with pytest.raises(DesignFileError) as err:
        parse_override("tooth.colour=red")
    assert str(err.value).startswith("--set tooth.colour=red: unknown key")
    assert "'convex_radius'" in str(err.value) and "gear" not in str(err.value)
    with pytest.raises(DesignFileError) as err:
        parse_override("paint.colour=red")
    assert "'tooth'" in str(err.value)


def test_schema_covers_the_design_mapping():
    """Every key design_to_mapping writes is in SCHEMA, and every SCHEMA key is either written
    or one of those left open (None) in the reference design."""
    mapping = design_to_mapping(load_design())
    open_keys = {"tooth.concave_shift", "tooth.concave_offset"}
    open_keys |= {f"flexspline.{k}" for k in SCHEMA["flexspline"] if k != "shape"}
    open_keys |= {f"circular_spline.{k}" for k in SCHEMA["circular_spline"]
                  if k not in ("bolt_holes", "flank_offset")}
    written = {f"{s}.{k}" for s, keys in mapping.items() if isinstance(keys, dict) for k in keys}
    schema = {f"{s}.{k}" for s in SCHEMA for k in SCHEMA[s]}
    assert written <= schema
    assert schema == written | open_keys and not written & open_keys
