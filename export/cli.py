"""The ``strainwave`` command line.

Exit codes: 0 done, 2 bad input (the message names the key, the value and what is allowed;
nothing is written), 1 an unexpected failure. Heavy modules (build123d, matplotlib) are
imported only by the commands that need them, so ``strainwave solve`` starts fast.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Sequence

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse that exits with 2 and one clear line (no usage dump) on bad arguments."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"strainwave: error: {message}\n(see '{self.prog} --help')\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="strainwave",
                     description="Strain wave gear design: DCA flexspline tooth, conjugate "
                                 "circular spline, solids and checks.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    solve = sub.add_parser("solve", help="solve the conjugate principle: CEDs, CTPs, CS arcs",
                           description="Solve the exact or approximate conjugate principle of a "
                                       "design (the paper's reference gear without a file).")
    solve.add_argument("design", nargs="?", type=Path, help="design TOML file (default: the "
                       "reference gear preset)")
    solve.add_argument("--preset", help="a built-in design by name (see 'strainwave presets')")
    solve.add_argument("--principle", choices=("exact", "approximate"), default="exact")
    solve.add_argument("--method", choices=("kinematic", "envelope"), default="kinematic")
    solve.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="KEY=VALUE", help="override a design value, e.g. "
                       "--set tooth.pressure_angle_deg=11.5 (repeatable)")
    solve.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    solve.add_argument("--plots", type=Path, metavar="DIR",
                       help="also write ced.png and ctp.png (both principles) into DIR")
    sub.add_parser("presets", help="list the built-in designs")
    return parser


def _fail(message: str) -> int:
    print(f"strainwave: error: {message}", file=sys.stderr)
    return 2


def _solve(args: argparse.Namespace) -> int:
    from strainwave.profiles import solve

    from .design import DesignFileError, load_design
    from .solution import fit_flank, solution_table, solution_to_dict

    started = time.perf_counter()
    try:
        design = load_design(args.design, args.overrides, args.preset)
    except DesignFileError as err:
        return _fail(str(err))
    if args.plots is not None and args.plots.exists() and not args.plots.is_dir():
        return _fail(f"--plots {str(args.plots)!r}: exists and is not a folder")
    result = solve(design.gear, args.principle, args.method, design.solver)
    flank, flank_message = fit_flank(result)
    if args.plots is not None:
        from .plots import write_solution_plots

        written = write_solution_plots(design, args.plots, args.method)
        print("wrote " + ", ".join(str(p) for p in written), file=sys.stderr)
    if args.json:
        data = solution_to_dict(result, flank, flank_message, time.perf_counter() - started)
        data["design"] = design.name
        json.dump(data, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        print(f"design: {design.name}")
        print(solution_table(result, flank, flank_message))
    return 0


def _presets(_: argparse.Namespace) -> int:
    from strainwave.profiles import PRESETS

    for name, gear in PRESETS.items():
        print(f"{name}: m = {gear.module} mm, z1 = {gear.flexspline_teeth}, "
              f"z2 = {gear.circular_spline_teeth}, {gear.wave_generator.law} wave generator, "
              f"deformation coefficient {gear.wave_generator.deformation_coefficient}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``strainwave`` console script."""
    args = _parser().parse_args(argv)
    handlers = {"solve": _solve, "presets": _presets}
    try:
        return handlers[args.command](args)
    except KeyboardInterrupt:
        print("strainwave: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
