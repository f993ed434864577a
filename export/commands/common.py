"""Helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..design import Design

__all__ = ["InputError", "fail", "add_design_arguments", "read_design", "check_folder_option",
           "design_error", "conjugation_keys", "add_junit_argument", "junit_problem",
           "write_junit_option", "EXIT_OK", "EXIT_BAD_INPUT", "EXIT_CHECK_FAILED",
           "EXIT_INTERRUPTED", "EXIT_CODES"]

#: Exit codes of every command, for scripts and CI pipelines.
EXIT_OK = 0
#: Bad input: one line on stderr names the key, the value and what is allowed; nothing written.
EXIT_BAD_INPUT = 2
#: The run completed (its files are written) but a check failed.
EXIT_CHECK_FAILED = 3
#: Interrupted (Ctrl-C, SIGTERM): nothing of the run is left.
EXIT_INTERRUPTED = 130
#: The exit codes in words, for --help.
EXIT_CODES = (f"Exit codes: {EXIT_OK} every check passes, {EXIT_CHECK_FAILED} the run completed "
              f"but a check failed, {EXIT_BAD_INPUT} bad input, {EXIT_INTERRUPTED} "
              "interrupted.")


class InputError(Exception):
    """Bad input from the user: :func:`strainwave.export.cli.main` prints the message as one
    line and exits with code 2, before anything is written."""


def fail(message: str) -> int:
    """Print one error line for the user and return exit code 2 (bad input)."""
    print(f"strainwave: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def add_design_arguments(parser: argparse.ArgumentParser) -> None:
    """DESIGN.toml, --preset and --set, the same on every command that reads a design."""
    parser.add_argument("design", nargs="?", type=Path,
                        help="design TOML file (default: the reference gear preset)")
    parser.add_argument("--preset", help="a built-in design by name (see 'strainwave presets')")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override a design value, e.g. "
                        "--set tooth.pressure_angle_deg=11.5 (repeatable)")


def read_design(args: argparse.Namespace) -> "Design":
    """The design named by the arguments of :func:`add_design_arguments`; InputError if bad."""
    from ..design import DesignFileError, load_design

    try:
        return load_design(args.design, args.overrides, args.preset)
    except DesignFileError as err:
        raise InputError(str(err)) from None


def check_folder_option(option: str, folder: Path | None) -> None:
    """InputError when an output-folder option names something that is not a folder."""
    if folder is not None and folder.exists() and not folder.is_dir():
        raise InputError(f"{option} {str(folder)!r}: exists and is not a folder")


def design_error(design: "Design", doing: str, err: Exception) -> InputError:
    """The InputError for a design that passed the file checks but cannot be solved, fitted or
    built. A key's error is worded as the design file spells the key. A refusal for lack of
    dual conjugation speaks of CTP pieces and roots, not of keys: it names the keys that
    decide conjugation (those marked so in the registry), with their values, so that the user
    knows what to change, and the band of deformation coefficients in which this tooth and
    gear do conjugate (a scan, a few seconds) or that none does. Any other error is shown as
    it is: it names a key only when one decided it."""
    from strainwave.profiles import ConjugationError, ParameterError
    from strainwave.profiles.keys import toml_message

    detail = toml_message(err) if isinstance(err, ParameterError) else str(err)
    message = f"design {design.name!r} cannot be {doing}: {detail}"
    if isinstance(err, ConjugationError):
        from ..design_synthesis import band_hint

        message += (f" (conjugation is set by {conjugation_keys(design)}; change these); "
                    f"{band_hint(design.gear)}")
    return InputError(message)


def conjugation_keys(design: "Design") -> str:
    """The keys that decide conjugation, in words: a section with more than three of them
    (the tooth) by its name, the others one by one with their values, e.g. "the [tooth] keys
    with gear.module = 0.3175 mm, ..."."""
    from strainwave.profiles.errors import format_value
    from strainwave.profiles.keys import KEYS

    from ..design import design_to_mapping

    mapping = design_to_mapping(design)
    deciding = [k for k in KEYS.values() if k.conjugation]
    sections = [s for s in dict.fromkeys(k.section for k in deciding)
                if sum(k.section == s for k in deciding) > 3]
    named = [f"{k.dotted} = {format_value(mapping[k.section][k.name], k.unit)}"
             for k in deciding if k.section not in sections
             and k.name in mapping[k.section]]
    return (" and ".join(f"the [{s}] keys" for s in sections)
            + (" with " if sections and named else "") + ", ".join(named))


def add_junit_argument(parser: argparse.ArgumentParser) -> None:
    """--junit FILE: the run's checks as JUnit XML, for the test views of CI servers."""
    parser.add_argument("--junit", type=Path, metavar="FILE",
                        help="also write the checks as JUnit XML (one testcase per check)")


def junit_problem(path: Path | None) -> str | None:
    """Why the ``--junit`` file cannot be written (None when it can)."""
    from ..staging import target_problem

    if path is None:
        return None
    if path.is_dir():
        return f"--junit {str(path)!r}: is a folder"
    return target_problem(path, "--junit")


def write_junit_option(path: Path | None, command: str, checks, seconds: float,
                       properties: dict[str, str]) -> None:
    """Write the ``--junit`` file when one was asked for (atomically); InputError when it
    cannot be written."""
    if path is None:
        return
    from ..junit import write_junit

    try:
        write_junit(path, command, checks, seconds, properties)
    except OSError as err:
        raise InputError(f"cannot write {str(path)!r}: {err.strerror or err}") from None
