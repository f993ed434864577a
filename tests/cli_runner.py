"""Run the ``strainwave`` command line in-process, as ``strainwave ARGS`` would run it.

Most command-line tests call :func:`strainwave.export.cli.main` directly (a fraction of a
second instead of a second or more per process start); a handful in tests/test_bad_input.py
run the installed console script as a real process, so the entry point itself stays tested.
An exception that escapes ``main`` fails the test with its traceback, which is what a
traceback on a user's terminal would mean.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import sys
from dataclasses import dataclass
from pathlib import Path

from strainwave.export.cli import main

__all__ = ["Run", "run_cli", "console_script"]


@dataclass(frozen=True)
class Run:
    """What a run printed and returned, like ``subprocess.CompletedProcess``."""

    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: str | Path, cwd: str | Path | None = None) -> Run:
    """``strainwave *args`` in this process, in folder ``cwd`` (default: the current one)."""
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    # main() installs its SIGTERM handler when none is set; give pytest its own back.
    sigterm = signal.getsignal(signal.SIGTERM)
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as stop:         # argparse: bad options, --help
                code = stop.code if isinstance(stop.code, int) else int(stop.code is not None)
    finally:
        os.chdir(here)
        signal.signal(signal.SIGTERM, sigterm)
    return Run(code, out.getvalue(), err.getvalue())


def console_script() -> Path:
    """The installed ``strainwave`` script beside this interpreter (a venv's bin folder)."""
    script = Path(sys.executable).parent / "strainwave"
    assert script.exists(), f"no strainwave console script beside {sys.executable}: install " \
                            "the project (pip install -e .) into this environment"
    return script
