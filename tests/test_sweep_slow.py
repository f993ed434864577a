"""The sweep's long cases (``-m slow``; CI runs them with the optional extras installed):
the same results.csv on a real Dask cluster (``dask.distributed.LocalCluster``: a scheduler
and two worker processes on 127.0.0.1, started here), a sweep killed with SIGKILL halfway and
resumed, and results.parquet.

Without dask.distributed or pyarrow these skip, except in CI (CI=true), where .ci/run installs
the ``distributed`` and ``parquet`` extras before the slow selection and a missing one is a
failure.
"""

from __future__ import annotations

import csv
import io
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
from cli_runner import run_cli
from sweep_helpers import GRID, sweep_into, without_seconds

pytestmark = pytest.mark.slow


def _needs(module: str, extra: str):
    try:
        return __import__(module)
    except ImportError:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{module} is missing in CI: .ci/run must install the '{extra}' extra")
        pytest.skip(f"{module} is not installed (pip install -e \".[{extra}]\")")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The grid of tests/sweep_helpers.py with one local worker."""
    path, out, _ = sweep_into(tmp_path_factory.mktemp("grid"), GRID, "--workers", "1")
    return path, out


def test_dask_cluster_gives_the_same_results(reference, tmp_path):
    _needs("distributed", "distributed")
    from distributed import LocalCluster

    sweep_file, one = reference
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        done = run_cli("sweep", sweep_file, "--out", tmp_path / "dask", "--scheduler", address)
    assert done.returncode == 0, done.stderr
    assert f"on the Dask cluster at {address} (2 worker threads)" in done.stdout
    assert without_seconds((tmp_path / "dask" / "results.csv").read_text()) == \
        without_seconds((one / "results.csv").read_text())


KILLED = """
stages = ["solve"]
batch = 1
[grid]
"wave_generator.deformation_coefficient" = [0.95, 0.975, 1.0, 1.025, 1.05, 1.075]
"gear.flexspline_teeth" = [150, 156, 160, 170, 180]
[tie]
"gear.circular_spline_teeth" = "gear.flexspline_teeth + 2"
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie (exited, not reaped by its adopter yet) is gone for our purpose.
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split(")")[-1].split()[0] != "Z"


def _rows(path: Path) -> list[dict[str, str]]:
    try:
        return list(csv.DictReader(io.StringIO(path.read_text())))
    except FileNotFoundError:
        return []


@contextmanager
def _running_sweep(tmp_path: Path, rows: int, *args: str):
    """The KILLED sweep as a process of its own (with ``args``), once ``rows`` rows are in
    its results.csv: yields (process, its worker pids, out folder); whatever is left of its
    process group is killed at the end."""
    sweep_file = tmp_path / "killed.toml"
    sweep_file.write_text(KILLED, encoding="utf-8")
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "strainwave.export.cli", "sweep",
                                str(sweep_file), "--out", str(out), *args],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    children = Path(f"/proc/{process.pid}/task/{process.pid}/children")
    try:
        deadline = time.monotonic() + 120
        while len(_rows(out / "results.csv")) < rows and process.poll() is None:
            assert time.monotonic() < deadline, "the sweep wrote no rows in 120 s"
            time.sleep(0.05)
        yield process, [int(pid) for pid in children.read_text().split()], out
    finally:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.communicate(timeout=60)


def test_killed_sweep_resumes_with_every_design_once(tmp_path):
    with _running_sweep(tmp_path, 8, "--workers", "1") as (process, workers, out):
        os.kill(process.pid, signal.SIGKILL)          # the sweep's process only, as kill -9
        process.wait(timeout=60)
        assert process.returncode == -signal.SIGKILL
        # Its worker dies with it (no orphan computing on, or holding the folder's lock).
        assert workers
        deadline = time.monotonic() + 10
        while any(_alive(pid) for pid in workers):
            assert time.monotonic() < deadline, f"worker processes {workers} outlived the sweep"
            time.sleep(0.05)
    sweep_file = tmp_path / "killed.toml"
    before = _rows(out / "results.csv")
    assert 8 <= len(before) < 30, "killed halfway"
    done = run_cli("sweep", sweep_file, "--out", out, "--workers", "2", "--resume")
    assert done.returncode == 0, done.stderr
    assert f"resuming: {len(before)} of 30 designs are done" in done.stderr
    assert f"evaluated {30 - len(before)} designs" in done.stdout
    after = _rows(out / "results.csv")
    assert [int(r["design"]) for r in after] == list(range(1, 31))     # each once, in order
    by_number = {r["design"]: r for r in after}
    assert all(by_number[r["design"]] == r for r in before)   # kept as they were, seconds too
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")
                and p.name != ".sweep.lock"]
    # The same rows as a sweep that was never interrupted.
    fresh = run_cli("sweep", sweep_file, "--out", tmp_path / "fresh", "--workers", "2")
    assert fresh.returncode == 0
    assert without_seconds((out / "results.csv").read_text()) == \
        without_seconds((tmp_path / "fresh" / "results.csv").read_text())
    statuses = {r["status"] for r in after}
    assert statuses == {"ok", "refused"}


