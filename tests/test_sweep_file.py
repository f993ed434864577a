"""Sweep files: what a valid file plans, and every bad file refused through the command line
with exit code 2, one line that names what was wrong, and nothing written."""

from __future__ import annotations

import socket
from pathlib import Path
from typing import NamedTuple

import pytest
from cli_runner import run_cli

from strainwave.export.sweep_file import SweepFileError, load_sweep


def _write(folder: Path, text: str, name: str = "s.toml") -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def test_grid_tables_ties_and_fixed(tmp_path):
    path = _write(tmp_path, """
stages = ["analyze"]
[fixed]
"solver.profile_samples" = 300
[grid]
"wave_generator.deformation_coefficient" = [0.95, 1.0]
teeth = [{"gear.flexspline_teeth" = 160, "gear.circular_spline_teeth" = 162},
         {gear.flexspline_teeth = 200, gear.circular_spline_teeth = 202}]
[grid.tooth]
pressure_angle_deg = [11.0, 12.0, 13.0]
[tie]
"tooth.addendum" = "0.6 * gear.module"
""")
    plan = load_sweep(path)
    assert plan.stages == ("solve", "analyze")
    assert plan.base.solver.profile_samples == 300
    assert [a.label for a in plan.axes] == ["wave_generator.deformation_coefficient", "teeth",
                                            "tooth.pressure_angle_deg"]
    assert plan.axes[1].keys == ("gear.flexspline_teeth", "gear.circular_spline_teeth")
    assert plan.varied_keys == ("wave_generator.deformation_coefficient",
                                "gear.flexspline_teeth", "gear.circular_spline_teeth",
                                "tooth.pressure_angle_deg", "tooth.addendum")
    assert len(plan.points) == 2 * 2 * 3
    # Full factorial, the last axis fastest; the tie from the base's module (0.3175 mm).
    assert plan.points[0] == {"wave_generator.deformation_coefficient": 0.95,
                              "gear.flexspline_teeth": 160, "gear.circular_spline_teeth": 162,
                              "tooth.pressure_angle_deg": 11.0,
                              "tooth.addendum": pytest.approx(0.6 * 0.3175)}
    assert plan.points[3]["gear.flexspline_teeth"] == 200
    assert plan.steps[3] == (0, 1, 0)


def test_sample_is_seeded_and_crossed_with_the_grid(tmp_path):
    text = """
[grid]
"gear.module" = [0.25, 0.3175]
[sample]
n = 5
seed = 7
"tooth.pressure_angle_deg" = [10.0, 14.0]
"gear.flexspline_teeth" = [150, 170]
[tie]
"gear.circular_spline_teeth" = "gear.flexspline_teeth + 2"
"""
    plan = load_sweep(_write(tmp_path, text))
    again = load_sweep(_write(tmp_path, text.replace("seed = 7", "seed = 8"), "t.toml"))
    assert len(plan.points) == 10
    angles = [p["tooth.pressure_angle_deg"] for p in plan.points]
    assert all(10.0 <= a <= 14.0 for a in angles)
    assert angles[:5] == angles[5:]                   # the same points in every grid cell
    assert angles != [p["tooth.pressure_angle_deg"] for p in again.points]   # the seed counts
    assert load_sweep(_write(tmp_path, text, "u.toml")).points == plan.points
    for p in plan.points:
        assert isinstance(p["gear.flexspline_teeth"], int) and 150 <= p["gear.flexspline_teeth"] <= 170
        assert p["gear.circular_spline_teeth"] == p["gear.flexspline_teeth"] + 2
        assert isinstance(p["gear.circular_spline_teeth"], int)


def test_base_design_file_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "designs").mkdir()
    _write(tmp_path / "designs", "name = 'mine'\n[gear]\nmodule = 0.25\n", "mine.toml")
    plan = load_sweep(_write(tmp_path, 'base = "designs/mine.toml"\n[grid]\n'
                                       '"tooth.pressure_angle_deg" = [11.0]\n'))
    assert plan.base.name == "mine" and plan.base.gear.module == 0.25
    assert plan.base_label == "designs/mine.toml"


class Bad(NamedTuple):
    id: str
    toml: str
    named: str                  # the error line must say this
    args: tuple[str, ...] = ()


