"""Where a sweep's tasks run: the stdlib ``concurrent.futures`` process pool on this machine
by default, or a Dask cluster through ``dask.distributed``'s ``Client.get_executor()`` (the
same Executor interface: the sweep loop does not know which it has).

Processes, one thread each: OCCT (the build stage) holds the GIL and is not thread-safe.
Local workers ignore SIGINT (the sweep's own process handles Ctrl-C and ends them) and die
with the sweep's process. Dask is
an optional extra (``pip install -e ".[distributed]"``); anything that starts a cluster
(``dask-scheduler`` / ``dask-worker``, dask-jobqueue, dask-kubernetes, dask-mpi) gives the
address that ``--scheduler`` takes, and the workers need strainwave installed.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import re
import signal
import socket
import sys
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Iterator

__all__ = ["SchedulerError", "Workers", "default_workers", "parse_scheduler",
           "open_workers", "INSTALL_HINT"]

INSTALL_HINT = ('pip install -e ".[distributed]" in the strainwave folder, or pip install '
                '"dask[distributed]"')
_PR_SET_PDEATHSIG = 1                 # linux/prctl.h
_ADDRESS = re.compile(r"^(?:tcp://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.\-_]+):"
                      r"(?P<port>[0-9]{1,5})$")


class SchedulerError(ValueError):
    """A scheduler address that cannot be used; one line for the user."""


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:           # not on Linux
        return os.cpu_count() or 1


def parse_scheduler(text: str) -> tuple[str, str, int]:
    """``tcp://HOST:PORT`` (or ``HOST:PORT``) -> (address, host, port)."""
    match = _ADDRESS.match(text.strip())
    port = int(match.group("port")) if match else 0
    if match is None or not 1 <= port <= 65535:
        raise SchedulerError(f"--scheduler {text!r}: must be tcp://HOST:PORT, e.g. "
                             "tcp://127.0.0.1:8786 (the address dask-scheduler prints)")
    host = match.group("host").strip("[]")
    return f"tcp://{match.group('host')}:{port}", host, port


def _probe(address: str, host: str, port: int, timeout: float) -> None:
    """Fail fast, before Dask's own retries, when nothing listens at the address."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise SchedulerError(f"--scheduler {address}: cannot reach a scheduler there "
                             f"({reason}); start one (dask-scheduler) or check the address"
                             ) from None


def _worker_start(sweep_pid: int) -> None:
    """In each local worker: Ctrl-C is the sweep's to handle; SIGTERM ends the worker; and
    on Linux the worker gets SIGTERM when the sweep's process dies, even by SIGKILL, so that
    no orphan keeps computing (or keeps the output folder's lock, which it inherited)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM))
        if os.getppid() != sweep_pid:     # the sweep died before prctl took effect
            os._exit(1)


class Workers:
    """An Executor and how many tasks it runs at once (``slots``); ``restart()`` replaces a
    local pool that a dying worker process broke."""

    def __init__(self, executor: Executor, slots: int, where: str, local: bool) -> None:
        self.executor = executor
        self.slots = slots
        self.where = where
        self.local = local

    def restart(self) -> None:
        if self.local:
            self.executor.shutdown(wait=False, cancel_futures=True)
            self.executor = _local_pool(self.slots)

    def stop_now(self) -> None:
        """End the work at once (an interrupted sweep): pending tasks are cancelled and the
        local worker processes terminated; what they were doing is lost."""
        if self.local:
            self.executor.shutdown(wait=False, cancel_futures=True)
            for child in multiprocessing.active_children():
                child.terminate()
        else:
            self.executor.shutdown(wait=False)      # Dask's executor cancels what is out


def _local_pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, initializer=_worker_start,
                               initargs=(os.getpid(),))


@contextmanager
def open_workers(workers: int | None, scheduler: str | None,
                 timeout: float = 10.0) -> Iterator[Workers]:
    """The local process pool (``workers`` processes, default: the core count) or the Dask
    cluster at ``scheduler``. Raises :class:`SchedulerError` for an address that is malformed
    or unreachable and when dask.distributed is not installed."""
    if scheduler is None:
        count = workers or default_workers()
        pool = Workers(_local_pool(count), count, f"{count} local worker processes", True)
        try:
            yield pool
        finally:
            pool.executor.shutdown(wait=True, cancel_futures=True)
        return
    address, host, port = parse_scheduler(scheduler)
    try:
        from distributed import Client
    except ImportError:
        raise SchedulerError(f"--scheduler {address}: needs dask.distributed, which is not "
                             f"installed: {INSTALL_HINT}") from None
    _probe(address, host, port, timeout)
    try:
        client = Client(address, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError) as err:
        raise SchedulerError(f"--scheduler {address}: cannot connect ({err})") from None
    try:
        threads = sum(client.nthreads().values())
        executor = client.get_executor(pure=False)
        cluster = Workers(executor, max(threads, 1),
                          f"the Dask cluster at {address} ({threads} worker threads)", False)
        yield cluster
    finally:
        client.close()
