"""The key registry (strainwave.profiles.keys): every key is held by a dataclass field, the
dataclasses enforce every registered range and choice (just outside refused, naming the key;
the registry's own defaults accepted), and a refusal names the keys that really decide it."""

from __future__ import annotations

import dataclasses
import math

import pytest

from strainwave.cad.params import (CheckParams, CircularSplineParams, ExportParams,
                                   FlexsplineParams, VerifyParams)
from strainwave.export.commands.common import design_error
from strainwave.export.design import (DesignFileError, check_value, design_from_mapping,
                                      preset_design)
from strainwave.profiles import (REFERENCE_GEAR, ConjugationError, DesignError, ParameterError,
                                 SolverParams)
from strainwave.profiles.keys import KEYS, key_for_parameter, toml_message

#: A valid instance of each key owner.
OWNERS = {"design": preset_design("reference"), "gear": REFERENCE_GEAR,
          "tooth": REFERENCE_GEAR.tooth,
          "wave_generator": REFERENCE_GEAR.wave_generator, "solver": SolverParams(),
          "flexspline": FlexsplineParams(), "circular_spline": CircularSplineParams(),
          "check": CheckParams(), "export": ExportParams(), "verify": VerifyParams()}
RANGED = [k for k in KEYS.values() if k.bounds is not None or k.choices]


def _outside(key) -> list:
    """Values just outside the key's range (in the file's unit), or not one of its choices."""
    if key.choices:
        return ["no-such-option"]
    b, whole = key.bounds, key.kind == "count"
    step = 1 if whole else 1e-9 * max(1.0, abs(b.low or 0), abs(b.high or 0))
    values = []
    if b.low is not None:
        values.append(b.low if b.low_open else b.low - step)
    if b.high is not None:
        values.append(b.high if b.high_open else b.high + step)
    return values


def test_every_key_is_a_field_of_its_owner_with_the_registered_default():
    for key in KEYS.values():
        owner = OWNERS[key.owner]
        assert owner.KEY_OWNER == key.owner
        names = {f.name: f for f in dataclasses.fields(owner)}
        assert key.field in names, key.dotted
        if key.default is not None:
            assert names[key.field].default == key.inside_default, key.dotted
        assert key_for_parameter(key.parameter) is key
    assert len({k.parameter for k in KEYS.values()}) == len(KEYS)


@pytest.mark.parametrize("key", RANGED, ids=[k.dotted for k in RANGED])
def test_the_dataclass_refuses_just_outside_the_registered_range(key):
    for value in _outside(key):
        with pytest.raises(ParameterError) as info:
            dataclasses.replace(OWNERS[key.owner], **{key.field: key.to_inside(value)})
        assert info.value.parameter == key.parameter
        assert info.value.requirement == key.requirement()
        # The loader refuses it in the file's terms before any dataclass is made.
        with pytest.raises(DesignFileError, match=rf"^{key.dotted} = "):
            design_from_mapping({key.section: {key.name: value}})


@pytest.mark.parametrize("key", RANGED, ids=[k.dotted for k in RANGED])
def test_the_range_ends_that_are_allowed_are_accepted(key):
    """Negative control of the test above: a closed end itself passes the single-value check
    (relations to other keys may still refuse it, so only the key's own check is asked)."""
    for end, is_open in ((key.bounds and key.bounds.low, key.bounds and key.bounds.low_open),
                         (key.bounds and key.bounds.high, key.bounds and key.bounds.high_open)):
        if end is not None and not is_open:
            key.check(key.to_inside(end))
    for choice in key.choices:
        key.check(choice)


@pytest.mark.parametrize("value", [True, "0.5", None, float("nan"), [1.0]])
def test_one_check_refuses_what_is_not_a_finite_number(value):
    with pytest.raises(ParameterError, match="finite number"):
        dataclasses.replace(CheckParams(), tolerance=value)
    with pytest.raises(ParameterError, match="whole number"):
        dataclasses.replace(CheckParams(), angles=value)


def test_angles_are_degrees_in_the_file_and_radians_inside():
    key = KEYS["export.stl_angular_tolerance_deg"]
    assert (key.parameter, key.inside_unit) == ("export.stl_angular_tolerance", "rad")
    assert ExportParams().stl_angular_tolerance == math.radians(5.0)
    with pytest.raises(ParameterError) as info:
        ExportParams(stl_angular_tolerance=math.radians(60.0))
    assert toml_message(info.value) == ("export.stl_angular_tolerance_deg = 60 deg: must lie "
                                        "between 0.5 and 45 deg")
    # The module is a [gear] key held by the tooth: named as the file names it.
    with pytest.raises(ParameterError) as info:
        dataclasses.replace(REFERENCE_GEAR.tooth, module=-1.0)
    assert info.value.parameter == "tooth.module"
    assert toml_message(info.value).startswith("gear.module = -1 mm: must be > 0")


@pytest.mark.parametrize(("dotted", "value", "says"), [
    ("paint.colour", "red", "paint.colour = 'red': unknown key; the sections are"),
    ("tooth.colour", "red", "tooth.colour = 'red': unknown key; allowed in [tooth] are"),
    ("check.angles", 7.5, "check.angles = 7.5: must be a whole number from 1 to 100000"),
    ("tooth.pressure_angle_deg", 90, "tooth.pressure_angle_deg = 90 deg: must lie in (0, 90)"),
])
def test_one_value_of_a_key_is_checked_alone(dotted, value, says):
    """What a sweep file's grid needs: each value checked against its key, in file terms."""
    with pytest.raises(DesignFileError) as info:
        check_value(dotted, value)
    assert str(info.value).startswith(says)


def test_a_good_value_comes_back_as_the_file_holds_it():
    assert check_value("gear.module", 1) == 1.0 and isinstance(check_value("gear.module", 1),
                                                               float)
    assert check_value("tooth.pressure_angle_deg", 12) == 12.0
    assert check_value("gear.flexspline_teeth", 200) == 200
    assert check_value("wave_generator.law", "cosine") == "cosine"


# --------------------------------------------------------------------------------------------
# A refusal names the keys that decide it (issue 11, point 5)

DESIGN = preset_design("reference")
DECIDING = [k.dotted for k in KEYS.values() if k.conjugation]


def test_a_conjugation_refusal_names_the_deciding_keys_with_their_values():
    message = str(design_error(DESIGN, "built", ConjugationError("the CED-2 convex CTP piece "
                                                                 "has 0 points")))
    assert "the [tooth] keys" in message
    for dotted in DECIDING:
        if not dotted.startswith("tooth."):
            assert dotted in message, dotted
    assert "gear.module = 0.3175 mm" in message and "wave_generator.law = 'ellipse'" in message
    assert "flexspline." not in message and "solver." not in message and "check." not in message


def test_other_refusals_name_no_key_that_did_not_decide_them():
    """The negative control: a kernel failure is not blamed on the gear's keys."""
    message = str(design_error(DESIGN, "built", DesignError("the toothed section does not "
                                                            "close into one wire")))
    assert not any(dotted in message for dotted in KEYS), message
    err = ParameterError("circular_spline.root_radius", 20.0, "must exceed the FS tip", "mm")
    message = str(design_error(DESIGN, "built", err))
    assert message.endswith("circular_spline.root_radius = 20 mm: must exceed the FS tip")
