"""``strainwave sweep``: many designs from one sweep file, on local processes or a Dask
cluster, into one folder.

DIR (default ``out/sweeps/<sweep file name>/``) gets ``results.csv`` (rewritten atomically
after every batch), ``results.parquet`` (at the end, when pyarrow is installed),
``sweep.html`` and one ``map-*.png`` per pair of axes, and with the ``build`` stage a folder
``designs/NNNNN/`` per design. A sweep file that cannot be used, an unusable DIR, a DIR that
already holds a sweep (without ``--resume``) and a scheduler that cannot be reached exit with
code 2 and one line, before anything is written. A completed sweep exits 0 whatever its rows
say (refused and failed designs are results); an interrupted one exits 130 and keeps the rows
done, for ``--resume``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..staging import target_problem
from .common import EXIT_OK, InputError, check_folder_option

NAME = "sweep"
HELP = "many designs from a sweep file: local processes or a Dask cluster, results.csv, maps"
DESCRIPTION = ("Run the stages of a sweep file (solve, analyze, check, build) for every design "
               "of its grid and sample, in parallel on local processes (--workers) or on a "
               "Dask cluster (--scheduler tcp://HOST:PORT), writing results.csv as the rows "
               "come, then sweep.html with a feasibility map and figure maps for each pair of "
               "axes.")

_FILES = {"results.csv": "one row per design: varied keys, status, reason, figures, seconds",
          "results.parquet": "the same table as Parquet",
          "sweep.html": "this page"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sweep", type=Path, metavar="SWEEP.toml", help="the sweep file")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="output folder (default: out/sweeps/<sweep file name>/)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="local worker processes (default: the core count)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run on the Dask cluster at tcp://HOST:PORT (needs the "
                             "'distributed' extra)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the sweep in DIR: skip the designs already done")


def _prepare(args: argparse.Namespace):
    """Everything that can refuse the run, before anything is written."""
    from ..sweep_eval import figure_columns
    from ..sweep_file import SweepFileError, load_sweep
    from ..sweep_maps import default_maps, map_problem
    from ..sweep_results import RESULTS_CSV, ResumeError, SweepResults

    try:
        plan = load_sweep(args.sweep)
    except SweepFileError as err:
        raise InputError(str(err)) from None
    figures = figure_columns(plan.stages)
    problem = map_problem(plan.maps, figures)
    if problem:
        raise InputError(f"sweep file {str(args.sweep)!r}: {problem}")
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers {args.workers}: must be a whole number >= 1")
    if args.workers is not None and args.scheduler is not None:
        raise InputError("--workers and --scheduler: give one of them (on a cluster its "
                         "workers run the designs)")
    out = args.out if args.out is not None else Path("out") / "sweeps" / plan.name
    check_folder_option("--out", out)
    problem = target_problem(out, "--out")
    if problem:
        raise InputError(problem)
    results = SweepResults(plan.varied_keys, figures)
    existing = out / RESULTS_CSV
    if existing.exists() and not args.resume:
        raise InputError(f"--out {str(out)!r}: already holds a sweep ({RESULTS_CSV}); add "
                         "--resume to continue it, or choose another folder")
    if existing.exists():
        try:
            results.resume(existing, plan.points)
        except (ResumeError, OSError, UnicodeDecodeError) as err:
            raise InputError(f"--resume: {err}") from None
    return plan, out, results, plan.maps or default_maps(figures)


def _remove_stale_temporaries(out: Path) -> None:
    """Temporary files of a killed run (atomic writes that never got renamed)."""
    for pattern in (".results.*", ".sweep.*", ".map-*"):
        for stale in out.glob(pattern):
            if stale.is_file() and stale.name != ".sweep.lock":
                stale.unlink()


def run(args: argparse.Namespace) -> int:
    from ..sweep_executors import SchedulerError, open_workers

    plan, out, results, maps = _prepare(args)
    try:
        with open_workers(args.workers, args.scheduler) as workers:
            return _sweep(plan, out, results, maps, workers)
    except SchedulerError as err:        # raised before the workers exist: nothing written
        raise InputError(str(err)) from None


def _sweep(plan, out: Path, results, maps: tuple[str, ...], workers) -> int:
    from ..staging import atomic_file
    from ..sweep_maps import write_maps
    from ..sweep_page import render_sweep_page
    from ..sweep_results import RESULTS_CSV, lock_folder
    from ..sweep_run import run_sweep

    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot write {str(out)!r}: {err.strerror or err}") from None
    lock = lock_folder(out)
    if lock is None:
        raise InputError(f"--out {str(out)!r}: another sweep is writing into it")
    with lock:
        _remove_stale_temporaries(out)
        if results.rows:
            print(f"strainwave sweep: resuming: {len(results.rows)} of {len(plan.points)} "
                  f"designs are done in {out / RESULTS_CSV}", file=sys.stderr)
        build_root = out / "designs" if "build" in plan.stages else None
        try:
            done = run_sweep(plan, results, out, workers, build_root=build_root)
        except KeyboardInterrupt:
            print(f"strainwave sweep: interrupted; {len(results.rows)} of {len(plan.points)} "
                  f"designs are in {out / RESULTS_CSV}: run again with --resume",
                  file=sys.stderr)
            raise
        results.write(out)
        written = [RESULTS_CSV]
        if results.write_parquet(out) is not None:
            written.append("results.parquet")
        rows = [results.rows[k] for k in sorted(results.rows)]
        images = write_maps(plan, rows, maps, out)
        counts = results.counts
        summary = [["designs", len(plan.points)], ["ok", counts["ok"]],
                   ["refused", counts["refused"]], ["failed", counts["failed"]],
                   ["evaluated by this run", done.evaluated],
                   ["taken from an earlier run", done.resumed],
                   ["wall time of this run (s)", round(done.seconds, 1)],
                   ["designs per second", round(done.rate, 2)], ["where", done.where]]
        files = [(name, _FILES[name]) for name in written]
        files += [(path.name, caption) for path, caption in images]
        if build_root is not None:
            files.append(("designs/", "one build folder per design (strainwave build)"))
        page = render_sweep_page(plan, rows, summary, images, files)
        with atomic_file(out / "sweep.html") as handle:
            handle.write(page.encode("utf-8"))
    names = written + ["sweep.html"] + [p.name for p, _ in images]
    print(f"sweep: {plan.name}: {len(plan.points)} designs, stages {', '.join(plan.stages)}")
    print(f"  {counts['ok']} ok, {counts['refused']} refused, {counts['failed']} failed")
    print(f"  evaluated {done.evaluated} designs in {done.seconds:.1f} s on {done.where}: "
          f"{done.rate:.2f} designs/s ({done.resumed} from an earlier run)")
    print(f"  wrote {', '.join(names)} into {out}/")
    return EXIT_OK
