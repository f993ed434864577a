"""Meshing analysis: swept region, undercut classification, backlash, trajectory.

Expected values come from geometry (a conjugate pair has zero clearance where it is
conjugate; an offset flank adds its offset) or from a brute-force check written here, never
from the code's own output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from strainwave.cad.params import CircularSplineParams
from strainwave.profiles import DOMAINS, REFERENCE_GEAR, SEGMENTS, solve
from strainwave.profiles.analysis import analyze, backlash, trajectory
from strainwave.profiles.flank import FlankCurve
from strainwave.profiles.fitting import sample_cs_flank, synthesize_cs_flank
from strainwave.profiles.swept import CSToothSpan, classify_piece, ctp_flank, swept_boundary

CED1_TOLERANCE_MM = 1e-4     # 0.1 um
#: A CS tooth span that holds every point of these tests (a tip circle of 1 mm radius).
EVERY_RADIUS = CSToothSpan(1.0)


@pytest.fixture(scope="module")
def exact():
    return solve(REFERENCE_GEAR, "exact")


@pytest.fixture(scope="module")
def boundary(exact):
    radius = np.hypot(*np.vstack([p.points for d in exact.domains for p in d.pieces]).T)
    return swept_boundary(exact.model, exact.profile, np.linspace(radius.min(), radius.max(), 700))


@pytest.fixture(scope="module")
def ced1_flank(exact):
    """The CS made of the exact CED-1 CTP itself (all three pieces), not of fitted arcs."""
    pieces = [exact.piece("CED-1", s) for s in SEGMENTS]
    radius = np.hypot(*np.vstack([p.points for p in pieces]).T)
    return FlankCurve(ctp_flank(pieces, np.linspace(radius.min(), radius.max(), 20000)).points)


def _teeth_inside_ced1(exact, teeth):
    phi1 = exact.domain("CED-1").pieces
    lo = min(p.phi1.min() for p in phi1)
    hi = max(p.phi1.max() for p in phi1)
    table_phi1 = np.array([exact.model.kinematics(exact.model.q_of_phi(
        np.array(-(i) * 2 * math.pi / REFERENCE_GEAR.flexspline_teeth))).phi1
        for i in range(teeth)])
    return np.flatnonzero((table_phi1 >= lo) & (table_phi1 <= hi))


def test_conjugate_ctp_flank_has_zero_backlash_inside_ced1(exact, ced1_flank):
    table = backlash(exact.model, exact.profile, ced1_flank, teeth=21)
    inside = _teeth_inside_ced1(exact, 21)
    assert inside.size >= 4                    # teeth 1..5 for the reference gear
    assert np.all(np.abs(table.normal[inside]) <= CED1_TOLERANCE_MM), table.normal[inside] * 1e3
    # Outside CED-1 the same flank is not conjugate: it must not read as zero everywhere
    # (otherwise the test above could not fail).
    outside = np.setdiff1d(np.arange(21), inside)
    assert np.max(np.abs(table.normal[outside])) > 10 * CED1_TOLERANCE_MM


@pytest.mark.parametrize("flank_kind", ["fitted", "ctp"])
def test_flank_offset_adds_to_every_backlash(exact, ced1_flank, flank_kind):
    if flank_kind == "fitted":
        flank = FlankCurve(sample_cs_flank(synthesize_cs_flank(exact)))
    else:
        flank = ced1_flank
    base = backlash(exact.model, exact.profile, flank, teeth=21)
    moved = backlash(exact.model, exact.profile, flank.offset(0.005), teeth=21)
    np.testing.assert_allclose((moved.normal - base.normal) * 1e3, 5.0, atol=0.2)


def test_undercut_found_on_a_piece_made_to_be_inside(exact, boundary):
    piece = exact.piece("CED-1", "convex")          # on the boundary
    on_boundary = classify_piece(boundary, "CED-1", "convex", piece.points, EVERY_RADIUS)
    assert on_boundary.status == "active" and on_boundary.max_depth_um <= 0.1
    # The same piece pushed 5 um into the tooth space (against the FS outward normal, which
    # points into the CS material at contact) lies inside the region the FS sweeps: the
    # classification must say undercut, about 5 um deep.
    inside = piece.points - 0.005 * piece.normals
    moved = classify_piece(boundary, "test", "moved", inside, EVERY_RADIUS)
    assert moved.status == "undercut"
    assert moved.max_depth_um == pytest.approx(5.0, abs=0.01)
    assert moved.undercut_fraction > 0.9
    # Pushed the other way it is clear of the region: neither undercut nor on the boundary.
    clear = classify_piece(boundary, "test", "clear", piece.points + 0.005 * piece.normals,
                           EVERY_RADIUS)
    assert clear.status == "outside" and clear.max_depth_um < -4.5


def test_ctp_points_never_lie_outside_the_swept_region(exact, boundary):
    """Each CTP point is on the FS at its conjugate position, so it is in the closed region."""
    for d in DOMAINS:
        for s in SEGMENTS:
            depth = boundary.depth(exact.piece(d, s).points)
            assert np.nanmin(depth) >= -2e-5, (d, s, np.nanmin(depth))


def test_tip_corner_forms_part_of_the_boundary(boundary):
    corner = sum(hi - lo for lo, hi in boundary.runs("tip corner"))
    conjugate = sum(hi - lo for src in ("convex", "tangent", "concave") for lo, hi in boundary.runs(src))
    assert corner > 0.05 and conjugate > 0.2          # mm of radius each


def test_trajectory_places_tooth_one(exact):
    wg = -np.radians([0.0, 10.0, 45.0])
    tr = trajectory(exact.model, exact.profile, wg)
    # At WG 0 the tooth stands on the major axis: tip centre on +Y at r_m + w0 + h + d_s.
    gear = REFERENCE_GEAR
    expected = gear.neutral_radius + gear.radial_deformation + gear.tooth.tip_height
    assert tr.tip_center[0] == pytest.approx([0.0, expected], abs=1e-12)
    # The WG angle maps to phi = (z2/z1) phi_H, and the tooth moves to x2 > 0 as phi_H < 0.
    assert tr.q[2] == pytest.approx(exact.model.q_of_phi(np.array(wg[2] / gear.teeth_ratio)))
    assert tr.tip_center[1, 0] > 0 and tr.tip_center[2, 0] > tr.tip_center[1, 0]
    # Conjugate points satisfy the meshing equation at that position (they come from it).
    for j, found in enumerate(tr.conjugate_s):
        for s in found:
            piece_q = [p.q[np.argmin(np.abs(p.s - s))] for d in exact.domains for p in d.pieces
                       if p.size and p.s.min() <= s <= p.s.max()]
            assert min(abs(pq - tr.q[j]) for pq in piece_q) < math.radians(0.05)


def test_analysis_runs_and_reports_four_combinations(reference_analysis):
    a = reference_analysis
    assert set(a.backlash) == {(c, k) for c in ("exact", "approximate") for k in ("exact", "approximate")}
    assert a.teeth >= 10
    # The CS flank is fitted to active points only: none of them is undercut.
    b = a.boundaries["exact"]
    for piece_name in (("CED-1", "convex"), ("CED-2", "convex")):
        points = a.results["exact"].piece(*piece_name).points
        kept = points[b.depth(points) <= 1e-4]
        assert kept.shape[0] >= 50
    assert a.flanks["exact"].convex.residual_um.size < a.results["exact"].piece("CED-2", "convex").size


def test_analyze_cli_json(tmp_path):
    import json

    from cli_runner import run_cli

    done = run_cli("analyze", "--json", "--plots", tmp_path)
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    row = d["backlash"][0]
    assert row["tooth"] == 1 and row["phi_deg"] == 0.0
    for key in ("exact_on_exact_um", "approximate_on_approximate_um", "approximate_on_exact_um",
                "exact_on_approximate_um"):
        assert all(isinstance(r[key], float) for r in d["backlash"])
    statuses = {(p["principle"], p["domain"], p["segment"]): p["status"] for p in d["ctp_pieces"]}
    assert len(statuses) == 12 and statuses["exact", "CED-2", "concave"] == "undercut"
    assert all(isinstance(p["max_depth_um"], float) for p in d["ctp_pieces"])
    # Judged within the CS tooth as built by default: from the end of the fitted flank to the
    # default CS root radius (FS tip at the major axis + 0.25 m).
    root = CircularSplineParams().default_root_radius(REFERENCE_GEAR)
    for principle in ("exact", "approximate"):
        span = d["cs_tooth_span_mm"][principle]
        assert span["root_radius_mm"] == pytest.approx(root, abs=1e-12)
        assert span["tip_radius_mm"] == pytest.approx(d["cs_flanks"][principle]["tip_radius_mm"],
                                                      abs=1e-6)
        for p in d["ctp_pieces"]:
            if p["principle"] == principle and p["undercut_radius_mm"]:
                low, high = p["undercut_radius_mm"]
                assert span["tip_radius_mm"] <= low <= high <= span["root_radius_mm"]
    for principle in ("exact", "approximate"):
        tr = d["trajectory"][principle]
        assert len(tr["wg_deg"]) == len(tr["tip_mm"]) == 181
        assert tr["wg_deg"][0] == 0.0 and tr["wg_deg"][-1] == pytest.approx(-90.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["backlash.png", "ced.png", "ctp.png",
                                                         "trajectory.png"]


@pytest.mark.parametrize("setting, key", [
    ("gear.circular_spline_teeth=161", "gear.circular_spline_teeth"),
    # A CS tooth whose tip lies above its root has no radial span to judge the CTP in.
    ("circular_spline.tip_radius=25.99", "circular_spline.root_radius")])
def test_analyze_bad_input_exits_2(tmp_path, setting, key):
    from cli_runner import run_cli

    done = run_cli("analyze", "--set", setting, cwd=tmp_path)
    assert done.returncode == 2 and key in done.stderr
    assert "Traceback" not in done.stderr and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("distance", [0.005, -0.005, 0.0002])
def test_cs_flank_offset_is_exact(exact, distance):
    flank = synthesize_cs_flank(exact)
    moved = flank.offset(distance)
    points = sample_cs_flank(moved)
    # Every point of the moved flank lies ``distance`` into the material of the old one.
    np.testing.assert_allclose(-flank.signed_distance(points), distance, atol=1e-9)
    # And it is still two arcs joined by their common tangent.
    for circle, point in ((moved.concave, moved.tangent_start), (moved.convex, moved.tangent_end)):
        assert np.hypot(*(point - circle.center)) == pytest.approx(circle.radius, abs=1e-12)
    direction = moved.tangent_end - moved.tangent_start
    assert abs(direction @ moved.space_normal) < 1e-12 * np.hypot(*direction)
