"""``strainwave verify``: do the part files in a folder, as they are on disk, match the design?

Reads ``flexspline.step``, ``circular_spline.step``, ``flexspline.stl`` and
``circular_spline.stl`` (and ``assembly.step`` when present) from ``--parts DIR`` and checks
them against the design (:mod:`strainwave.export.verify`): one valid solid per STEP file in
mm, the tooth counts on a section, every tooth's tip and root radius, face width and flank,
the STL meshes against the STEP solids, and the clearance of the files' own teeth over one WG
turn. It writes nothing but the ``--junit`` file.

Exit codes: 0 every check passes, 3 a check fails (the summary, ``--json`` and ``--junit``
say which, the tooth and the figure), 2 bad input (a design or option that is wrong, a file
missing or unreadable: one line, nothing written), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .common import (EXIT_CHECK_FAILED, EXIT_CODES, EXIT_OK, InputError, add_design_arguments,
                     add_junit_argument, design_error, junit_problem, read_design,
                     write_junit_option)

NAME = "verify"
HELP = "check part files on disk against their design (for CI): exit 3 when a check fails"
DESCRIPTION = ("Read flexspline.step, circular_spline.step, their STL files (and assembly.step "
               "when present) from --parts DIR and check them against the design: one valid "
               "solid per STEP file in mm, teeth counted on a section, the tip and root radius, "
               "face width and flank of every tooth, the STL meshes against the STEP solids, "
               "and the files' own teeth for interference over one WG turn. " + EXIT_CODES)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--parts", type=Path, metavar="DIR", required=True,
                        help="the folder of the part files (e.g. a build's output folder)")
    parser.add_argument("--json", action="store_true",
                        help="print every check as one JSON object to stdout")
    add_junit_argument(parser)


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import DesignError

    from ..progress import Progress
    from ..verify import REQUIRED_FILES, check_lines, result_to_dict, verify_parts

    started = time.perf_counter()
    design = read_design(args)
    folder: Path = args.parts
    if not folder.is_dir():
        raise InputError(f"--parts {str(folder)!r}: "
                         + ("is not a folder" if folder.exists() else "does not exist"))
    missing = [name for name in REQUIRED_FILES if not (folder / name).is_file()]
    if missing:
        raise InputError(f"--parts {str(folder)!r}: {', '.join(missing)} missing (verify reads "
                         f"{', '.join(REQUIRED_FILES)})")
    if problem := junit_problem(args.junit):
        raise InputError(problem)
    from strainwave.cad.flank import active_cs_flank
    from strainwave.cad.layout import drive_layout
    from strainwave.cad.part_files import PartFileError

    from ..file_checks import design_figures
    from ..verify import open_part_files

    # Everything that can refuse the run, before any progress line: files that cannot be
    # read at all, a design that cannot be solved.
    try:
        files = open_part_files(folder)
    except PartFileError as err:
        raise InputError(f"--parts {str(folder)!r}: {err}") from None
    try:
        layout = drive_layout(design.gear, active_cs_flank(design.gear, design.solver),
                              design.flexspline, design.circular_spline)
    except DesignError as err:
        raise design_error(design, "verified against", err) from None
    expected = design_figures(design, layout)
    progress = Progress("strainwave verify")
    try:
        result = verify_parts(design, expected, files, progress)
    except PartFileError as err:
        raise InputError(f"--parts {str(folder)!r}: {err}") from None
    write_junit_option(args.junit, NAME, result.checks, time.perf_counter() - started,
                       {"design": design.name, "parts": str(folder)})
    if args.json:
        json.dump(result_to_dict(result), sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        passed = len(result.checks) - len(result.failed)
        print(f"design: {design.name}; parts: {folder}/")
        print(f"verify: {passed} of {len(result.checks)} checks pass in "
              f"{time.perf_counter() - started:.1f} s")
        print("\n".join(check_lines(result.checks)))
    return EXIT_CHECK_FAILED if result.failed else EXIT_OK
