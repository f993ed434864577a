"""All-or-nothing output folders for the commands that write several files.

Files are made in a staging folder beside the output folder, ``.<name>.partial-<pid>-*``,
and moved into place only when all of them are done: a rename of the whole folder when the
output folder does not exist yet, otherwise a rename per file (so files of the folder that
the command does not write stay), with SIGINT and SIGTERM held back for those renames. A run
that fails or is interrupted removes its staging folder and the parent folders it created;
a run killed with SIGKILL cannot, and the next run removes its staging folder once that
process is gone.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator

__all__ = ["target_problem", "missing_parents", "remove_stale_staging", "staged_folder",
           "commit", "apply_umask", "atomic_file", "interrupts_held"]


def target_problem(path: Path, what: str) -> str | None:
    """Why ``path`` cannot be written (None when it can): its nearest existing ancestor must
    be a writable folder. ``what`` names the option in the message, e.g. ``"--out"``."""
    for ancestor in path.absolute().parents:
        if ancestor.exists():
            if not ancestor.is_dir():
                return f"{what} {str(path)!r}: {str(ancestor)!r} is not a folder"
            if not os.access(ancestor, os.W_OK | os.X_OK):
                return f"{what} {str(path)!r}: {str(ancestor)!r} is not writable"
            return None
    return None


def missing_parents(path: Path) -> list[Path]:
    """Ancestors of ``path`` that do not exist yet, outermost first."""
    missing = []
    for parent in path.absolute().parents:
        if parent.exists():
            break
        missing.append(parent)
    return missing[::-1]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:          # another user's process: alive
        return True
    return True


def staging_prefix(name: str) -> str:
    return f".{name}.partial-{os.getpid()}-"


def remove_stale_staging(folder: Path, name: str) -> list[Path]:
    """Remove ``.<name>.partial-<pid>-*`` entries in ``folder`` whose process is gone (left by
    a run killed with SIGKILL); returns what was removed."""
    pattern = re.compile(rf"^\.{re.escape(name)}\.partial-(\d+)-")
    removed: list[Path] = []
    if not folder.is_dir():
        return removed
    for entry in folder.iterdir():
        match = pattern.match(entry.name)
        if match is None or _alive(int(match.group(1))):
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


def apply_umask(paths: list[Path]) -> None:
    """Give folders and files the permissions a plain mkdir()/open() would (mkdtemp and
    mkstemp make them private to the user)."""
    umask = os.umask(0)
    os.umask(umask)
    for path in paths:
        os.chmod(path, (0o777 if path.is_dir() else 0o666) & ~umask)


def commit(staging: Path, out: Path) -> None:
    """Move the finished files from ``staging`` into ``out`` (atomic renames)."""
    if not out.exists():
        os.rename(staging, out)
        return
    for item in staging.iterdir():
        os.replace(item, out / item.name)


@contextmanager
def interrupts_held() -> Iterator[None]:
    """SIGINT and SIGTERM held back for the block and delivered when it ends: for the final
    renames, and for the CAD kernel's first import (a Ctrl-C inside OCP's native module set-up
    comes out as ``ImportError: initialization failed``, not as an interrupt).

    The handlers are swapped rather than the signals masked: a mask is per thread, and a
    process with other threads (a process pool's) has the signal run in one of them, and its
    Python handler then raises in the main thread all the same. Off the main thread (a build
    on a Dask worker's thread) Python runs no signal handler there, so nothing is held.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []
    previous = {number: signal.signal(number, lambda got, _frame: received.append(got))
                for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        if received:
            signal.raise_signal(received[0])


@contextmanager
def staged_folder(out: Path, extra_parents: list[Path] = ()) -> Iterator[Path]:
    """Yield an empty staging folder for ``out``; when the block ends normally, move what it
    holds into ``out``; when it raises, leave nothing (staging folder, created parents).

    ``extra_parents`` are further folders the caller needs created (and removed on failure)
    for files outside ``out``.
    """
    remove_stale_staging(out.absolute().parent, out.name)
    created = missing_parents(out)
    created += [p for p in extra_parents if p not in created]
    staging: Path | None = None
    committed = False
    try:
        for folder in created:
            folder.mkdir()
        staging = Path(tempfile.mkdtemp(prefix=staging_prefix(out.name),
                                        dir=out.absolute().parent))
        yield staging
        apply_umask([staging, *staging.iterdir()])
        with interrupts_held():
            commit(staging, out)
            committed = True
    finally:
        if staging is not None and staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
        if not committed:
            for folder in reversed(created):
                try:
                    folder.rmdir()
                except OSError:
                    break


@contextmanager
def atomic_file(path: Path) -> Iterator[BinaryIO]:
    """A binary file handle whose content appears at ``path`` only when the block ends
    normally (a temporary file in the same folder, then a rename); on an error nothing is
    left. The folder is created when missing."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    temporary = Path(name)
    try:
        with os.fdopen(fd, "wb") as handle:
            yield handle
        apply_umask([temporary])
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
