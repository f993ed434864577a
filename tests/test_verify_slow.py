"""The exit codes of whole runs on bad part files and failing designs (slow: each is a whole
`strainwave verify` or `strainwave build`; tests/test_verify.py checks every bad file at the
level of its checks in the default run).

`strainwave verify` exits 3 on each bad folder with the failure that names the file, the
tooth and the figure; `strainwave build` of a design that fails a check writes every file and
exits 3, or 0 with --no-fail-on-check.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from bad_parts import (parts_folder, write_offset_circular_spline, write_other_flexspline,
                       write_scaled_stl, write_two_solids, write_without_tooth_zero)
from cli_runner import run_cli
from junit_schema import validate_junit

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def good(reference_build) -> Path:
    return reference_build[0]


def _fs_solid(good: Path):
    from strainwave.cad.part_files import read_step

    return read_step(good / "flexspline.step").solids[0]


CASES = {
    # name: (replaced file, how it is made, the failing check that must name it)
    "cs-flank-5um": ("circular_spline_step",
                     lambda good, path: write_offset_circular_spline(path),
                     "circular_spline.step: flank of every tooth", "CS tooth"),
    "fs-159-teeth": ("flexspline_step",
                     lambda good, path: write_without_tooth_zero(_fs_solid(good), path),
                     "flexspline.step: teeth counted", "159"),
    "stl-scaled": ("flexspline_stl",
                   lambda good, path: write_scaled_stl(good / "flexspline.stl", path),
                   "flexspline.stl: section", "FS tooth"),
    "two-solids": ("flexspline_step",
                   lambda good, path: write_two_solids(_fs_solid(good), path),
                   "flexspline.step: solids in the file", "volumes"),
    "fs-module-0.32": ("flexspline_step", lambda good, path: write_other_flexspline(path),
                       "flexspline.step: tip radius of every tooth", "FS tooth"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_verify_exits_3_on_a_bad_file(tmp_path, good, case):
    replaced, make, check, named = CASES[case]
    suffix = ".stl" if replaced.endswith("stl") else ".step"
    bad = make(good, tmp_path / f"bad{suffix}")
    folder = parts_folder(good, tmp_path / "parts", **{replaced: bad})
    junit = tmp_path / "verify.xml"
    done = run_cli("verify", "--parts", folder, "--json", "--junit", junit)
    assert done.returncode == 3, done.stderr[-2000:]
    data = json.loads(done.stdout)
    failing = [c for c in data["checks"] if not c["passed"]]
    hit = [c for c in failing if c["name"].startswith(check)]
    assert hit and named in hit[0]["detail"], failing
    result = validate_junit(junit)
    assert sorted(result.failures) == sorted(c["name"] for c in failing)
    assert len(result.passes) == len(data["checks"]) - len(failing)
    if case == "cs-flank-5um":                # the files' own teeth interfere too
        assert any(c["name"].startswith("interference") and c["value"] > 4.9
                   for c in failing)


def test_build_that_fails_a_check_writes_everything_and_exits_3(tmp_path):
    args = ["build", "--set", "circular_spline.flank_offset=-0.005", "--set", "check.angles=8"]
    junit = tmp_path / "build.xml"
    done = run_cli(*args, "--out", tmp_path / "failing", "--junit", junit)
    assert done.returncode == 3, done.stderr[-2000:]
    report = json.loads((tmp_path / "failing" / "report.json").read_text())
    failing = [c["name"] for c in report["checks"] if not c["passed"]]
    assert any(name.startswith("interference") for name in failing)
    assert sorted(validate_junit(junit).failures) == sorted(failing)
    assert "FAIL  interference" in done.stdout
    again = run_cli(*args, "--out", tmp_path / "tolerant", "--no-fail-on-check")
    assert again.returncode == 0, again.stderr[-2000:]
    assert (tmp_path / "tolerant" / "report.json").read_bytes() == (
        tmp_path / "failing" / "report.json").read_bytes()
