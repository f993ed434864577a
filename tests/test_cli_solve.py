"""The `strainwave solve` command: JSON contract, bad input, lazy imports."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_runner import run_cli as run_in_process

from strainwave.export.cli import main
from strainwave.profiles import REFERENCE_GEAR, solve


def run_cli(*args: str, cwd: Path | None = None):
    """In-process (tests/cli_runner.py); the lazy-import test below starts a real process."""
    return run_in_process(*args, cwd=cwd)


@pytest.fixture(scope="module")
def exact_json() -> dict:
    done = run_cli("solve", "--json")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)   # nothing else on stdout, or this fails


def test_json_has_the_documented_fields(exact_json):
    d = exact_json
    assert d["principle"] == "exact" and d["method"] == "kinematic"
    assert d["units"]["length"] == "mm" and d["units"]["angle"] == "deg"
    assert d["roots_per_s"] == {"2": d["s_samples"]} and d["s_samples"] >= 1000
    assert [dom["name"] for dom in d["domains"]] == ["CED-1", "CED-2"]
    for dom in d["domains"]:
        assert [seg["segment"] for seg in dom["segments"]] == ["convex", "tangent", "concave"]
        for seg in dom["segments"]:
            assert len(seg["ctp_mm"]) >= 50
            assert seg["s_mm"][0] <= seg["s_mm"][1] and seg["phi1_deg"][0] <= seg["phi1_deg"][1]
    for arc in ("convex", "concave"):
        a = d["cs_arcs"][arc]
        assert len(a["center_mm"]) == 2 and a["radius_mm"] > 0 and 0 <= a["rms_um"] < 1
    assert d["seconds"] > 0


def test_json_matches_the_library(exact_json):
    """The CLI reports the solver's numbers, converted to degrees, not something else."""
    result = solve(REFERENCE_GEAR)
    piece = result.piece("CED-2", "concave")
    seg = exact_json["domains"][1]["segments"][2]
    assert seg["phi1_deg"] == pytest.approx([math.degrees(piece.phi1.min()),
                                             math.degrees(piece.phi1.max())], abs=1e-9)
    np.testing.assert_allclose(np.array(seg["ctp_mm"]), piece.points, atol=1e-12)


def test_json_reports_both_flank_fits_with_their_point_counts(exact_json):
    """All CTP points (the paper's recipe, also ``cs_arcs``) and the active ones (the parts'
    fit): the counts are the library's, and only the active fit leaves points out."""
    from strainwave.profiles.flank import fit_active_flank

    fits = exact_json["cs_flank_fits"]
    active = fit_active_flank(solve(REFERENCE_GEAR))
    assert fits["parts"] == {"principle": "exact", "method": "kinematic", "points": "active",
                             "this_solution": True}
    for arc, points in (("concave", active.concave_points), ("convex", active.convex_points)):
        assert fits["all"][arc]["points"] == fits["all"][arc]["ctp_points"]
        paper = {k: v for k, v in fits["all"][arc].items() if k != "ctp_points"}
        assert paper == {k: v for k, v in exact_json["cs_arcs"][arc].items() if k != "fitted_to"}
        assert fits["active"][arc]["points"] == len(points)
        assert fits["active"][arc]["ctp_points"] == fits["all"][arc]["ctp_points"]
        assert fits["active"][arc]["radius_mm"] == getattr(active.flank, arc).radius
    # The reference gear's CED-2 convex piece is partly undercut: the fits differ there.
    assert fits["active"]["convex"]["points"] < fits["active"]["convex"]["ctp_points"]
    assert fits["active"]["convex"]["radius_mm"] != fits["all"]["convex"]["radius_mm"]


def test_approximate_reports_deformed_curve_angle():
    done = run_cli("solve", "--json", "--principle", "approximate", "--method", "envelope")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["principle"] == "approximate" and d["method"] == "envelope"
    result = solve(REFERENCE_GEAR, "approximate", "envelope")
    piece = result.piece("CED-1", "convex")
    # phi1 = phi + v/r_m differs from the solver parameter phi: the report must use phi1.
    assert not np.allclose(piece.phi1, piece.q, atol=1e-6)
    lo, hi = d["domains"][0]["segments"][0]["phi1_deg"]
    assert lo == pytest.approx(math.degrees(piece.phi1.min()), abs=1e-9)
    assert hi == pytest.approx(math.degrees(piece.phi1.max()), abs=1e-9)


