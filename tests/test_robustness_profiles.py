"""Robustness of the math layer over the design space: every design is either solved and
analysed, or refused with a DesignError that says what is wrong; never another exception.

A small seeded sweep runs by default; the long one is marked slow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from strainwave.profiles import (REFERENCE_GEAR, DCAParams, DesignError, GearParams,
                                 WaveGeneratorParams, solve)
from strainwave.profiles.analysis import analyze

REF = REFERENCE_GEAR.tooth


@st.composite
def designs(draw):
    """Tooth counts 100-400 with z2 - z1 = 2, modules 0.2-1.0, deformation 0.8-1.2, and the
    DCA parameters scaled with the module and varied around the reference tooth."""
    z1 = draw(st.integers(50, 200)) * 2
    module = draw(st.floats(0.2, 1.0))
    k = module / REF.module

    def vary(value, spread):
        return value * k * draw(st.floats(1 - spread, 1 + spread))

    tooth = dict(module=module, addendum=vary(REF.addendum, 0.1),
                 whole_depth=vary(REF.whole_depth, 0.05), root_distance=vary(REF.root_distance, 0.1),
                 convex_radius=vary(REF.convex_radius, 0.15), convex_shift=vary(REF.convex_shift, 0.2),
                 convex_offset=vary(REF.convex_offset, 0.05),
                 concave_radius=vary(REF.concave_radius, 0.15),
                 pressure_angle=math.radians(draw(st.floats(6.0, 18.0))),
                 tangent_length=vary(REF.tangent_length, 0.6))
    kappa = draw(st.floats(0.8, 1.2))
    law = draw(st.sampled_from(["ellipse", "cosine"]))
    return z1, tooth, kappa, law


def _check(design, with_analysis: bool) -> str:
    z1, tooth, kappa, law = design
    try:
        gear = GearParams(tooth=DCAParams(**tooth), flexspline_teeth=z1,
                          circular_spline_teeth=z1 + 2,
                          wave_generator=WaveGeneratorParams(kappa, law))
    except DesignError as err:
        assert "=" in str(err)        # names the parameter and its value
        return "refused"
    result = solve(gear)
    assert result.max_residual <= 1e-9
    assert result.success or result.message
    if with_analysis:
        try:
            analysis = analyze(gear)
        except DesignError as err:
            assert str(err)
            return "refused by the analysis"
        for table in analysis.backlash.values():
            assert np.all(np.isfinite(table.normal))
    return "solved"


@seed(20261215)
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs())
def test_small_seeded_sweep_never_crashes(design):
    _check(design, with_analysis=True)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs())
def test_long_sweep_never_crashes(design):
    _check(design, with_analysis=True)


def test_results_are_deterministic():
    a, b = analyze(REFERENCE_GEAR), analyze(REFERENCE_GEAR)
    for key in a.backlash:
        np.testing.assert_array_equal(a.backlash[key].normal, b.backlash[key].normal)
    np.testing.assert_array_equal(a.flanks["exact"].convex.center, b.flanks["exact"].convex.center)