def test_parquet_holds_the_csv_rows(reference):
    _needs("pyarrow", "parquet")
    import pyarrow.parquet as pq

    _, one = reference
    table = pq.read_table(one / "results.parquet").to_pylist()
    rows = list(csv.DictReader(io.StringIO((one / "results.csv").read_text())))
    assert [r["design"] for r in table] == [int(r["design"]) for r in rows]
    assert list(table[0]) == list(rows[0])
    for got, want in zip(table, rows):
        assert got["status"] == want["status"] and got["reason"] == want["reason"]
        if want["status"] == "ok":
            assert got["exact_backlash_min_um"] == pytest.approx(
                float(want["exact_backlash_min_um"]), rel=1e-9)
            assert got["teeth_in_mesh"] == int(want["teeth_in_mesh"])
        assert got["gear.module"] == float(want["gear.module"])


def test_build_stage_writes_each_design_folder(tmp_path):
    """Two designs built by two workers: the reference gear (36 WG angles in its check) and
    one the solver refuses; the rows carry figures and the folder, never a CAD shape."""
    text = """
stages = ["build"]
[fixed]
"check.angles" = 36
[grid]
"wave_generator.deformation_coefficient" = [1.0, 0.95]
"""
    _, out, done = sweep_into(tmp_path, text, "--workers", "2")
    rows = _rows(out / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "refused"]
    ok, refused = rows
    assert ok["folder"] == "designs/00001" and refused["folder"] == ""
    assert ok["interference"] == "False" and float(ok["min_clearance_um"]) < 0.5
    assert int(ok["teeth_in_mesh"]) == 21
    folder = out / "designs" / "00001"
    assert {"report.json", "report.html", "flexspline.step", "circular_spline.stl",
            "interference.csv"} <= {p.name for p in folder.iterdir()}
    assert not (out / "designs" / "00002").exists()
    assert "not dual conjugate" in refused["reason"]
    assert "designs/" in (out / "sweep.html").read_text()


def test_interrupted_sweep_exits_130_and_keeps_its_rows(tmp_path):
    """SIGTERM (a CI timeout; Ctrl-C alike) ends the sweep and its workers; the rows done stay
    in results.csv for --resume."""
    with _running_sweep(tmp_path, 4, "--workers", "2") as (process, workers, out):
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    kept = _rows(out / "results.csv")
    assert 4 <= len(kept) < 30
    assert f"interrupted; {len(kept)} of 30 designs are in" in stderr
    assert "run again with --resume" in stderr and "Traceback" not in stderr
    assert workers and not any(_alive(pid) for pid in workers)
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")
                and p.name != ".sweep.lock"]


def test_interrupted_dask_sweep_exits_130(tmp_path):
    _needs("distributed", "distributed")
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        with _running_sweep(tmp_path, 4, "--scheduler", cluster.scheduler_address) \
                as (process, _, out):
            process.send_signal(signal.SIGTERM)
            _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "run again with --resume" in stderr and "Traceback" not in stderr
    assert 4 <= len(_rows(out / "results.csv")) < 30


def test_a_dask_worker_that_dies_fails_its_design_only(tmp_path):
    _needs("distributed", "distributed")
    from distributed import LocalCluster
    from test_sweep_run import dying

    from strainwave.export.sweep_eval import figure_columns
    from strainwave.export.sweep_executors import open_workers
    from strainwave.export.sweep_file import load_sweep
    from strainwave.export.sweep_results import SweepResults
    from strainwave.export.sweep_run import run_sweep

    (tmp_path / "grid.toml").write_text(GRID.replace('["solve", "analyze"]', '["solve"]'))
    plan = load_sweep(tmp_path / "grid.toml")
    results = SweepResults(plan.varied_keys, figure_columns(plan.stages))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        with open_workers(None, cluster.scheduler_address) as workers:
            run_sweep(plan, results, tmp_path, workers, stream=io.StringIO(), figures=dying)
    failed = [r for r in results.rows.values() if r["status"] == "failed"]
    assert [r["design"] for r in failed] == [3]
    assert "its task failed outside the evaluation (KilledWorker" in failed[0]["reason"]
    assert [r["status"] for r in results.rows.values()].count("ok") == 3


def test_build_stage_on_dask_needs_non_daemonic_workers(tmp_path):
    """A build starts a helper process: on Dask workers started with
    distributed.worker.daemon = False it runs; on daemonic ones (Dask's default) the row
    fails and says what to set."""
    dask = _needs("dask", "distributed")
    from distributed import LocalCluster

    text = '''
stages = ["build"]
[fixed]
"check.angles" = 36
[grid]
"wave_generator.deformation_coefficient" = [1.0]
'''
    rows = {}
    for daemon in (False, True):
        with dask.config.set({"distributed.worker.daemon": daemon}):
            with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                              host="127.0.0.1", dashboard_address=None) as cluster:
                folder = tmp_path / f"daemon-{daemon}"
                folder.mkdir()
                _, out, _ = sweep_into(folder, text, "--scheduler", cluster.scheduler_address)
        rows[daemon] = _rows(out / "results.csv")[0]
    assert rows[False]["status"] == "ok" and rows[False]["folder"] == "designs/00001", \
        rows[False]["reason"]
    assert rows[True]["status"] == "failed"
    assert "DASK_DISTRIBUTED__WORKER__DAEMON=False" in rows[True]["reason"]
