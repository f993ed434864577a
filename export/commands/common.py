"""Helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["fail", "add_design_arguments"]


def fail(message: str) -> int:
    """Print one error line for the user and return exit code 2 (bad input)."""
    print(f"strainwave: error: {message}", file=sys.stderr)
    return 2


def add_design_arguments(parser: argparse.ArgumentParser) -> None:
    """DESIGN.toml, --preset and --set, the same on every command that reads a design."""
    parser.add_argument("design", nargs="?", type=Path,
                        help="design TOML file (default: the reference gear preset)")
    parser.add_argument("--preset", help="a built-in design by name (see 'strainwave presets')")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override a design value, e.g. "
                        "--set tooth.pressure_angle_deg=11.5 (repeatable)")
