"""The figures and criteria that decide a design, against the meshing analysis.

``measure_design`` with the build's sampling must give the reference gear's figures as the
analysis (and so report.json) gives them; each criterion has a negative control that fails
it: a coefficient below the band (no dual conjugation), above it (the CS convex arc
undercut), CS teeth 5 um too thick (interference), a tooth out of proportion.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from strainwave.profiles import REFERENCE_GEAR
from strainwave.profiles.analysis import analyze
from strainwave.profiles.conjugation_band import with_coefficient
from strainwave.profiles.design_figures import (SEARCH, VERIFY, DesignCriteria, assess,
                                                measure_design)
from strainwave.profiles.tooth_proportions import (ProportionLimits, ToothProportions,
                                                   proportion_violations, tooth_figures)


@pytest.fixture(scope="module")
def verified():
    return measure_design(REFERENCE_GEAR, VERIFY)


@pytest.fixture(scope="module")
def analysis():
    return analyze(REFERENCE_GEAR)


def _failed(figures, criteria=DesignCriteria()):
    return {c.name for c in assess(figures, criteria) if not c.passed}


@pytest.mark.slow
def test_verify_figures_are_the_analysis_figures(verified, analysis):
    table = analysis.backlash["exact", "exact"]
    assert verified.complete
    assert verified.teeth_in_mesh == analysis.teeth == 21
    assert verified.backlash_min_um == pytest.approx(table.normal.min() * 1e3, abs=1e-9)
    assert verified.backlash_max_um == pytest.approx(table.normal.max() * 1e3, abs=1e-9)
    flank = analysis.flanks["exact"]
    assert verified.fit_residual_um == pytest.approx(max(flank.concave.max_um,
                                                         flank.convex.max_um), abs=1e-12)
    approximate = analysis.flanks["approximate"]
    assert verified.approximate_fit_residual_um == pytest.approx(
        max(approximate.concave.max_um, approximate.convex.max_um), abs=1e-12)
    # README: 405 of CED-1 convex and 310 of 405 CED-2 convex points are active.
    assert (verified.concave_points, verified.convex_points,
            verified.convex_piece_points) == (405, 310, 405)


def test_interference_depth_is_the_clearance_sweeps(verified):
    """README (strainwave check): smallest clearance over the turn -0.098 um; the depth of
    the flank in the swept region is the same figure (to 0.01 um)."""
    assert verified.interference_um == pytest.approx(0.098, abs=0.01)


def test_reference_meets_every_criterion(verified):
    assert _failed(verified) == set()


def test_search_sampling_is_close_to_verify(verified):
    quick = measure_design(REFERENCE_GEAR, SEARCH)
    assert quick.complete
    assert quick.teeth_in_mesh == verified.teeth_in_mesh
    for name in ("interference_um", "backlash_min_um", "fit_residual_um"):
        assert getattr(quick, name) == pytest.approx(getattr(verified, name), abs=0.05), name
    assert quick.backlash_max_um == pytest.approx(verified.backlash_max_um, abs=0.1)


def test_below_the_band_fails_dual_conjugation():
    figures = measure_design(with_coefficient(REFERENCE_GEAR, 0.98))
    assert figures.stage == "not dual conjugate"
    assert "exact: sampled s with exactly two conjugate angles" in _failed(figures)
    two, samples = figures.two_roots["exact"]
    assert two < samples == 200


def test_above_the_band_the_convex_arc_is_undercut():
    figures = measure_design(with_coefficient(REFERENCE_GEAR, 1.02))
    assert figures.stage == "convex arc undercut"
    assert figures.convex_points == 0 and figures.convex_shortfall_um > 1.0
    assert "CED-2 convex CTP points on the swept boundary (CS convex arc)" in _failed(figures)


def test_thicker_cs_teeth_interfere():
    """README: with the CS teeth 5 um thicker the check finds 5.06-5.10 um overlaps."""
    figures = measure_design(REFERENCE_GEAR, SEARCH, flank_offset=-0.005)
    nominal = measure_design(REFERENCE_GEAR, SEARCH)
    assert figures.interference_um == pytest.approx(5.1, abs=0.06)
    # The backlash is the meshing analysis's, of the fitted flank (report.json's figure).
    assert figures.backlash_min_um == nominal.backlash_min_um
    failed = _failed(figures)
    assert "interference: deepest CS flank point inside the swept region" in failed
    # A looser tolerance accepts the same overlap.
    loose = DesignCriteria(interference_tolerance=0.006)
    assert "interference: deepest CS flank point inside the swept region" not in \
        _failed(figures, loose)


def test_proportions_of_the_reference_and_a_broken_limit():
    figures = tooth_figures(REFERENCE_GEAR.tooth)
    assert figures.whole_depth == pytest.approx(0.485 / 0.3175)
    assert figures.thickness_ratio == pytest.approx(1.785, abs=5e-4)       # errata 3
    assert proportion_violations(figures) == []
    narrow = ProportionLimits(whole_depth=(1.0, 1.5))
    (name, value, allowed), = proportion_violations(figures, narrow)
    assert (name, allowed) == ("whole_depth", "1 to 1.5") and value > 1.5


def test_proportions_scale_with_the_module():
    proportions = ToothProportions.of_tooth(REFERENCE_GEAR.tooth)
    for module in (0.1, 0.5, 1.0):
        tooth = proportions.tooth(module)
        assert tooth.whole_depth == pytest.approx(0.485 * module / 0.3175)
        assert tooth.derived_tangent_length == pytest.approx(0.05 * module / 0.3175)
        again = tooth_figures(tooth)
        assert again.thickness_ratio == pytest.approx(tooth_figures(REFERENCE_GEAR.tooth)
                                                      .thickness_ratio, abs=1e-9)
    assert math.degrees(proportions.pressure_angle) == pytest.approx(12.0)
    assert np.isclose(proportions.tooth(0.3175).concave_center,
                      REFERENCE_GEAR.tooth.concave_center, atol=1e-12).all()
