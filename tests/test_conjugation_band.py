"""The band of deformation coefficients in which a tooth has a conjugate CS flank.

Known answers: the paper's tooth at z1 = 160 conjugates from 0.995 to 1.005 (README: the
coefficient scan of the robustness sweep and of design.md); below, the middle of its flank
has no conjugate position, above, the CS convex arc has no active point. The quick two-root
test must agree with the solver's own verdict.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from strainwave.profiles import REFERENCE_GEAR, SolverParams, solve
from strainwave.profiles.conjugation_band import (ConjugationBand, conjugation_band,
                                                  conjugation_threshold, flank_conjugates,
                                                  two_roots_everywhere, with_coefficient)
from strainwave.profiles.tooth_proportions import ToothProportions


def test_the_reference_band():
    band = conjugation_band(REFERENCE_GEAR, 0.985, 1.015, 0.0025)
    assert band.runs == ((0.995, 1.005),)
    assert band.text() == "deformation_coefficient 0.995-1.005"


def test_a_scan_is_kept_per_gear_without_its_coefficient():
    """The refusal of a design scans its gear; the same gear at another coefficient is the
    same scan (kept), another tooth count or grid is not."""
    band = conjugation_band(REFERENCE_GEAR, 0.985, 1.015, 0.0025)
    assert conjugation_band(with_coefficient(REFERENCE_GEAR, 0.98), 0.985, 1.015, 0.0025) is band
    assert conjugation_band(REFERENCE_GEAR, 0.985, 1.015, 0.005) is not band
    other = dataclasses.replace(REFERENCE_GEAR, flexspline_teeth=158, circular_spline_teeth=160)
    assert conjugation_band(other, 0.985, 0.99, 0.005) is not band


@pytest.mark.parametrize("kappa, conjugates", [(0.99, False), (1.0, True), (1.01, False)])
def test_either_side_of_the_band(kappa, conjugates):
    """0.99: flank points without a conjugate position; 1.01: the CED-2 convex CTP wholly
    undercut, so the CS convex arc cannot be fitted."""
    gear = with_coefficient(REFERENCE_GEAR, kappa)
    assert flank_conjugates(gear) is conjugates
    if kappa == 1.01:
        assert solve(gear).success          # dual conjugate, and still refused


def test_a_gear_without_a_band():
    """The paper's tooth scaled to a 60-tooth gear conjugates nowhere in 0.8-1.2 (its
    threshold is 1.18, and there the CED-1 concave envelope covers the CED-2 convex CTP)."""
    proportions = ToothProportions.of_tooth(REFERENCE_GEAR.tooth)
    gear = dataclasses.replace(REFERENCE_GEAR, tooth=proportions.tooth(0.3175),
                               flexspline_teeth=60, circular_spline_teeth=62)
    band = conjugation_band(gear, 0.8, 1.2, 0.01)
    assert band.empty
    assert band.text() == "no deformation_coefficient in 0.80-1.20 conjugates"


@pytest.mark.parametrize("kappa", np.linspace(0.985, 1.005, 9))
def test_two_root_test_agrees_with_the_solver(kappa):
    gear = with_coefficient(REFERENCE_GEAR, float(kappa))
    solver = SolverParams(200, 40, 541)
    assert two_roots_everywhere(gear, "exact", solver) == solve(gear, "exact", "kinematic",
                                                                 solver).success


def test_threshold_by_bisection():
    at = lambda kappa: with_coefficient(REFERENCE_GEAR, kappa)   # noqa: E731
    threshold = conjugation_threshold(at, 0.8, 1.2)
    assert 0.990 < threshold < 0.996
    assert two_roots_everywhere(at(threshold)) and not two_roots_everywhere(at(threshold - 5e-4))
    # A warm start from a guess finds the same threshold.
    assert conjugation_threshold(at, 0.8, 1.2, guess=1.003) == pytest.approx(threshold, abs=2e-4)
    # Nothing conjugates below 0.98: no threshold in the range.
    assert conjugation_threshold(at, 0.8, 0.98) is None


def test_band_text_joins_runs():
    band = ConjugationBand(((0.9, 0.9125), (1.0, 1.0025)), (0.8, 1.2), 0.0025, 0.0)
    assert band.text() == "deformation_coefficient 0.90-0.9125 and 1.00-1.0025"


# --------------------------------------------------------------------------------------------
# The band in the refusal of a design without a conjugate CS flank (issue 12, point 3)


def _refusal(tmp_path, *overrides: str) -> str:
    from cli_runner import run_cli

    args = [item for pair in (("--set", o) for o in overrides) for item in pair]
    run = run_cli("build", *args, "--out", tmp_path / "out")
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("strainwave: error: design 'reference' "
                                                   "cannot be built: "), run.stderr
    assert not (tmp_path / "out").exists()
    return lines[0]


def test_a_refusal_gives_the_band(tmp_path):
    line = _refusal(tmp_path, "wave_generator.deformation_coefficient=0.98")
    assert "not dual conjugate" in line
    assert line.endswith("for this tooth and gear the CS flank conjugates at "
                         "deformation_coefficient 0.995-1.005 (a scan of 0.80-1.20 by 0.0025)")


def test_a_refusal_says_when_no_coefficient_conjugates(tmp_path):
    line = _refusal(tmp_path, "gear.flexspline_teeth=60", "gear.circular_spline_teeth=62")
    assert line.endswith("for this tooth and gear no deformation_coefficient in 0.80-1.20 "
                         "conjugates: `strainwave design` searches a tooth that does")
