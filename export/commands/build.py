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
to stderr, the summary to stdout.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import signal
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .common import (InputError, add_design_arguments, check_folder_option, design_error,
                     read_design)

NAME = "build"
HELP = "the whole pipeline: solve, analyse, solids, interference check, exports, report"
DESCRIPTION = ("Solve and analyse a design (the paper's reference gear without a file), build "
               "the flexspline and circular spline, check them for interference over one WG "
               "turn, and write STEP, STL, CSV, PNG, report.json and report.html into one "
               "folder.")

#: The part files, in the order the command writes them.
PART_FILES = ("flexspline.step", "flexspline.stl", "circular_spline.step",
              "circular_spline.stl")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="output folder (default: out/<design name>/)")
    parser.add_argument("--picture", type=Path, metavar="PNG",
                        help="also copy the picture of both parts (parts.png) to this PNG")


def _missing_parents(folder: Path) -> list[Path]:
    """Ancestors of ``folder`` that do not exist yet, outermost first."""
    missing = []
    for parent in folder.absolute().parents:
        if parent.exists():
            break
        missing.append(parent)
    return missing[::-1]


def _check_target(path: Path, what: str) -> str | None:
    """Why ``path`` cannot be used (None when it can)."""
    for ancestor in path.absolute().parents:
        if ancestor.exists():
            if not ancestor.is_dir():
                return f"{what} {str(path)!r}: {str(ancestor)!r} is not a folder"
            if not os.access(ancestor, os.W_OK | os.X_OK):
                return f"{what} {str(path)!r}: {str(ancestor)!r} is not writable"
            return None
    return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_staging(folder: Path, stem: str) -> list[Path]:
    """Remove ``.<stem>.partial-<pid>-*`` entries in ``folder`` whose process is gone (left by
    a run killed with SIGKILL); returns what was removed."""
    pattern = re.compile(rf"^\.{re.escape(stem)}\.partial-(\d+)-")
    removed = []
    if not folder.is_dir():
        return removed
    for entry in folder.iterdir():
        match = pattern.match(entry.name)
        if match is None or _alive(int(match.group(1))):
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


def _validate(design) -> None:
    """Everything that can refuse the design, before the CAD kernel loads (well under a
    second), so that a design refused here gets one line only."""
    from strainwave.cad.outline import active_cs_flank, circular_spline_outline

    flank = active_cs_flank(design.gear, design.solver).flank.offset(
        design.circular_spline.flank_offset)
    fs_dims = design.flexspline.resolve(design.gear)
    cs_dims = design.circular_spline.resolve(design.gear, fs_dims)
    circular_spline_outline(design.gear, flank, cs_dims)


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import DesignError

    from ..pipeline import build_design, write_build_log
    from ..progress import Progress

    design = read_design(args)
    out = args.out if args.out is not None else Path("out") / design.name
    check_folder_option("--out", out)
    problem = _check_target(out, "--out")
    if problem is None and args.picture is not None:
        if args.picture.suffix.lower() != ".png":
            problem = f"--picture {str(args.picture)!r}: must be a .png file"
        elif args.picture.is_dir():
            problem = f"--picture {str(args.picture)!r}: is a folder"
        else:
            problem = _check_target(args.picture, "--picture")
    if problem:
        raise InputError(problem)
    try:
        _validate(design)
    except DesignError as err:
        raise design_error(design, "built", err) from None

    progress = Progress("strainwave build")
    remove_stale_staging(out.absolute().parent, out.name)
    created = _missing_parents(out)
    if args.picture is not None:
        created += [p for p in _missing_parents(args.picture) if p not in created]
        remove_stale_staging(args.picture.absolute().parent, args.picture.stem)
    staging: Path | None = None
    picture_tmp: Path | None = None
    committed = False
    try:
        for folder in created:
            folder.mkdir()
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-{os.getpid()}-",
                                        dir=out.absolute().parent))
        try:
            result = build_design(design, staging, progress)
        except DesignError as err:
            raise design_error(design, "built", err) from None
        write_build_log(progress.stages, progress.elapsed, staging / "build.log")
        if args.picture is not None:
            handle, name = tempfile.mkstemp(
                prefix=f".{args.picture.stem}.partial-{os.getpid()}-", suffix=".png",
                dir=args.picture.absolute().parent)
            os.close(handle)
            picture_tmp = Path(name)
            shutil.copyfile(staging / "parts.png", picture_tmp)
        _apply_umask(staging, picture_tmp)
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            _commit(staging, out)
            committed = True
            if picture_tmp is not None:
                os.replace(picture_tmp, args.picture)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
    except OSError as err:
        where = err.filename or out
        raise InputError(f"cannot write {str(where)!r}: {err.strerror or err}") from None
    finally:
        if staging is not None and staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
        if picture_tmp is not None and picture_tmp.exists():
            picture_tmp.unlink()
        if not committed:
            _remove_empty(created)

    print(_summary(design.name, out, result, progress.elapsed))
    return 0


def _apply_umask(staging: Path, picture: Path | None) -> None:
    """Give the new folder and files the permissions a plain open() would (mkdtemp and
    mkstemp create them private to the user)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)
    for item in [*staging.iterdir(), *([picture] if picture is not None else [])]:
        os.chmod(item, 0o666 & ~umask)


def _commit(staging: Path, out: Path) -> None:
    """Move the finished files from ``staging`` into ``out`` (atomic renames)."""
    if not out.exists():
        os.rename(staging, out)
        return
    for item in staging.iterdir():
        os.replace(item, out / item.name)


def _remove_empty(folders: list[Path]) -> None:
    for folder in reversed(folders):
        try:
            folder.rmdir()
        except OSError:
            break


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
        rule = ">=" if c.at_least else "<="
        lines.append(f"  {'pass' if c.passed else 'FAIL'}  {c.name}: {c.value:.6g} {rule} "
                     f"{c.limit:g} {c.unit}")
    return "\n".join(lines)