GRID = '[grid]\n"gear.module" = [0.3, 0.3175]\n'
BAD = [
    Bad("unknown-top-key", 'colour = "red"\n' + GRID, "colour = 'red': unknown key"),
    Bad("unknown-design-key", '[grid]\n"tooth.colour" = [1, 2]\n', "'tooth.colour': not a design key"),
    Bad("unknown-section-in-grid", '[grid]\n"paint.colour" = [1]\n', "'paint.colour': not a design key"),
    Bad("empty-grid", "[grid]\n", "[grid] is empty"),
    Bad("empty-list", '[grid]\n"gear.module" = []\n', "gear.module = []: must be a non-empty list"),
    Bad("not-a-list", '[grid]\n"gear.module" = 0.3\n', "gear.module = 0.3: must be a non-empty list"),
    Bad("string-for-a-number", '[grid]\n"gear.module" = [0.3, "0.31"]\n',
        "gear.module = '0.31': must be a finite number in mm"),
    Bad("float-for-a-count", '[grid]\n"gear.flexspline_teeth" = [160, 160.5]\n',
        "gear.flexspline_teeth = 160.5: must be a whole number"),
    Bad("bool-in-a-tied-table", '[grid]\nteeth = [{"gear.flexspline_teeth" = true}]\n',
        "gear.flexspline_teeth = True: must be a whole number"),
    Bad("tables-with-other-keys", '[grid]\nteeth = [{"gear.flexspline_teeth" = 160},'
        ' {"gear.module" = 0.3}]\n', "every table must set the same keys"),
    Bad("out-of-its-range", '[grid]\n"wave_generator.deformation_coefficient" = [1.0, -1.0]\n',
        "wave_generator.deformation_coefficient = -1"),
    Bad("not-one-of-the-choices", '[grid]\n"wave_generator.law" = ["ellipse", "sine"]\n',
        "wave_generator.law = 'sine'"),
    Bad("sample-bound-out-of-range", '[sample]\nn = 2\nseed = 1\n"gear.flexspline_teeth" = [10, 170]\n',
        "gear.flexspline_teeth = 10"),
    Bad("value-twice", '[grid]\n"gear.module" = [0.3, 0.3]\n', "a value appears twice"),
    Bad("nothing-to-sweep", 'stages = ["solve"]\n', "nothing to sweep"),
    Bad("seed-not-an-integer", '[sample]\nn = 4\nseed = 1.5\n"gear.module" = [0.25, 0.3]\n',
        "seed = 1.5: must be a whole number"),
    Bad("seed-a-string", '[sample]\nn = 4\nseed = "1"\n"gear.module" = [0.25, 0.3]\n',
        "seed = '1': must be a whole number"),
    Bad("no-seed", '[sample]\nn = 4\n"gear.module" = [0.25, 0.3]\n', "[sample] needs 'seed'"),
    Bad("n-zero", '[sample]\nn = 0\nseed = 1\n"gear.module" = [0.25, 0.3]\n',
        "n = 0: must be a whole number >= 1"),
    Bad("range-backwards", '[sample]\nn = 4\nseed = 1\n"gear.module" = [0.3, 0.25]\n',
        "gear.module = [0.3, 0.25]: must be two numbers [low, high], low < high"),
    Bad("range-of-a-choice", '[sample]\nn = 4\nseed = 1\n"wave_generator.law" = ["a", "b"]\n',
        "a choice is not a range"),
    Bad("count-range-of-floats", '[sample]\nn = 4\nseed = 1\n"gear.flexspline_teeth" = [150.0, 170]\n',
        "must be two whole numbers"),
    Bad("key-twice", GRID + '[sample]\nn = 2\nseed = 1\n"gear.module" = [0.25, 0.3]\n',
        "gear.module: set in more than one place"),
    Bad("tie-call", GRID + '[tie]\n"tooth.addendum" = "abs(gear.module)"\n',
        "'abs(gear.module)' is not allowed"),
    Bad("tie-bare-name", GRID + '[tie]\n"tooth.addendum" = "m * 0.6"\n',
        "'m' is not a design key"),
    Bad("tie-power", GRID + '[tie]\n"tooth.addendum" = "gear.module ** 2"\n',
        "the operator Pow"),
    Bad("tie-of-a-varied-key", GRID + '[tie]\n"gear.module" = "0.3"\n', "is also on an axis"),
    Bad("tie-not-a-string", GRID + '[tie]\n"tooth.addendum" = 0.2\n', "must be an expression"),
    Bad("unknown-stage", 'stages = ["solve", "render"]\n' + GRID, "stages = ['solve', 'render']"),
    Bad("missing-base", 'base = "nowhere.toml"\n' + GRID, "base = 'nowhere.toml': neither a preset"),
    Bad("fixed-out-of-range", '[fixed]\n"solver.profile_samples" = 3\n' + GRID,
        "[fixed]: solver.profile_samples = 3"),
    Bad("maps-unknown-figure", 'maps = ["teeth_in_mesh"]\n' + GRID,
        "maps: 'teeth_in_mesh' is not a figure these stages compute"),
    Bad("not-toml", "[grid\n", "is not valid TOML"),
    Bad("workers-zero", GRID, "--workers 0: must be a whole number >= 1", ("--workers", "0")),
    Bad("workers-and-scheduler", GRID, "--workers and --scheduler",
        ("--workers", "2", "--scheduler", "tcp://127.0.0.1:8786")),
    Bad("scheduler-not-an-address", GRID, "--scheduler 'http://x': must be tcp://HOST:PORT",
        ("--scheduler", "http://x")),
]


