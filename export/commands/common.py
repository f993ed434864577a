"""Helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..design import Design

__all__ = ["InputError", "fail", "add_design_arguments", "read_design", "check_folder_option",
           "design_error", "EXIT_OK", "EXIT_BAD_INPUT", "EXIT_CHECK_FAILED", "EXIT_INTERRUPTED"]

#: Exit codes of every command, for scripts and CI pipelines.
EXIT_OK = 0
#: Bad input: one line on stderr names the key, the value and what is allowed; nothing written.
EXIT_BAD_INPUT = 2
#: The run completed (its files are written) but a check failed.
EXIT_CHECK_FAILED = 3
#: Interrupted (Ctrl-C, SIGTERM): nothing of the run is left.
EXIT_INTERRUPTED = 130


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
    built. Messages from the solver speak of CTP pieces and roots, not of keys: name the keys
    that decide conjugation, so the user knows what to change."""
    from ..design import SCHEMA_KEYS

    message = f"design {design.name!r} cannot be {doing}: {err}"
    if not any(key in message for key in SCHEMA_KEYS):
        gear, wg = design.gear, design.gear.wave_generator
        message += (f" (conjugation is set by the [tooth] keys with gear.module = "
                    f"{gear.module:g} mm, gear.flexspline_teeth = {gear.flexspline_teeth}, "
                    f"gear.circular_spline_teeth = {gear.circular_spline_teeth}, "
                    f"wave_generator.deformation_coefficient = {wg.deformation_coefficient:g},"
                    f" wave_generator.law = {wg.law!r}; change these)")
    return InputError(message)
