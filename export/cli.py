"""The ``strainwave`` command line.

Exit codes: 0 done, 2 bad input (the message names the key, the value and what is allowed;
nothing is written), 130 interrupted. Sub-commands live in :mod:`strainwave.export.commands`
and import heavy modules (build123d, matplotlib) only when they run, so ``strainwave solve``
starts fast.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
from typing import Sequence

from .commands import COMMAND_MODULES
from .commands.common import EXIT_INTERRUPTED, InputError, fail

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse that exits with 2 and one clear line (no usage dump) on bad arguments."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"strainwave: error: {message}\n(see '{self.prog} --help')\n")


def _parser() -> tuple[argparse.ArgumentParser, dict]:
    parser = _Parser(prog="strainwave",
                     description="Strain wave gear design: DCA flexspline tooth, conjugate "
                                 "circular spline, solids and checks.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    commands = {}
    for module_name in COMMAND_MODULES:
        module = importlib.import_module(f"{__package__}.commands.{module_name}")
        module.add_arguments(sub.add_parser(module.NAME, help=module.HELP,
                                            description=module.DESCRIPTION))
        commands[module.NAME] = module
    return parser, commands


def _terminate(signum, frame) -> None:
    # SIGTERM (e.g. a CI timeout) cleans up like Ctrl-C: the commands' finally blocks remove
    # their staging folders.
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``strainwave`` console script."""
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _terminate)
    parser, commands = _parser()
    args = parser.parse_args(argv)
    try:
        return commands[args.command].run(args)
    except InputError as err:
        return fail(str(err))
    except KeyboardInterrupt:
        print("strainwave: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
