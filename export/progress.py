"""Progress on stderr for the long commands: one line per stage with the elapsed time of the
run, a bar for stages that report steps, and the stage's own time when it ends.

On a terminal the bar redraws in place; into a file or a pipe (CI logs, tests) it prints at
most ten updates per stage so the log stays readable. Stages run by a worker process beside
the main one (:mod:`strainwave.export.workers`) are timed there (:class:`StageTimes`) and
shown, one line each, when the main process collects their job.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from typing import Callable, Iterator, TextIO

__all__ = ["Progress", "StageTimes", "PARALLEL"]

#: How the stages a worker process ran are marked (on stderr and in build.log).
PARALLEL = "in parallel: "

_BAR = 28


class Progress:
    """Stages of one run (``with progress.stage("..."):``) and their times in seconds."""

    def __init__(self, prefix: str, stream: TextIO | None = None) -> None:
        self.prefix = prefix
        self.stream = stream if stream is not None else sys.stderr
        self.started = time.perf_counter()
        self.stages: list[tuple[str, float]] = []
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._text = ""
        self._shown = -1

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.started

    def _head(self) -> str:
        return f"{self.prefix} [{self.elapsed:5.1f} s] {self._text}"

    @contextmanager
    def stage(self, text: str) -> Iterator[Callable[[int, int], None]]:
        """Announce a stage; yields ``bar(done, total)`` for stages that can count steps."""
        self._text, self._shown = text, -1
        print(self._head() + " ...", end="", file=self.stream, flush=True)
        begun = time.perf_counter()
        try:
            yield self._bar
        finally:
            seconds = time.perf_counter() - begun
            self.stages.append((text, seconds))
            print(f" {seconds:.1f} s", file=self.stream, flush=True)

    def _bar(self, done: int, total: int) -> None:
        tenth = 10 * done // max(total, 1)
        if not self._tty and tenth == self._shown:
            return
        self._shown = tenth
        filled = _BAR * done // max(total, 1)
        bar = f"[{'#' * filled}{'.' * (_BAR - filled)}] {done}/{total}"
        if self._tty:
            print(f"\r{self._head()} {bar}", end="", file=self.stream, flush=True)
        else:
            print(f"\n{self._head()} {bar}", end="", file=self.stream, flush=True)

    def ran_elsewhere(self, stages: list[tuple[str, float]]) -> None:
        """Show and record stages another process ran (text, seconds), marked PARALLEL."""
        for text, seconds in stages:
            print(f"{self.prefix} [{self.elapsed:5.1f} s] {PARALLEL}{text} ... {seconds:.1f} s",
                  file=self.stream, flush=True)
            self.stages.append((PARALLEL + text, seconds))


class StageTimes:
    """The stages a worker job runs and their times (s), for :meth:`Progress.ran_elsewhere`."""

    def __init__(self) -> None:
        self.stages: list[tuple[str, float]] = []

    @contextmanager
    def stage(self, text: str) -> Iterator[None]:
        begun = time.perf_counter()
        try:
            yield
        finally:
            self.stages.append((text, time.perf_counter() - begun))
