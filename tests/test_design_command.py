"""``strainwave design``: bad input exits 2 before the search, a search without a tooth
exits 3 and writes nothing, --force replaces a file with the design found.

The runs over the gear range, with ``strainwave build`` of each written file, the JSON and
the file's header, are in tests/test_design_gears.py.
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


def test_a_folder_that_takes_no_file_is_refused_before_the_search(tmp_path, monkeypatch):
    """os.access says yes to root everywhere (/proc, a read-only mount): the probe file the
    write would create is what decides. The control: the same folder taking files."""
    import errno
    import tempfile

    from strainwave.export.design_file_output import design_file_problem

    assert design_file_problem(tmp_path / "new.toml", False) is None
    real_mkstemp = tempfile.mkstemp

    def read_only(*args, dir=None, **kw):
        if Path(dir) == tmp_path:
            raise OSError(errno.EROFS, "Read-only file system")
        return real_mkstemp(*args, dir=dir, **kw)

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    run = run_cli("design", "--output", str(tmp_path / "new.toml"))
    _one_line(run, 2, f"cannot write into {str(tmp_path)!r}: Read-only file system")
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


def test_force_replaces_a_design_file_and_progress_goes_to_stderr(tmp_path):
    """The paper's tooth at its threshold meets every criterion: one tooth judged."""
    target = tmp_path / "mine.toml"
    target.write_text("# old\n")
    run = run_cli("design", "--output", str(target), "--force", "--evaluations", "1",
                  cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    design = load_design(target)
    assert design.name == "mine" and design.gear.module == 0.3175
    assert target.read_text().startswith("# strainwave design file, made by `strainwave design`")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.toml"]
    assert "strainwave design: searching a tooth for m = 0.3175 mm, z1 = 160" in run.stderr
    assert "done: 1 teeth judged" in run.stderr
    assert run.stdout.startswith("wrote ") and "strainwave build" in run.stdout
