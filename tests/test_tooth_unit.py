"""The tooth in modules (issue 12, point 1): ``[tooth] unit = "module"`` makes every tooth
length a multiple of gear.module; the presets keep their tooth in modules, so
``--set gear.module=...`` scales it; a file that gives tooth lengths is in mm unless it says
otherwise. Known answers: the paper's numbers at 0.3175 mm bit for bit, and scale invariance
(a tooth in modules on a gear of another module has the same conjugate angles and the same
figures in modules).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from strainwave.export.design import (DesignFileError, design_to_mapping, design_units,
                                      load_design, tooth_in_both_units)
from strainwave.profiles import REFERENCE_GEAR, solve
from strainwave.profiles.design_figures import VERIFY, assess, measure_design

MM = {"addendum": 0.19, "whole_depth": 0.485, "root_distance": 0.415, "convex_radius": 0.6,
      "convex_shift": 0.1009, "convex_offset": 0.4129, "concave_radius": 0.65,
      "tangent_length": 0.05}


def test_the_reference_preset_is_in_modules_and_still_the_papers_tooth():
    design = load_design()
    assert design.tooth_unit == "module"
    assert design.gear == REFERENCE_GEAR                 # bit for bit, in mm inside
    mapping = design_to_mapping(design)
    assert mapping["tooth"]["unit"] == "module"
    assert mapping["tooth"]["addendum"] == pytest.approx(0.19 / 0.3175, rel=1e-15)
    assert design_units(mapping)["tooth"]["addendum"] == "module"
    assert design_units(mapping)["tooth"]["pressure_angle_deg"] == "deg"


@pytest.mark.parametrize("module", [0.2, 0.5, 1.0])
def test_setting_the_module_scales_the_presets_tooth(module):
    gear = load_design(overrides=[f"gear.module={module}"]).gear
    for name, mm in MM.items():
        value = gear.tooth.derived_tangent_length if name == "tangent_length" \
            else getattr(gear.tooth, name)
        assert value == pytest.approx(mm * module / 0.3175, rel=1e-12), name
    assert gear.tooth.pressure_angle == REFERENCE_GEAR.tooth.pressure_angle


def test_a_scaled_gear_has_the_same_conjugate_angles():
    """Scale invariance: every length x 0.5 / 0.3175, w0 and r_m with them."""
    scaled = load_design(overrides=["gear.module=0.5"]).gear
    for principle in ("exact", "approximate"):
        a, b = solve(REFERENCE_GEAR, principle), solve(scaled, principle)
        assert b.success and a.root_count_histogram == b.root_count_histogram
        for da, db in zip(a.domains, b.domains):
            for pa, pb in zip(da.pieces, db.pieces):
                np.testing.assert_allclose(pb.phi1, pa.phi1, rtol=0, atol=1e-10)
                np.testing.assert_allclose(pb.points, pa.points * 0.5 / 0.3175, rtol=1e-11)


@pytest.mark.parametrize("module", [pytest.param(0.2, marks=pytest.mark.slow), 0.5,
                                    pytest.param(1.0, marks=pytest.mark.slow)])
def test_the_scaled_reference_meets_every_criterion(module):
    """What `strainwave build --set gear.module=M` checks, measured without building (the
    builds are in test_the_scaled_reference_builds): the arcs' fit residual and so the
    backlash and interference grow with the module, the 0.5 um tolerance does not."""
    figures = measure_design(load_design(overrides=[f"gear.module={module}"]).gear, VERIFY)
    assert [c.name for c in assess(figures) if not c.passed] == []
    assert figures.teeth_in_mesh == 21


def test_a_preset_turned_to_mm_is_the_papers_tooth_and_keeps_it():
    """tooth.unit = "mm" on the reference preset: its own mm lengths bit for bit (not their
    module values times m), which a new module then leaves as they are. The control: without
    it the module scales the tooth."""
    in_mm = load_design(overrides=["tooth.unit=mm"])
    assert in_mm.gear == REFERENCE_GEAR and in_mm.tooth_unit == "mm"
    other = load_design(overrides=["tooth.unit=mm", "gear.module=0.3"]).gear.tooth
    assert other.addendum == 0.19 and other.convex_radius == 0.6
    assert load_design(overrides=["gear.module=0.3"]).gear.tooth.addendum != 0.19


def test_a_file_with_tooth_lengths_is_in_mm(tmp_path):
    path = tmp_path / "mm.toml"
    path.write_text("[gear]\nmodule = 0.5\n[tooth]\naddendum = 0.3\n", encoding="utf-8")
    design = load_design(path)
    assert design.tooth_unit == "mm"
    tooth = design.gear.tooth
    # The lengths left out keep the preset's values in mm (the paper's, at 0.3175 mm).
    assert tooth.addendum == 0.3 and tooth.whole_depth == 0.485 and tooth.convex_radius == 0.6


def test_a_file_in_modules_follows_its_module(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[gear]\nmodule = 0.5\n[tooth]\nunit = "module"\naddendum = 0.6\n',
                    encoding="utf-8")
    tooth = load_design(path).gear.tooth
    assert tooth.addendum == pytest.approx(0.3)
    assert tooth.whole_depth == pytest.approx(0.485 * 0.5 / 0.3175, rel=1e-12)


def test_a_refusal_in_modules_says_so(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[tooth]\nunit = "module"\nwhole_depth = 3.0\n', encoding="utf-8")
    with pytest.raises(DesignFileError) as info:
        load_design(path)
    message = str(info.value)
    assert message.startswith("tooth.whole_depth = 0.9525 mm: must lie between 0.5 and 2.5")
    assert message.endswith("(the [tooth] lengths are in modules of gear.module = 0.3175 mm)")
    with pytest.raises(DesignFileError, match=r"^tooth\.unit = 'inch': is not a valid option"):
        load_design(overrides=["tooth.unit=inch"])


def test_both_units_for_the_report():
    both = tooth_in_both_units(load_design(overrides=["gear.module=0.5"]).gear)
    assert both["modules"]["addendum"] == pytest.approx(0.19 / 0.3175)
    assert both["mm"]["addendum"] == pytest.approx(0.19 * 0.5 / 0.3175)
    assert both["mm"]["concave_offset"] == pytest.approx(both["modules"]["concave_offset"] * 0.5)


def test_the_build_reports_the_tooth_in_both_units(reference_build):
    out, _, _, _ = reference_build
    report = json.loads((out / "report.json").read_text())
    assert report["design"]["tooth"]["unit"] == "module"
    assert report["design_units"]["tooth"]["addendum"] == "module"
    assert report["tooth"]["mm"]["addendum"] == pytest.approx(0.19, abs=1e-15)
    assert report["tooth"]["modules"]["addendum"] == pytest.approx(0.19 / 0.3175, rel=1e-15)
    page = (out / "report.html").read_text()
    assert "Tooth in mm and in modules" in page


@pytest.mark.slow
@pytest.mark.parametrize("module", [0.2, 0.5, 1.0])
def test_the_scaled_reference_builds(module, tmp_path):
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--set",
                           f"gear.module={module}", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-2000:]
    checks = json.loads((tmp_path / "out" / "report.json").read_text())["checks"]
    assert [c["name"] for c in checks if not c["passed"]] == []
    assert math.isfinite(checks[0]["value"])
