"""A session fixture's result made once for all pytest-xdist workers of a run.

The default run is ``-n auto --dist loadfile``: each test file runs on one worker, and a
session fixture is made once per worker. The reference build (25 s of CPU) and the FreeCAD
GUI session (11 s, with the interfering assembly it opens, 14 s more) are used by files that
land on both workers, so each was made twice. :func:`made_once` makes the result on the
first worker that asks, under an exclusive lock (``fcntl.flock``) in the folder all workers
of the run share, and keeps it there as JSON; a worker that asks later waits for the lock
and reads it. Without xdist the folder is the session's own base temporary folder.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from pathlib import Path
from typing import Any, Callable

__all__ = ["made_once"]


def _run_root(tmp_path_factory) -> Path:
    """The folder of this run that every worker shares: the parent of a worker's base
    temporary folder (pytest-N, or --basetemp), the base folder itself without xdist."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


def made_once(tmp_path_factory, name: str, make: Callable[[Path], Any]) -> tuple[Path, Any]:
    """``(folder, make(folder))``, with ``make`` called once per run on an empty ``folder``
    (``name`` under the run's shared root) and its JSON-serialisable result kept beside it.

    A ``make`` that raises keeps nothing: the next worker that asks tries again (and fails
    its own tests the same way).
    """
    root = _run_root(tmp_path_factory)
    folder, record = root / name, root / f"{name}.json"
    with (root / f"{name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)     # released when the file closes (or the worker dies)
        if record.exists():
            return folder, json.loads(record.read_text(encoding="utf-8"))
        shutil.rmtree(folder, ignore_errors=True)       # a failed attempt's leftovers
        folder.mkdir()
        result = make(folder)
        staged = root / f"{name}.json.tmp"
        staged.write_text(json.dumps(result), encoding="utf-8")
        staged.replace(record)
        return folder, result
