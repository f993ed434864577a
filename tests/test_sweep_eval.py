"""The sweep's lean evaluation reports the numbers of the full commands: the figures of one
design against :func:`strainwave.profiles.analysis.analyze` (which also computes what the
sweep skips), and the check stage against the interference check of a real build; the
closed-form circle crossing of the swept boundary against the placed flank itself.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from strainwave.export.analysis_report import analyze_design
from strainwave.export.design import preset_design
from strainwave.export.sweep_eval import design_figures, evaluate_design
from strainwave.profiles import REFERENCE_GEAR, solve
from strainwave.profiles.circle_crossings import flank_circle_crossing
from strainwave.profiles.deformation import to_cs_frame


def test_lean_figures_are_the_analysis_figures():
    """Against `strainwave analyze`'s analysis of the design (which also computes the
    trajectories and the mixed backlash tables the sweep skips)."""
    base = preset_design("reference")
    figures = design_figures(base, ("solve", "analyze"))
    full = analyze_design(base)
    assert figures["teeth_in_mesh"] == full.teeth == 21
    for p in ("exact", "approximate"):
        normal = full.backlash[p, p].normal * 1e3
        assert figures[f"{p}_backlash_min_um"] == float(normal.min())
        assert figures[f"{p}_backlash_max_um"] == float(normal.max())
        for d, domain in enumerate(full.results[p].domains, start=1):
            phi1 = np.concatenate([piece.phi1 for piece in domain.pieces])
            assert figures[f"{p}_ced{d}_span_deg"] == math.degrees(phi1.max() - phi1.min())
            depths = [c.max_depth_um for c in full.classes[p]
                      if c.domain == f"CED-{d}" and c.status != "off span"]
            assert figures[f"{p}_undercut_ced{d}_um"] == max(depths)
    # The README's figures of the reference gear, to its printed digits.
    assert round(figures["exact_backlash_min_um"], 3) == -0.059
    assert round(figures["exact_backlash_max_um"], 3) == 0.409
    assert round(figures["approximate_backlash_min_um"], 3) == -0.168


def test_check_stage_is_the_build_check(reference_build):
    """36 WG angles are every 20th of the build's 720: the same clearances."""
    out = reference_build[0]
    built = json.loads((out / "report.json").read_text())["interference"]
    every_20th = built["min_clearance_um"][::20]
    row = evaluate_design(1, {"check.angles": 36}, preset_design("reference"),
                          ("solve", "check"))
    assert row["status"] == "ok", row["reason"]
    assert row["interference"] is False
    assert row["min_clearance_um"] == pytest.approx(min(every_20th), abs=1e-9)
    # Negative control: CS teeth 5 um thicker interfere (README: 5.06 to 5.10 um deep).
    thick = evaluate_design(2, {"check.angles": 36, "circular_spline.flank_offset": -0.005},
                            preset_design("reference"), ("solve", "check"))
    assert thick["interference"] is True
    assert -5.2 < thick["min_clearance_um"] < -5.0


def test_refused_and_failed_rows():
    base = preset_design("reference")
    odd = evaluate_design(4, {"gear.circular_spline_teeth": 163}, base, ("solve",))
    assert odd["status"] == "refused" and "gear.circular_spline_teeth = 163" in odd["reason"]
    # A wrong type that slipped past the plan (it cannot: the plan checks types) is refused
    # by the loader too, not a crash.
    wrong = evaluate_design(5, {"gear.module": "big"}, base, ("solve",))
    assert wrong["status"] == "refused" and "must be a finite number" in wrong["reason"]


def test_circle_crossing_lies_on_the_circle():
    result = solve(REFERENCE_GEAR)
    model, profile = result.model, result.profile
    rng = np.random.default_rng(3)
    q = rng.uniform(-math.pi / 2, math.pi / 2, 4000)
    kin = model.kinematics(q)
    ends = [np.hypot(*to_cs_frame(kin, profile.point(np.full(q.size, s))).T)
            for s in (0.0, profile.length)]
    # Radii spread over and beyond the span of each placed flank.
    radii = ends[1] + rng.uniform(-0.2, 1.2, q.size) * (ends[0] - ends[1])
    s = flank_circle_crossing(profile, kin, radii)
    inside = (radii <= ends[0]) & (radii >= ends[1])
    assert np.array_equal(np.isfinite(s), inside)                 # NaN exactly off the flank
    assert inside.sum() > 2500 and (~inside).sum() > 500
    placed = to_cs_frame(model.kinematics(q[inside]), profile.point(s[inside]))
    assert np.max(np.abs(np.hypot(*placed.T) - radii[inside])) < 1e-12     # mm
    # Every segment is met (convex, tangent, concave).
    assert set(profile.segment_index(s[inside])) == {0, 1, 2}
