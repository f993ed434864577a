"""Writing a design file: where one may be written, and the atomic write itself.

``strainwave init`` and ``strainwave design`` both write a design TOML for the user. The file
is written to a temporary file beside its path, read back as a design and compared with the
design it must hold, and only then renamed over the path, so a failed or interrupted run
leaves nothing, and an existing file is replaced only when the user says so (``--force``).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["design_file_problem", "write_design_file"]


def design_file_problem(path: Path, force: bool, what: str = "") -> str | None:
    """Why ``path`` must not be written as a design file (None when it may). ``what`` names
    the option in the message (e.g. ``"--output"``; empty for a positional argument)."""
    shown = f"{what} {str(path)!r}".strip()
    if path.suffix != ".toml":
        return f"{shown}: a design file name must end in .toml"
    folder = path.absolute().parent
    if not folder.exists():
        return f"{shown}: the folder {str(folder)!r} does not exist"
    if not folder.is_dir():
        return f"{shown}: {str(folder)!r} is not a folder"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"{shown}: the folder {str(folder)!r} is not writable"
    if path.is_dir():
        return f"{shown}: is a folder"
    # lexists: a dangling symbolic link is an existing name too.
    if os.path.lexists(path) and not force:
        return f"{shown}: exists already; give --force to replace it"
    # os.access says yes to root everywhere (and to /proc): create the temporary file the
    # write will create, so that a folder that takes no file is refused before any work.
    try:
        handle, probe = tempfile.mkstemp(prefix=f".{path.name}.probe-", dir=folder)
    except OSError as err:
        return f"{shown}: cannot write into {str(folder)!r}: {err.strerror or err}"
    os.close(handle)
    os.unlink(probe)
    return None


def write_design_file(path: Path, text: str, expected) -> None:
    """Write ``text`` to a temporary file beside ``path``, check that it loads back as the
    design ``expected``, then rename it over ``path``.

    Raises
    ------
    OSError
        When the file cannot be written.
    RuntimeError
        When the text does not load back as ``expected`` (a bug in the writer).
    """
    from .design import load_design

    handle, name = tempfile.mkstemp(prefix=f".{path.name}.partial-",
                                    dir=path.absolute().parent)
    temporary = Path(name)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        # mkstemp makes the file private to the user; a design file is shared like any other.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        if load_design(temporary) != expected:
            raise RuntimeError(f"the design file of {expected.name!r} does not load back as "
                               "the design it was written from (a bug in strainwave)")
        os.replace(temporary, path)
    finally:
        if temporary.exists():
            temporary.unlink()
