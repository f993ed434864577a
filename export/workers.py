"""A worker process beside the CAD kernel, for the jobs of a build that need no CAD kernel.

OCCT is not thread-safe and holds the GIL, so the second core is used by a second process
with one thread, started by ``spawn`` (a fresh interpreter: nothing of the CAD kernel's state
is copied into it), through the standard ``concurrent.futures`` interface. Its jobs are plain
functions of picklable inputs (:mod:`strainwave.export.build_jobs`); they write their files
into the build's staging folder and return figures, never CAD shapes.

The worker ignores SIGINT: the build process handles Ctrl-C and stops the worker before it
removes its staging folder. A watch thread in the worker ends it at once when the build asks
(an error or an interrupt in the build) or when the build process is gone (SIGKILL: nothing
else would stop it writing into a staging folder that the next run removes).
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from typing import Iterator

__all__ = ["worker_pool"]

#: How often the worker's watch thread looks (s).
_WATCH_SECONDS = 0.05


def _watch(parent: int, stop) -> None:
    while os.getppid() == parent and not stop.is_set():
        time.sleep(_WATCH_SECONDS)
    os._exit(1)          # the build is over or gone: stop at once, write nothing more


def _start_worker(parent: int, stop) -> None:
    """Initializer of the worker process."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch, args=(parent, stop), daemon=True).start()


@contextmanager
def worker_pool() -> Iterator[ProcessPoolExecutor]:
    """An executor with one worker process. Leaving the block normally waits for its jobs;
    an error or an interrupt in the block stops the worker at once (and waits until it is
    gone), so no job writes anything after the block."""
    context = multiprocessing.get_context("spawn")
    stop = context.Event()
    pool = ProcessPoolExecutor(max_workers=1, mp_context=context, initializer=_start_worker,
                               initargs=(os.getpid(), stop))
    try:
        yield pool
    except BaseException:
        stop.set()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
