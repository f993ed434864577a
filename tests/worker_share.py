"""A session fixture's result made once for all pytest-xdist workers of a run.

The default run is ``-n auto --dist loadfile``: each test file runs on one worker, and a
session fixture is made once per worker. The reference build (25 s of CPU), the interfering
assembly (13 s) and the FreeCAD GUI session (11 s) are used by files that land on both
workers, so each was made twice. :func:`made_once` makes the result on the first worker
that asks, under an exclusive lock (``fcntl.flock``) in the folder all workers of the run
share, and keeps it there pickled (the solids too: build123d shapes pickle as BREP, 7 MB and
0.1 s for both reference parts); a worker that asks later waits for the lock and reads it.
Without xdist the folder is the session's own base temporary folder.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import shutil
from pathlib import Path
from typing import Any, Callable

__all__ = ["made_once"]


def _run_root(tmp_path_factory) -> Path:
    """The folder of this run that every worker shares: the parent of a worker's base
    temporary folder (pytest-N, or --basetemp), the base folder itself without xdist."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


def made_once(tmp_path_factory, name: str, make: Callable[[Path], Any]) -> Any:
    """``make(folder)``, called once per run on an empty ``folder`` (``name`` under the run's
    shared root), its result pickled beside the folder for the other workers.

    A ``make`` that raises keeps nothing: the next worker that asks tries again (and fails
    its own tests the same way).
    """
    root = _run_root(tmp_path_factory)
    folder, record = root / name, root / f"{name}.pickle"
    with (root / f"{name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)     # released when the file closes (or the worker dies)
        if record.exists():
            return pickle.loads(record.read_bytes())
        shutil.rmtree(folder, ignore_errors=True)       # a failed attempt's leftovers
        folder.mkdir()
        result = make(folder)
        staged = root / f"{name}.pickle.tmp"
        staged.write_bytes(pickle.dumps(result))
        staged.replace(record)
        return result
