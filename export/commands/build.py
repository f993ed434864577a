"""``strainwave build``: the whole pipeline for one design, into one output folder.

Solves both principles (both meshing methods), runs the meshing analysis, builds the
flexspline and circular-spline solids, checks them for interference over one WG turn, and
writes into DIR (default ``out/<design name>/``) the STEP and STL files, ``assembly.step``,
``interference.csv``, the CSV tables, the plots, ``report.json``, ``report.html`` and
``build.log`` (see :data:`strainwave.export.pipeline.FILE_DESCRIPTIONS`).

Atomic: everything is made in a staging folder beside DIR (``.<DIR name>.partial-<pid>-*``)
and only then moved into place (a rename of the folder when DIR does not exist yet, a rename
per file when it does, with SIGINT and SIGTERM held back meanwhile), so a run that fails or
is interrupted leaves the previous output untouched. Staging folders of runs that were killed
(SIGKILL: nothing can clean up) are removed by the next run once their process is gone. Bad
input (design keys, part dimensions that do not fit, a flank that cannot be synthesised, an
unusable DIR) exits with code 2 and one line on stderr before any work starts; progress goes
to stderr, the summary to stdout. A build that completes but fails a check (interference,
say) writes everything and exits with code 3 (0 with ``--no-fail-on-check``); ``--junit FILE``
writes every check as JUnit XML.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..staging import (apply_umask, missing_parents, remove_stale_staging, staged_folder,
                       staging_prefix, target_problem)
from .common import (EXIT_CHECK_FAILED, EXIT_CODES, EXIT_OK, InputError, add_design_arguments,
                     add_junit_argument, check_folder_option, design_error, junit_problem,
                     read_design, write_junit_option)

NAME = "build"
HELP = "the whole pipeline: solve, analyse, solids, interference check, exports, report"
DESCRIPTION = ("Solve and analyse a design (the paper's reference gear without a file), build "
               "the flexspline and circular spline, check them for interference over one WG "
               "turn, and write STEP, STL, CSV, PNG, report.json and report.html into one "
               "folder; a failed check still writes everything. " + EXIT_CODES)

#: The part files, in the order the command writes them.
PART_FILES = ("flexspline.step", "flexspline.stl", "circular_spline.step",
              "circular_spline.stl")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="output folder (default: out/<design name>/)")
    parser.add_argument("--picture", type=Path, metavar="PNG",
                        help="also copy the picture of both parts (parts.png) to this PNG")
    add_junit_argument(parser)
    parser.add_argument("--no-fail-on-check", action="store_true",
                        help="exit 0 when the build completes even if a check fails (the "
                             "files are written either way)")


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import DesignError

    from ..pipeline import build_design, prepare_build, write_build_log
    from ..progress import Progress

    design = read_design(args)
    out = args.out if args.out is not None else Path("out") / design.name
    check_folder_option("--out", out)
    problem = target_problem(out, "--out")
    if problem is None and args.picture is not None:
        if args.picture.suffix.lower() != ".png":
            problem = f"--picture {str(args.picture)!r}: must be a .png file"
        elif args.picture.is_dir():
            problem = f"--picture {str(args.picture)!r}: is a folder"
        else:
            problem = target_problem(args.picture, "--picture")
    if problem or (problem := junit_problem(args.junit)):
        raise InputError(problem)
    try:
        # Everything that can refuse the design, before any output and before the CAD
        # kernel loads: the solves and fits (once: the build goes on with them), the parts.
        prepared = prepare_build(design)
    except DesignError as err:
        raise design_error(design, "built", err) from None

    progress = Progress("strainwave build")
    extra: list[Path] = []
    if args.picture is not None:
        extra = missing_parents(args.picture)
        remove_stale_staging(args.picture.absolute().parent, args.picture.stem)
    picture_tmp: Path | None = None
    try:
        with staged_folder(out, extra) as staging:
            try:
                result = build_design(prepared, staging, progress)
            except DesignError as err:
                raise design_error(design, "built", err) from None
            write_build_log(progress.stages, progress.elapsed, staging / "build.log")
            if args.picture is not None:
                # Beside the picture, so that its final rename is atomic too.
                handle, name = tempfile.mkstemp(prefix=staging_prefix(args.picture.stem),
                                                suffix=".png",
                                                dir=args.picture.absolute().parent)
                os.close(handle)
                picture_tmp = Path(name)
                shutil.copyfile(staging / "parts.png", picture_tmp)
                apply_umask([picture_tmp])
        if picture_tmp is not None:
            os.replace(picture_tmp, args.picture)
    except OSError as err:
        where = err.filename or out
        raise InputError(f"cannot write {str(where)!r}: {err.strerror or err}") from None
    finally:
        if picture_tmp is not None and picture_tmp.exists():
            picture_tmp.unlink()

    write_junit_option(args.junit, NAME, result.checks, progress.elapsed,
                       {"design": design.name, "out": str(out)})
    print(_summary(design.name, out, result, progress.elapsed))
    if result.failed and not args.no_fail_on_check:
        return EXIT_CHECK_FAILED
    return EXIT_OK


def _summary(name: str, out: Path, result, seconds: float) -> str:
    """The closing lines: what was written, every check's verdict, the time."""
    fs, cs = (part.outline for part in result.parts)
    check = result.interference
    sweep = check.sweep
    k = int(np.argmin(sweep.min_clearance))
    fs_tooth, cs_tooth = sweep.clearance_pair[k]
    verdict = "INTERFERENCE" if check.interference else "no interference"
    failed = result.failed
    lines = [
        f"design: {name}",
        f"wrote {len(result.files)} files into {out}/ in {seconds:.1f} s: "
        + ", ".join(result.files),
        f"flexspline:      {fs.teeth} teeth, tip radius {fs.tip_radius:.6f} mm, root radius "
        f"{fs.root_radius:.6f} mm, volume {result.report['parts']['flexspline']['volume_mm3']:.3f} mm^3",
        f"circular spline: {cs.teeth} teeth, tip radius {cs.tip_radius:.6f} mm, root radius "
        f"{cs.root_radius:.6f} mm, volume {result.report['parts']['circular_spline']['volume_mm3']:.3f} mm^3",
        f"interference ({check.principle} deformation, {len(sweep.angles)} WG angles): "
        f"{verdict}, tolerance {check.tolerance * 1e3:g} um; smallest clearance "
        f"{sweep.min_clearance[k] * 1e3:.3f} um at WG {math.degrees(sweep.angles[k]):.2f} deg "
        f"(FS tooth {fs_tooth}, CS tooth {cs_tooth})",
        f"checks: {len(result.checks) - len(failed)} of {len(result.checks)} pass",
    ]
    for c in result.checks:
        lines.append(f"  {'pass' if c.passed else 'FAIL'}  {c.name}: {c.value:.6g} {c.rule} "
                     f"{c.limit:g} {c.unit}")
    return "\n".join(lines)
