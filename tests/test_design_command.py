"""``strainwave design``: bad input exits 2 before the search, a search without a tooth
exits 3 and writes nothing, a found tooth is written as a design file that loads back.

The runs over the gear range, with ``strainwave build`` of each written file, are in
tests/test_design_gears.py.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from strainwave.export.design import load_design

from cli_runner import run_cli


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else b""
            for p in sorted(folder.rglob("*"))}


def _one_line(run, code: int, says: str) -> str:
    assert run.returncode == code, (run.stdout, run.stderr)
    lines = run.stderr.strip().splitlines()
    last = lines[-1]
    assert last.startswith("strainwave: "), run.stderr
    assert says in last, last
    return last


@pytest.mark.parametrize(("args", "says"), [
    (["--set", "tooth.bogus=1"], "tooth.bogus"),
    (["--set", "gearbox.module=1"], "gearbox.module"),
    (["--set", "gear.flexspline_teeth=10"], "gear.flexspline_teeth = 10"),
    (["--set", "gear.circular_spline_teeth=163"], "gear.circular_spline_teeth = 163"),
    (["--set", "gear.module=-1"], "gear.module"),
    (["--evaluations", "0"], "--evaluations 0"),
    (["--output", "new.txt"], "must end in .toml"),
    (["--output", "missing/new.toml"], "does not exist"),
    (["--output", "old.toml"], "exists already; give --force"),
], ids=["unknown-key", "unknown-section", "z1-out-of-range", "odd-difference",
        "negative-module", "no-evaluations", "suffix", "missing-folder", "exists"])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, args, says):
    (tmp_path / "old.toml").write_text("# my own design\n")
    before = _snapshot(tmp_path)
    full = ["design", *args] + ([] if "--output" in args else ["--output", "new.toml"])
    run = run_cli(*full, cwd=tmp_path)
    line = _one_line(run, 2, says)
    assert line.startswith("strainwave: error: ")
    assert run.stdout == ""
    assert _snapshot(tmp_path) == before


def test_an_unwritable_folder_is_refused_before_the_search(tmp_path, monkeypatch):
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if Path(path) == tmp_path
                        else real_access(path, mode, **kw))
    run = run_cli("design", "--output", str(tmp_path / "new.toml"))
    _one_line(run, 2, "is not writable")
    assert "searching" not in run.stderr
    assert list(tmp_path.iterdir()) == []


def test_no_tooth_found_exits_3_with_one_line_and_writes_nothing(tmp_path):
    """The paper's tooth on a 60-tooth gear has no conjugate CS flank; three teeth judged
    cannot find one."""
    run = run_cli("design", "--set", "gear.flexspline_teeth=60",
                  "--set", "gear.circular_spline_teeth=62", "--evaluations", "3", "--json",
                  "--output", "new.toml", cwd=tmp_path)
    line = _one_line(run, 3, "no tooth meets the criteria after 3 teeth judged")
    assert line.startswith("strainwave: design: ") and "best reached:" in line
    assert [l for l in run.stderr.splitlines() if l.startswith("strainwave: ")] == [line]
    report = json.loads(run.stdout)
    assert report["success"] is False and report["output"] is None
    assert any(not c["passed"] for c in report["criteria"])
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("designed")
    run = run_cli("design", "--output", "mine.toml", "--json", "--evaluations", "30",
                  cwd=folder)
    return folder, run


def test_a_found_tooth_is_written_and_loads_back(designed):
    folder, run = designed
    assert run.returncode == 0, run.stderr
    design = load_design(folder / "mine.toml")
    assert design.name == "mine"
    gear = design.gear
    assert (gear.module, gear.flexspline_teeth, gear.circular_spline_teeth,
            gear.wave_generator.law) == (0.3175, 160, 162, "ellipse")
    text = (folder / "mine.toml").read_text()
    assert text.startswith("# strainwave design file, made by `strainwave design`")
    assert "Optimised: the [tooth] keys" in text and "Accepted proportions:" in text
    assert sorted(p.name for p in folder.iterdir()) == ["mine.toml"]


def test_the_json_has_the_chosen_values_the_objective_and_every_criterion(designed):
    folder, run = designed
    report = json.loads(run.stdout)
    assert report["success"] is True and report["output"] == "mine.toml"
    design = load_design(folder / "mine.toml")
    assert report["chosen"]["deformation_coefficient"] == \
        design.gear.wave_generator.deformation_coefficient
    assert report["chosen"]["tooth_mm"]["addendum"] == design.gear.tooth.addendum
    modules = report["chosen"]["tooth_modules"]
    assert modules["whole_depth"] == pytest.approx(design.gear.tooth.whole_depth / 0.3175)
    assert isinstance(report["objective"], float)
    names = [c["name"] for c in report["criteria"]]
    assert len(names) == len(set(names)) >= 10
    assert all(c["passed"] for c in report["criteria"])
    assert {"value", "limit", "unit", "rule"} <= set(report["criteria"][0])


def test_progress_goes_to_stderr(designed):
    _, run = designed
    assert "strainwave design: searching a tooth for m = 0.3175 mm, z1 = 160" in run.stderr
    assert "teeth judged" in run.stderr


def test_force_replaces_a_design_file(designed, tmp_path):
    folder, _ = designed
    target = tmp_path / "mine.toml"
    target.write_text("# old\n")
    run = run_cli("design", "--output", str(target), "--force", "--evaluations", "10",
                  cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert load_design(target).gear.module == 0.3175
