"""``strainwave solve``: the conjugate principle of a design, as a table or JSON."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from strainwave.profiles import METHODS, PRINCIPLES

from .common import add_design_arguments, check_folder_option, read_design

NAME = "solve"
HELP = "solve the conjugate principle: CEDs, CTPs, CS arcs (fitted to all and to the active CTP)"
DESCRIPTION = ("Solve the exact or approximate conjugate principle of a design (the paper's "
               "reference gear without a file).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--principle", choices=PRINCIPLES, default=PRINCIPLES[0])
    parser.add_argument("--method", choices=METHODS, default=METHODS[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    parser.add_argument("--plots", type=Path, metavar="DIR",
                        help="also write ced.png and ctp.png (both principles) into DIR")


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import solve

    from ..solution import fit_flanks, fits_to_dict, solution_table, solution_to_dict

    started = time.perf_counter()
    design = read_design(args)
    check_folder_option("--plots", args.plots)
    result = solve(design.gear, args.principle, args.method, design.solver)
    fits = fit_flanks(result)
    paper, paper_message = fits["all"]
    if args.plots is not None:
        from ..plots import write_solution_plots

        written = write_solution_plots(design, args.plots, args.method)
        print("wrote " + ", ".join(str(p) for p in written), file=sys.stderr)
    if args.json:
        data = solution_to_dict(result, paper.flank if paper else None, paper_message,
                                time.perf_counter() - started)
        data["cs_flank_fits"] = fits_to_dict(result, fits)
        data["design"] = design.name
        json.dump(data, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        print(f"design: {design.name}")
        print(solution_table(result, fits))
    return 0
