"""``strainwave sweep`` on local processes: the same results.csv (but for the seconds) with 1
and 2 workers, refusals and failures as rows, a worker that dies, resuming, the progress bar.
The grid is tests/sweep_helpers.py's: 12 designs, 3 ok, 9 refused for three reasons.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import pytest
from cli_runner import run_cli
from sweep_helpers import GRID, sweep_into, without_seconds

from strainwave.export.sweep_eval import design_figures, figure_columns
from strainwave.export.sweep_executors import open_workers
from strainwave.export.sweep_file import load_sweep
from strainwave.export.sweep_results import SweepResults
from strainwave.export.sweep_run import run_sweep

@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    path, out, done = sweep_into(tmp_path_factory.mktemp("grid"), GRID, "--workers", "1")
    return out, done, path


@pytest.fixture(scope="module")
def sweep_file(one_worker) -> Path:
    return one_worker[2]


def test_one_worker_rows(one_worker):
    out, done, _ = one_worker
    rows = list(csv.DictReader(io.StringIO((out / "results.csv").read_text())))
    assert [int(r["design"]) for r in rows] == list(range(1, 13))
    assert [r["status"] for r in rows].count("ok") == 3
    refused = [r for r in rows if r["status"] == "refused"]
    assert len(refused) == 9
    odd = [r for r in refused if r["gear.circular_spline_teeth"] == "163"]
    assert len(odd) == 6 and all("z2 - z1 = 3 must be a positive even number" in r["reason"]
                                 for r in odd)
    solver = [r for r in refused if r["wave_generator.deformation_coefficient"] == "0.95"
              and r["gear.circular_spline_teeth"] == "162"]
    assert len(solver) == 2 and all("not dual conjugate" in r["reason"] for r in solver)
    (fit,) = [r for r in refused if r["wave_generator.deformation_coefficient"] == "1.01"
              and r["gear.circular_spline_teeth"] == "162"]
    assert fit["gear.module"] == "0.3175" and "the CS flank cannot be fitted" in fit["reason"]
    for r in rows:
        if r["status"] == "ok":
            assert r["reason"] == ""
            assert int(r["teeth_in_mesh"]) > 10
            assert float(r["exact_backlash_min_um"]) < float(r["exact_backlash_max_um"])
            assert float(r["exact_ced2_span_deg"]) > float(r["exact_ced1_span_deg"]) > 0
        elif r is fit:         # solved, then refused by the fit: the spans are known
            assert float(r["exact_ced1_span_deg"]) > 0 and r["teeth_in_mesh"] == ""
        else:
            assert all(r[f] == "" for f in figure_columns(("solve", "analyze")))
    assert list(rows[0]) == (["design", "gear.module", "wave_generator.deformation_coefficient",
                              "gear.flexspline_teeth", "gear.circular_spline_teeth", "status",
                              "reason"] + list(figure_columns(("solve", "analyze")))
                             + ["seconds"])
    # The summary, the progress bar, the files.
    assert "3 ok, 9 refused, 0 failed" in done.stdout
    assert "12/12 done, 9 refused, 0 failed" in done.stderr
    assert "designs/s" in done.stderr and "s left" in done.stderr
    assert {"results.csv", "sweep.html", "map-1-2.png", "map-1-3.png",
            "map-2-3.png"} <= {p.name for p in out.iterdir()}
    assert not [p for p in out.iterdir() if p.name.startswith(".") and p.name != ".sweep.lock"]


def test_two_workers_give_the_same_results(one_worker, sweep_file, tmp_path):
    out = tmp_path / "two"
    done = run_cli("sweep", sweep_file, "--out", out, "--workers", "2")
    assert done.returncode == 0, done.stderr
    assert "on 2 local worker processes" in done.stdout
    first = without_seconds((one_worker[0] / "results.csv").read_text())
    assert without_seconds((out / "results.csv").read_text()) == first
    # Negative control: the comparison sees a changed figure.
    changed = (out / "results.csv").read_text().replace(first[3][8], first[3][8] + "1", 1)
    assert without_seconds(changed) != first


def test_resume_runs_only_what_is_missing(one_worker, sweep_file, tmp_path):
    out = tmp_path / "resumed"
    out.mkdir()
    lines = (one_worker[0] / "results.csv").read_text().splitlines(keepends=True)
    kept = lines[:1] + lines[1:4] + lines[9:11]               # designs 1-3 and 9-10
    (out / "results.csv").write_text("".join(kept))
    done = run_cli("sweep", sweep_file, "--out", out, "--workers", "2", "--resume")
    assert done.returncode == 0, done.stderr
    assert "resuming: 5 of 12 designs are done" in done.stderr
    assert "evaluated 7 designs" in done.stdout and "(5 from an earlier run)" in done.stdout
    text = (out / "results.csv").read_text()
    assert without_seconds(text) == without_seconds((one_worker[0] / "results.csv").read_text())
    # The rows taken over keep their own seconds: they were not evaluated again.
    assert [text.splitlines()[i] for i in (1, 2, 3, 9, 10)] == [l.rstrip("\n") for l in kept[1:]]


def test_all_refused_is_a_completed_sweep(tmp_path):
    path = tmp_path / "odd.toml"
    path.write_text('[grid]\n"gear.circular_spline_teeth" = [163, 165]\n')
    done = run_cli("sweep", path, "--out", tmp_path / "out", "--workers", "1")
    assert done.returncode == 0, done.stderr
    assert "0 ok, 2 refused, 0 failed" in done.stdout


def exploding(design, stages, folder, found):
    """Figures that raise for one design (module 0.3 mm, coefficient 1.0, z2 = 162)."""
    if design.gear.module == 0.3 and design.gear.wave_generator.deformation_coefficient == 1.0:
        raise ZeroDivisionError("a bug inside the evaluation")
    return design_figures(design, stages, folder, found)


def dying(design, stages, folder, found):
    """Figures whose worker process dies for one design (a crash in a native library)."""
    if design.gear.module == 0.3 and design.gear.wave_generator.deformation_coefficient == 1.0:
        os._exit(3)
    return design_figures(design, stages, folder, found)


def _library_sweep(sweep_file, out: Path, figures, workers: int = 2):
    plan = load_sweep(sweep_file)
    plan = plan.__class__(**{**plan.__dict__, "stages": ("solve",)})       # quicker
    results = SweepResults(plan.varied_keys, figure_columns(plan.stages))
    out.mkdir()
    with open_workers(workers, None) as pool:
        run_sweep(plan, results, out, pool, stream=io.StringIO(), figures=figures)
    return {number: row for number, row in results.rows.items()}


def test_a_design_that_raises_in_a_worker_is_a_failed_row(sweep_file, tmp_path):
    rows = _library_sweep(sweep_file, tmp_path / "out", exploding)
    failed = [r for r in rows.values() if r["status"] == "failed"]
    assert [r["design"] for r in failed] == [3]
    assert failed[0]["reason"] == "ZeroDivisionError: a bug inside the evaluation"
    assert [r["status"] for r in rows.values()].count("ok") == 3      # solve only: 1.01 is ok
    assert len(rows) == 12


def test_a_worker_that_dies_fails_its_design_only(sweep_file, tmp_path):
    rows = _library_sweep(sweep_file, tmp_path / "out", dying)
    failed = [r for r in rows.values() if r["status"] == "failed"]
    assert [r["design"] for r in failed] == [3]
    assert failed[0]["reason"].startswith("the worker process died while evaluating it")
    assert [r["status"] for r in rows.values()].count("ok") == 3
    text = (tmp_path / "out" / "results.csv").read_text()
    assert len(text.splitlines()) == 13


class _BreakingExecutor:
    """An in-process stand-in for a process pool in which design 3's worker dies: its future
    fails with BrokenProcessPool and every later submit raises it at once, as a real pool
    does when the death is noticed between two submits (the race a 2-core CI run hit)."""

    def __init__(self):
        self.broken = False

    def submit(self, fn, tasks, *args):
        from concurrent.futures import Future
        from concurrent.futures.process import BrokenProcessPool
        if self.broken:
            raise BrokenProcessPool("a child process terminated abruptly")
        future = Future()
        if any(index == 3 for index, _ in tasks):
            self.broken = True
            future.set_exception(BrokenProcessPool("a child process terminated abruptly"))
        else:
            future.set_result(fn(tasks, *args))
        return future


class _BreakingWorkers:
    slots, where, local = 2, "test", True

    def __init__(self):
        self.executor, self.restarts = _BreakingExecutor(), 0

    def restart(self):
        self.executor, self.restarts = _BreakingExecutor(), self.restarts + 1

    def stop_now(self):
        pass


def test_a_pool_found_broken_at_submit_requeues_and_blames_one_design(sweep_file, tmp_path):
    plan = load_sweep(sweep_file)
    plan = plan.__class__(**{**plan.__dict__, "stages": ("solve",), "batch": 2})
    results = SweepResults(plan.varied_keys, figure_columns(plan.stages))
    out = tmp_path / "out"
    out.mkdir()
    workers = _BreakingWorkers()
    run_sweep(plan, results, out, workers, stream=io.StringIO())
    rows = results.rows
    assert sorted(rows) == list(range(1, 13))
    assert [n for n, r in rows.items() if r["status"] == "failed"] == [3]
    assert rows[3]["reason"].startswith("the worker process died while evaluating it")
    assert [r["status"] for r in rows.values()].count("ok") == 3
    assert workers.restarts >= 1
