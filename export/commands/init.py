"""``strainwave init``: write a commented design file to start a new design from.

The file holds every section and key of a design file with the preset's value, its unit and
what is allowed (:mod:`strainwave.export.design_template`). It is written atomically (a
temporary file in the same folder, then ``os.replace``) and only after it has been read back
as exactly the design asked for (the preset with the ``--set`` values, named after the file),
so a failed run leaves nothing, and an existing file is replaced only
with ``--force``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import InputError, design_error

NAME = "init"
HELP = "write a commented design file to start a design from"
DESCRIPTION = ("Write NAME.toml: every section and key of a design file with the preset's "
               "value, unit and allowed range. Part dimensions that follow the gear are "
               "commented out with the value they resolve to; uncomment one to fix it.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("path", type=Path, metavar="NAME.toml", help="the design file to write")
    parser.add_argument("--preset", default="reference",
                        help="the built-in design to start from (default: reference; see "
                             "'strainwave presets')")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="start from the preset with this value "
                        "changed, e.g. --set gear.module=0.5 (repeatable)")
    parser.add_argument("--force", action="store_true", help="replace an existing file")


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import DesignError

    from ..design import DesignFileError, load_design
    from ..design_file_output import design_file_problem, write_design_file
    from ..design_template import render_template, resolved_defaults

    problem = design_file_problem(args.path, args.force)
    if problem:
        raise InputError(problem)
    try:
        # The design is named after its file (out/<name>/ is where it builds), unless the
        # user names it with --set name=...
        design = load_design(overrides=[f"name={args.path.stem}", *args.overrides],
                             preset=args.preset)
        text = render_template(design, args.preset, resolved_defaults(design))
    except DesignFileError as err:
        raise InputError(str(err)) from None
    except DesignError as err:
        # Only the flank solve (for the commented-out CS tip radius) raises this.
        raise design_error(design, "written", err) from None
    try:
        write_design_file(args.path, text, design)
    except OSError as err:
        raise InputError(f"cannot write {str(args.path)!r}: {err.strerror or err}") from None
    print(f"wrote {args.path} (preset {args.preset}); edit it, then: strainwave build "
          f"{args.path}")
    return 0
