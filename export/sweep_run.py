"""The sweep loop: designs in batches to the workers, rows into ``results.csv`` as they come,
a progress bar on stderr.

Batches: one design per task at first, then as many as take about half a second (from the
designs done so far; at most 64), or the sweep file's ``batch``; never so many that a worker
would wait idle. At most two tasks per worker slot are out at a time, so a killed sweep loses
only those (``--resume`` runs them again) and the rows come back in a steady stream.

A worker process that dies (a crash in a native library) takes its task with it; the designs
of the tasks it took down are run again, alone and one at a time, and a design that kills a
worker on its own becomes a ``failed`` row. A local pool broken that way is replaced; the
sweep goes on.
"""

from __future__ import annotations

import math
import sys
import time
from collections import deque
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, TextIO

from .sweep_eval import design_figures, evaluate_batch
from .sweep_executors import Workers
from .sweep_file import SweepPlan
from .sweep_results import SweepResults

__all__ = ["SweepProgress", "SweepRun", "run_sweep", "TARGET_BATCH_SECONDS"]

#: The work one task should hold once the speed of a design is known (s).
TARGET_BATCH_SECONDS = 0.5
_MAX_BATCH = 64
_BAR = 24


class SweepProgress:
    """One line on stderr: the bar, done / total, refused, failed, designs/s, time left.

    On a terminal it redraws in place; into a file or pipe it prints a line at each tenth of
    the sweep and at most every 10 s otherwise.
    """

    def __init__(self, total: int, done_before: int, stream: TextIO | None = None) -> None:
        self.total = total
        self.done_before = done_before
        self.stream = stream if stream is not None else sys.stderr
        self.started = time.perf_counter()
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._shown_tenth = -1
        self._shown_at = 0.0
        self._shown_done = -1

    def line(self, done: int, refused: int, failed: int) -> str:
        elapsed = time.perf_counter() - self.started
        now = done - self.done_before
        rate = now / elapsed if elapsed > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else math.inf
        filled = _BAR * done // max(self.total, 1)
        eta = ("0 s left" if done >= self.total else f"{left:.0f} s left"
               if math.isfinite(left) else "time left unknown")
        return (f"strainwave sweep [{'#' * filled}{'.' * (_BAR - filled)}] {done}/{self.total} "
                f"done, {refused} refused, {failed} failed, {rate:.2f} designs/s, {eta}")

    def update(self, done: int, refused: int, failed: int, final: bool = False) -> None:
        tenth = 10 * done // max(self.total, 1)
        now = time.perf_counter()
        if final and done == self._shown_done:
            if self._tty:
                print(file=self.stream, flush=True)
            return
        if not self._tty and not final and tenth == self._shown_tenth \
                and now - self._shown_at < 10.0:
            return
        self._shown_tenth, self._shown_at, self._shown_done = tenth, now, done
        text = self.line(done, refused, failed)
        if self._tty:
            print(f"\r{text}", end="\n" if final else "", file=self.stream, flush=True)
        else:
            print(text, file=self.stream, flush=True)


@dataclass
class SweepRun:
    """What a run did: rows evaluated now, rows taken from an earlier run, wall time (s)."""

    evaluated: int
    resumed: int
    seconds: float
    where: str

    @property
    def rate(self) -> float:
        return self.evaluated / self.seconds if self.seconds > 0 else 0.0


def _batch_size(plan: SweepPlan, spent: float, count: int, left: int, slots: int) -> int:
    if plan.batch is not None:
        return plan.batch
    if count == 0:
        return 1
    size = round(TARGET_BATCH_SECONDS / max(spent / count, 1e-6))
    return max(1, min(size, _MAX_BATCH, math.ceil(left / slots)))


def _died(tasks: list, err: BaseException) -> list[dict[str, Any]]:
    """Failed rows for tasks whose worker, not their evaluation, failed."""
    what = ("the worker process died while evaluating it" if isinstance(err, BrokenProcessPool)
            else "its task failed outside the evaluation")
    reason = f"{what} ({type(err).__name__}: {err})"
    return [{"design": index, "status": "failed", "reason": " ".join(reason.split()),
             "seconds": None} for index, _ in tasks]


def run_sweep(plan: SweepPlan, results: SweepResults, out: Path, workers: Workers,
              stream: TextIO | None = None, build_root: Path | None = None,
              figures: Callable = design_figures) -> SweepRun:
    """Evaluate every design of ``plan`` that ``results`` does not hold yet, on ``workers``,
    writing ``results.csv`` into ``out`` after every batch. ``figures`` (a module-level
    function, so that it pickles) is :func:`~strainwave.export.sweep_eval.design_figures`
    unless a test needs another."""
    started = time.perf_counter()
    resumed = len(results.rows)
    queue: deque[tuple[list, bool]] = deque()
    todo = [(i + 1, point) for i, point in enumerate(plan.points) if i + 1 not in results.rows]
    pending_designs = deque(todo)
    progress = SweepProgress(len(plan.points), resumed, stream)
    counts = results.counts
    progress.update(len(results.rows), counts["refused"], counts["failed"])
    root = str(build_root) if build_root is not None else None
    out_now: dict[Any, tuple[list, bool]] = {}
    spent, measured = 0.0, 0
    try:
        while pending_designs or queue or out_now:
            while (queue or pending_designs) and len(out_now) < 2 * workers.slots:
                if queue:
                    if out_now:
                        break         # designs under suspicion run alone, one at a time
                    tasks, suspect = queue.popleft()
                else:
                    size = _batch_size(plan, spent, measured, len(pending_designs),
                                       workers.slots)
                    tasks = [pending_designs.popleft()
                             for _ in range(min(size, len(pending_designs)))]
                    suspect = False
                try:
                    future = workers.executor.submit(evaluate_batch, tasks, plan.base,
                                                     plan.stages, root, figures)
                except BrokenProcessPool:
                    # A worker died after the last wait: these tasks never ran, so they go
                    # back where they came from; the failures of the batches out on the
                    # pool arrive with the next wait and single out the design to blame.
                    if suspect:
                        queue.appendleft((tasks, suspect))
                    else:
                        pending_designs.extendleft(reversed(tasks))
                    if not out_now:
                        workers.restart()
                    break
                out_now[future] = (tasks, suspect)
            finished, _ = wait(list(out_now), timeout=1.0, return_when=FIRST_COMPLETED)
            broken = False
            for future in finished:
                tasks, suspect = out_now.pop(future)
                try:
                    rows = future.result()
                except Exception as err:  # noqa: BLE001 - the worker, not the design, failed
                    broken |= isinstance(err, BrokenProcessPool)
                    if suspect or len(tasks) == 1 and not broken:
                        rows = _died(tasks, err)
                    else:
                        queue.extend(([task], True) for task in tasks)
                        continue
                results.add(rows)
                timed = [r["seconds"] for r in rows if r.get("seconds") is not None]
                spent, measured = spent + sum(timed), measured + len(timed)
            if broken:
                # Every task out on a broken pool is lost with it: run them again, alone.
                for tasks, suspect in out_now.values():
                    queue.extend(([task], True) for task in tasks)
                out_now.clear()
                workers.restart()
            if finished:
                results.write(out)
                counts = results.counts
                progress.update(len(results.rows), counts["refused"], counts["failed"])
    except BaseException:
        workers.stop_now()
        raise
    counts = results.counts
    progress.update(len(results.rows), counts["refused"], counts["failed"], final=True)
    return SweepRun(evaluated=len(todo), resumed=resumed,
                    seconds=time.perf_counter() - started, where=workers.where)
