"""The presets that `strainwave design` made (small-reducer, large-reducer): each meets
every criterion of the search with the build's sampling (default run) and builds with every
check of report.json passing (slow); they load by name like the reference.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest

from strainwave.export.design import load_design
from strainwave.profiles import PRESETS
from strainwave.profiles.design_figures import VERIFY, assess, measure_design
from strainwave.profiles.tooth_proportions import ToothProportions

from cli_runner import run_cli

DESIGNED = ("small-reducer", "large-reducer")


@pytest.mark.parametrize("name", ["small-reducer",
                                  pytest.param("large-reducer", marks=pytest.mark.slow)])
def test_a_designed_preset_meets_every_criterion(name):
    figures = measure_design(PRESETS[name], VERIFY)
    failed = [c for c in assess(figures) if not c.passed]
    assert figures.complete and failed == []
    # The control: the same tooth one hundredth off its coefficient fails.
    gear = PRESETS[name]
    off = dataclasses.replace(gear, wave_generator=dataclasses.replace(
        gear.wave_generator,
        deformation_coefficient=gear.wave_generator.deformation_coefficient - 0.01))
    assert any(not c.passed for c in assess(measure_design(off)))


@pytest.mark.parametrize(("name", "module", "teeth"), [("small-reducer", 0.2, 100),
                                                        ("large-reducer", 0.5, 200)])
def test_a_designed_preset_is_its_gear_with_the_tooth_in_modules(name, module, teeth):
    design = load_design(preset=name)
    gear = design.gear
    assert (gear.module, gear.flexspline_teeth, gear.circular_spline_teeth) == \
        (module, teeth, teeth + 2)
    proportions = ToothProportions.of_tooth(gear.tooth)
    assert proportions.root_distance == pytest.approx(0.415 / 0.3175)
    assert 1.0 <= proportions.whole_depth <= 2.0


def test_the_presets_command_lists_them():
    run = run_cli("presets")
    assert run.returncode == 0
    for name in ("reference", *DESIGNED):
        assert f"{name}: " in run.stdout


@pytest.mark.slow
@pytest.mark.parametrize("name", DESIGNED)
def test_a_designed_preset_builds_with_every_check_passing(name, tmp_path):
    done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--preset",
                           name, "--out", str(tmp_path / name)], capture_output=True, text=True,
                          timeout=1800)
    assert done.returncode == 0, done.stderr[-2000:]
    checks = json.loads((tmp_path / name / "report.json").read_text())["checks"]
    assert [c["name"] for c in checks if not c["passed"]] == []
