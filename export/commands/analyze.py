"""``strainwave analyze``: trajectory, per-tooth backlash and the swept-region check."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .common import add_design_arguments, check_folder_option, design_error, read_design

NAME = "analyze"
HELP = "meshing analysis: trajectory, backlash of every tooth, undercut CTP pieces"
DESCRIPTION = ("Solve both principles, classify every CTP piece against the region swept by "
               "the FS tooth, fit the CS flank to the active pieces, and compute the motion "
               "trajectory of tooth #1 and the backlash of every tooth in mesh.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    parser.add_argument("--plots", type=Path, metavar="DIR",
                        help="write ced.png, ctp.png, trajectory.png, backlash.png into DIR")


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import DesignError

    from ..analysis_report import analysis_table, analysis_to_dict, analyze_design

    design = read_design(args)
    check_folder_option("--plots", args.plots)
    try:
        analysis = analyze_design(design)
    except DesignError as err:
        raise design_error(design, "analysed", err) from None
    if args.plots is not None:
        from ..plots import write_analysis_plots

        written = write_analysis_plots(analysis, args.plots)
        print("wrote " + ", ".join(str(p) for p in written), file=sys.stderr)
    if args.json:
        data = analysis_to_dict(analysis)
        data["design"] = design.name
        json.dump(data, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        print(f"design: {design.name}")
        print(analysis_table(analysis))
    return 0