def test_table_output_is_readable():
    done = run_cli("solve")
    assert done.returncode == 0, done.stderr
    assert "CED-1" in done.stdout and "CED-2" in done.stdout and "(deg)" in done.stdout
    assert "radius" in done.stdout and "rms" in done.stdout
    assert "(405 of 405 CED-2 convex points)" in done.stdout            # all points
    assert "(310 of 405 CED-2 convex points)" in done.stdout            # the active ones
    assert "the parts are made from the active-point fit of the exact principle" in done.stdout


BAD_INPUT = [
    (["--set", "tooth.convex_radius=-0.6"], "tooth.convex_radius"),
    (["--set", "tooth.bogus=1"], "tooth.bogus"),
    (["--set", "tooth.pressure_angle_deg=90"], "tooth.pressure_angle_deg"),
    (["--set", "tooth.addendum=\"big\""], "tooth.addendum"),
    (["--set", "gear.circular_spline_teeth=160"], "gear.circular_spline_teeth"),
    (["--set", "gear.circular_spline_teeth=163"], "gear.circular_spline_teeth"),
    (["--set", "gear.flexspline_teeth=160.5"], "gear.flexspline_teeth"),
    (["--set", "wave_generator.deformation_coefficient=0"], "wave_generator.deformation_coefficient"),
    (["--set", "wave_generator.law=\"square\""], "wave_generator.law"),
    (["--set", "tooth.concave_shift=0.11", "--set", "tooth.concave_offset=0.3214"],
     "tooth.concave_offset"),
    (["--set", "noequals"], "noequals"),
    (["--principle", "fuzzy"], "--principle"),
    (["does-not-exist.toml"], "does-not-exist.toml"),
]


@pytest.mark.parametrize(("args", "named"), BAD_INPUT)
def test_bad_input_exits_2_naming_the_key(args, named, tmp_path):
    done = run_cli("solve", "--json", *args, cwd=tmp_path)
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert named in done.stderr
    assert "Traceback" not in done.stderr
    assert done.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_bad_design_file(tmp_path):
    design = tmp_path / "bad.toml"
    design.write_text("[tooth]\nconvex_radius = 0.6\nunknown_key = 3\n")
    done = run_cli("solve", str(design), cwd=tmp_path)
    assert done.returncode == 2 and "tooth.unknown_key" in done.stderr
    design.write_text("[tooth\n")
    done = run_cli("solve", str(design), cwd=tmp_path)
    assert done.returncode == 2 and "not valid TOML" in done.stderr
    assert "Traceback" not in done.stderr


def test_design_file_changes_the_result(tmp_path):
    design = tmp_path / "cosine.toml"
    design.write_text('name = "cosine"\n[wave_generator]\nlaw = "cosine"\n')
    done = run_cli("solve", str(design), "--json")
    assert done.returncode == 0, done.stderr
    cosine = json.loads(done.stdout)
    assert cosine["design"] == "cosine" and cosine["gear"]["wave_generator_law"] == "cosine"
    reference = json.loads(run_cli("solve", "--json").stdout)
    assert cosine["domains"][1]["segments"][0]["phi1_deg"] != \
        reference["domains"][1]["segments"][0]["phi1_deg"]


def test_plots_are_written(tmp_path):
    assert main(["solve", "--plots", str(tmp_path / "plots")]) == 0
    for name in ("ced.png", "ctp.png"):
        data = (tmp_path / "plots" / name).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 20_000
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["ced.png", "ctp.png"]


def test_solve_path_does_not_import_cad_or_plotting():
    code = ("import sys, io, contextlib\n"
            "import strainwave.export.cli as cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    assert cli.main(['solve', '--json']) == 0\n"
            "heavy = [m for m in ('build123d', 'OCP', 'manifold3d', 'trimesh', 'matplotlib')"
            " if m in sys.modules]\n"
            "print(heavy)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, env=os.environ | {"PYTHONWARNINGS": "error"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