@pytest.mark.parametrize("case", BAD, ids=[c.id for c in BAD])
def test_bad_sweep_files_exit_2_and_write_nothing(tmp_path, case):
    path = _write(tmp_path, case.toml)
    before = sorted(tmp_path.rglob("*"))
    done = run_cli("sweep", path, "--out", tmp_path / "out" / "s", *case.args)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("strainwave: error: "), done.stderr
    assert case.named in lines[0], lines[0]
    assert sorted(tmp_path.rglob("*")) == before          # nothing written, no out/ folder
    assert done.stdout == ""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_exits_2_and_writes_nothing(tmp_path):
    path = _write(tmp_path, GRID)
    port = _free_port()                 # nothing listens there once the socket is closed
    done = run_cli("sweep", path, "--out", tmp_path / "out", "--scheduler",
                   f"tcp://127.0.0.1:{port}")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert (f"--scheduler tcp://127.0.0.1:{port}: " in done.stderr
            and ("cannot reach a scheduler there" in done.stderr
                 or "needs dask.distributed" in done.stderr)), done.stderr
    assert not (tmp_path / "out").exists()


def test_scheduler_without_dask_says_how_to_install(tmp_path, monkeypatch):
    """dask.distributed missing (blocked here, so the test holds where it is installed)."""
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)
    path = _write(tmp_path, GRID)
    done = run_cli("sweep", path, "--out", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert "needs dask.distributed, which is not installed" in done.stderr
    assert 'pip install -e ".[distributed]"' in done.stderr
    assert not (tmp_path / "out").exists()


def test_an_existing_sweep_needs_resume(tmp_path):
    path = _write(tmp_path, '[fixed]\n"solver.profile_samples" = 300\n'
                            '"solver.angle_grid_points" = 361\n' + GRID)
    out = tmp_path / "out"
    first = run_cli("sweep", path, "--out", out, "--workers", "1")
    assert first.returncode == 0, first.stderr
    table = (out / "results.csv").read_bytes()
    again = run_cli("sweep", path, "--out", out, "--workers", "1")
    assert again.returncode == 2
    assert "already holds a sweep (results.csv); add --resume" in again.stderr
    assert (out / "results.csv").read_bytes() == table
    # The sweep file changed under a resume: refused, the table untouched.
    path.write_text(path.read_text().replace("0.3175", "0.32"))
    changed = run_cli("sweep", path, "--out", out, "--resume")
    assert changed.returncode == 2
    assert "design 2 has gear.module = 0.3175, the sweep file now gives 0.32" in changed.stderr
    assert (out / "results.csv").read_bytes() == table


def test_load_sweep_raises_one_line(tmp_path):
    with pytest.raises(SweepFileError, match=r"^sweep file .* does not exist$"):
        load_sweep(tmp_path / "missing.toml")
