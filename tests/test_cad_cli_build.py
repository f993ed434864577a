"""`strainwave build`: bad input exits 2 with one line and writes nothing; writes are atomic."""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_runner import run_cli as run_strainwave

from strainwave.export import staging as staging_module
from strainwave.export.cli import main


def run_cli(*args: str, cwd: Path):
    return run_strainwave("build", *args, cwd=cwd)


def tree(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize(("args", "named"), [
    (["--set", "flexspline.colour=red"], "flexspline.colour"),
    (["--set", "flexspline.hub_bore_diameter=30"], "flexspline.hub_bore_diameter"),
    (["--set", "circular_spline.outer_diameter=40"], "circular_spline.outer_diameter"),
    # Only the solved flank can tell these two (checked before the CAD kernel loads).
    (["--set", "circular_spline.tip_radius=25.7"], "circular_spline.tip_radius"),
    (["--set", "circular_spline.root_radius=26.1"], "circular_spline.root_radius"),
    (["missing.toml"], "missing.toml"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, args, named):
    done = run_cli(*args, "--out", "deep/new/folder", cwd=tmp_path)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("strainwave: error: ") and named in lines[0]
    assert "Traceback" not in done.stderr and done.stdout == ""
    assert tree(tmp_path) == []


def test_out_must_be_a_folder(tmp_path):
    (tmp_path / "taken").write_text("x")
    done = run_cli("--out", "taken", cwd=tmp_path)
    assert done.returncode == 2 and "is not a folder" in done.stderr
    done = run_cli("--out", "taken/sub", cwd=tmp_path)
    assert done.returncode == 2 and "is not a folder" in done.stderr
    done = run_cli("--picture", "parts.jpg", "--out", "o", cwd=tmp_path)
    assert done.returncode == 2 and ".png" in done.stderr
    assert tree(tmp_path) == ["taken"]


def test_a_failing_write_leaves_no_partial_files(tmp_path, monkeypatch, capsys):
    """The STL writer fails after flexspline.step was written (and while the worker process
    writes its tables and plots): nothing of the run stays. One build covers the cases: DIR's
    missing parents and --picture's are removed again, a folder that existed keeps its file."""
    import strainwave.export.cad_files as cad_files

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(cad_files, "write_stl", disk_full)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "kept").mkdir()
    (tmp_path / "kept" / "notes.txt").write_text("mine")
    assert main(["build", "--out", "kept/new/reference", "--picture",
                 "pictures/parts.png"]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert tree(tmp_path) == ["kept", "kept/notes.txt"]
    assert (tmp_path / "kept" / "notes.txt").read_text() == "mine"


def test_commit_into_an_existing_folder_replaces_only_its_own_files(tmp_path):
    out, staging = tmp_path / "out", tmp_path / ".out.partial-x"
    out.mkdir()
    staging.mkdir()
    (out / "flexspline.step").write_text("old")
    (out / "report.json").write_text("from another command")
    (staging / "flexspline.step").write_text("new")
    staging_module.commit(staging, out)
    assert (out / "flexspline.step").read_text() == "new"
    assert (out / "report.json").read_text() == "from another command"
    assert not any(staging.iterdir())


def test_commit_renames_a_new_folder_into_place(tmp_path):
    staging = tmp_path / ".out.partial-x"
    staging.mkdir()
    (staging / "flexspline.stl").write_text("mesh")
    staging_module.commit(staging, tmp_path / "out")
    assert tree(tmp_path) == ["out", "out/flexspline.stl"]
