"""Acceptance of `strainwave design` (issue 12): for every gear of the seeded set
(tests/design_gear_set.py) the command writes a design file whose `strainwave build` exits 0
with every check of report.json passing.

The design and build of every gear (the commands' defaults) run under ``-m slow``
(.ci/run runs them): a build takes 15-100 s, past the default run's budget. The default run
designs the two cheapest gears of the set (``DEFAULT_RUN``) with a short search (10 and 100
teeth judged; the search verifies its tooth with the build's sampling), builds them, and
asserts the same: every check of report.json passing, the written file, its gear,
proportions and JSON. Each gear is designed and built once per session (a module-scoped
fixture), in this process, as `strainwave design` and `strainwave build` run.
"""

from __future__ import annotations

import json
import math

import pytest

from strainwave.export.design import load_design
from strainwave.profiles.tooth_proportions import proportion_violations, tooth_figures

from cli_runner import run_cli
from design_gear_set import DEFAULT_RUN, GEARS, overrides


def _id(gear) -> str:
    module, teeth, law = gear
    return f"m{module:g}-z{teeth}-{law}"


#: (index into GEARS, teeth judged or None for the command's default): the short searches of
#: the default run, the full runs (slow).
QUICK = [pytest.param((i, n), id=_id(GEARS[i]) + "-quick") for i, n in DEFAULT_RUN.items()]
FULL = [pytest.param((i, None), id=_id(g), marks=pytest.mark.slow) for i, g in enumerate(GEARS)]
#: The gear whose short search adds a backlash allowance (the --keep-flank-offset control).
WITH_ALLOWANCE = next(g for g in GEARS if g[:2] == (0.79, 98))


@pytest.fixture(scope="module")
def designed(request, tmp_path_factory):
    """(gear, folder, design run, build run or None when the design failed)."""
    index, evaluations = request.param
    folder = tmp_path_factory.mktemp(_id(GEARS[index]))
    design_file = folder / "designed.toml"
    design = run_cli("design", *overrides(GEARS[index]), "--json", "--output", design_file,
                     *(["--evaluations", str(evaluations)] if evaluations else []))
    build = None
    if design.returncode == 0:
        build = run_cli("build", design_file, "--out", folder / "out")
    return GEARS[index], folder, design, build


@pytest.mark.parametrize("designed", QUICK + FULL, indirect=True)
def test_design_writes_a_file_that_builds_with_every_check_passing(designed):
    gear, folder, design, build = designed
    assert design.returncode == 0, design.stderr[-2000:]
    assert build is not None and build.returncode == 0, build.stderr[-2000:]
    checks = json.loads((folder / "out" / "report.json").read_text())["checks"]
    failed = [c for c in checks if not c["passed"]]
    assert len(checks) >= 20 and failed == []


@pytest.mark.parametrize("designed", QUICK + FULL, indirect=True)
def test_the_designed_file_keeps_the_gear_and_its_proportions(designed):
    (module, teeth, law), folder, design, _ = designed
    assert design.returncode == 0, design.stderr[-2000:]
    designed = load_design(folder / "designed.toml")
    gear = designed.gear
    assert (gear.module, gear.flexspline_teeth, gear.circular_spline_teeth,
            gear.wave_generator.law) == (module, teeth, teeth + 2, law)
    assert 0.8 <= gear.wave_generator.deformation_coefficient <= 1.2
    assert proportion_violations(tooth_figures(gear.tooth)) == []
    assert 0.0 <= designed.circular_spline.flank_offset <= 0.005 * module


@pytest.mark.parametrize("designed", QUICK + FULL, indirect=True)
def test_the_json_says_what_was_chosen_and_every_criterion(designed):
    (module, _, _), folder, design, _ = designed
    report = json.loads(design.stdout)
    designed = load_design(folder / "designed.toml")
    chosen = report["chosen"]
    assert chosen["deformation_coefficient"] == designed.gear.wave_generator.deformation_coefficient
    assert chosen["tooth_mm"]["convex_radius"] == designed.gear.tooth.convex_radius
    assert chosen["tooth_modules"]["convex_radius"] * module == pytest.approx(
        designed.gear.tooth.convex_radius, rel=1e-12)
    assert chosen["flank_offset_mm"] == designed.circular_spline.flank_offset
    assert math.isfinite(report["objective"])
    assert report["criteria"] and all(c["passed"] for c in report["criteria"])
    assert all(c["unit"] for c in report["criteria"])
    # Every number with its unit: the design's as its file gives them (tooth in modules).
    units = report["design_units"]
    assert units["tooth"]["addendum"] == "module" and units["gear"]["module"] == "mm"
    assert units["check"]["tolerance"] == "mm" and report["units"]["objective"] == "um"
    # The header of the file says what was optimised and the figures reached.
    text = (folder / "designed.toml").read_text()
    figures = report["figures"]
    assert f"over {figures['teeth_in_mesh']} teeth in mesh" in text
    assert f"{figures['backlash_max_um']:.3f} um" in text


def test_keep_flank_offset_keeps_the_designs_offset(tmp_path):
    """--keep-flank-offset: the CS flank offset stays as the design gives it (0). The
    control: the same gear's search without it adds a backlash allowance (0.07 um for
    m 0.79, z1 98 on a 10-tooth search)."""
    search = ("design", *overrides(WITH_ALLOWANCE), "--evaluations", "10")
    design = run_cli(*search, "--json", "--output", tmp_path / "allowed.toml")
    assert design.returncode == 0, design.stderr[-2000:]
    assert json.loads(design.stdout)["chosen"]["backlash_allowance_mm"] > 0.0
    run = run_cli(*search, "--keep-flank-offset", "--output", tmp_path / "kept.toml")
    assert run.returncode == 0, run.stderr[-2000:]
    assert load_design(tmp_path / "kept.toml").circular_spline.flank_offset == 0.0
