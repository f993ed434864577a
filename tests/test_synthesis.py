"""The tooth search (strainwave.profiles.synthesis) on budgets that fit the default run.

The long runs over the gear range are in tests/test_design_gears.py (slow). Here: a search
that starts feasible (the paper's gear) ends with a verified tooth that keeps the gear and
meets every criterion; a search with no budget to reach a feasible tooth reports the failed
criterion and its best figures instead of a tooth.
"""

from __future__ import annotations


import pytest

from strainwave.profiles import REFERENCE_GEAR, GearParams, WaveGeneratorParams
from strainwave.profiles.design_figures import VERIFY, assess, measure_design
from strainwave.profiles.synthesis import (REFERENCE_PROPORTIONS, VARIABLES, SynthesisOptions,
                                           synthesize)


@pytest.fixture(scope="module")
def reference_search():
    steps = []
    result = synthesize(REFERENCE_GEAR, SynthesisOptions(max_evaluations=12, patience=6,
                                                         restart_after=12),
                        progress=lambda n, best, figures: steps.append((n, best)))
    return result, steps


def test_the_search_keeps_the_gear(reference_search):
    result, _ = reference_search
    gear = result.gear
    assert (gear.module, gear.flexspline_teeth, gear.circular_spline_teeth) == (0.3175, 160, 162)
    assert gear.wave_generator.law == "ellipse"
    # d_s (the FS rim) is kept in modules.
    assert gear.tooth.root_distance == pytest.approx(REFERENCE_GEAR.tooth.root_distance)


@pytest.mark.slow
def test_the_result_meets_every_criterion_again(reference_search):
    """The verdict is the build's sampling, re-measured here from the gear alone."""
    result, _ = reference_search
    assert result.success, result.message
    figures = measure_design(result.gear, VERIFY)
    assert all(c.passed for c in assess(figures)), [c for c in assess(figures) if not c.passed]
    assert figures.backlash_max_um == pytest.approx(result.figures.backlash_max_um, abs=1e-9)


def test_progress_is_reported_and_the_best_only_improves(reference_search):
    result, steps = reference_search
    assert [n for n, _ in steps] == list(range(1, result.evaluations + 1))
    values = [best for _, best in steps]
    assert values == sorted(values, reverse=True)


def test_the_search_stays_in_its_box(reference_search):
    result, _ = reference_search
    p = result.proportions
    box = {name: (low, high) for name, low, high in VARIABLES}
    assert box["convex_radius"][0] <= p.convex_radius <= box["convex_radius"][1]
    assert box["whole_depth"][0] <= p.whole_depth <= box["whole_depth"][1]
    assert 0.8 <= result.gear.wave_generator.deformation_coefficient <= 1.2


def test_no_budget_no_tooth():
    """Negative control: the paper's tooth on a 60-tooth gear has no conjugate CS flank in
    0.8-1.2; three evaluations cannot find one, and the result says which criterion fails."""
    gear = GearParams(tooth=REFERENCE_PROPORTIONS.tooth(0.3175), flexspline_teeth=60,
                      circular_spline_teeth=62, wave_generator=WaveGeneratorParams(1.0, "ellipse"))
    result = synthesize(gear, SynthesisOptions(max_evaluations=3, restart_after=3))
    assert not result.success
    assert result.evaluations == 3
    failed = [c for c in result.criteria if not c.passed]
    assert failed and failed[0].name in result.message
