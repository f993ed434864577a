"""``strainwave build``: the flexspline and circular-spline solids as STEP and STL files.

Writes into DIR (default ``out/<design name>/``): ``flexspline.step``,
``circular_spline.step`` (AP214, mm, one named solid each), ``flexspline.stl``,
``circular_spline.stl`` (binary, the design's chordal and angular tolerances) and the
solution plots ``ced.png`` and ``ctp.png``.

Atomic: everything is made in a temporary folder beside DIR and only then moved into place
(a rename of the folder when DIR does not exist yet, a rename per file when it does), so a
run that fails or is interrupted leaves no partial files behind. Bad input (design keys,
part dimensions that do not fit, a flank that cannot be synthesised, an unusable DIR) exits
with code 2 and one line on stderr; progress goes to stderr, the summary to stdout.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from .common import InputError, add_design_arguments, check_folder_option, read_design

NAME = "build"
HELP = "build the flexspline and circular spline: STEP and STL files"
DESCRIPTION = ("Build the undeformed flexspline and the circular spline of a design (the "
               "paper's reference gear without a file) and write them as STEP and STL files.")

#: Files the command writes, in the order it writes them.
PART_FILES = ("flexspline.step", "flexspline.stl", "circular_spline.step",
              "circular_spline.stl")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="output folder (default: out/<design name>/)")
    parser.add_argument("--picture", type=Path, metavar="PNG",
                        help="also render both parts (from the STL files) into this PNG")


@contextmanager
def _stage(text: str) -> Iterator[None]:
    """Progress line on stderr: what runs now, then how long it took."""
    print(f"strainwave build: {text} ...", end="", file=sys.stderr, flush=True)
    started = time.perf_counter()
    try:
        yield
    finally:
        print(f" {time.perf_counter() - started:.1f} s", file=sys.stderr, flush=True)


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


def run(args: argparse.Namespace) -> int:
    from strainwave.cad.outline import active_cs_flank, circular_spline_outline
    from strainwave.profiles import DesignError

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

    started = time.perf_counter()
    try:
        # Quiet (well under a second), so that a design refused here gets one line only.
        flank = active_cs_flank(design.gear, design.solver).flank.offset(
            design.circular_spline.flank_offset)
        fs_dims = design.flexspline.resolve(design.gear)
        cs_dims = design.circular_spline.resolve(design.gear, fs_dims)
        # The CS root and tip radii against the flank: numpy only, before the kernel loads.
        circular_spline_outline(design.gear, flank, cs_dims)
        with _stage("loading the CAD kernel"):
            from strainwave.cad.solids import build_circular_spline, build_flexspline

            from ..cad_files import write_step, write_stl
        with _stage(f"building the flexspline ({design.flexspline.shape}, "
                    f"{design.gear.flexspline_teeth} teeth)"):
            flexspline = build_flexspline(design.gear, fs_dims)
        with _stage(f"building the circular spline ({design.gear.circular_spline_teeth} teeth)"):
            circular_spline = build_circular_spline(design.gear, flank, cs_dims)
    except DesignError as err:
        raise InputError(f"design {design.name!r} cannot be built: {err}") from None

    created = _missing_parents(out)
    if args.picture is not None:
        created += [p for p in _missing_parents(args.picture) if p not in created]
    staging: Path | None = None
    picture_tmp: Path | None = None
    committed = False
    try:
        for folder in created:
            folder.mkdir()
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-",
                                        dir=out.absolute().parent))
        tolerance = design.export.stl_tolerance
        angular = design.export.stl_angular_tolerance
        for part in (flexspline, circular_spline):
            with _stage(f"writing {part.name}.step"):
                write_step(part.solid, staging / f"{part.name}.step", part.name)
            with _stage(f"writing {part.name}.stl ({tolerance * 1e3:g} um chordal)"):
                write_stl(part.solid, staging / f"{part.name}.stl", tolerance, angular)
        with _stage("plotting ced.png and ctp.png"):
            from ..plots import write_solution_plots

            write_solution_plots(design, staging)
        if args.picture is not None:
            with _stage(f"rendering {args.picture}"):
                from ..part_picture import render_parts

                # A temporary file beside the picture, so that the final rename is atomic.
                handle, name = tempfile.mkstemp(prefix=f".{args.picture.stem}.partial-",
                                                suffix=".png", dir=args.picture.absolute().parent)
                os.close(handle)
                picture_tmp = Path(name)
                render_parts(staging / "flexspline.stl", staging / "circular_spline.stl",
                             picture_tmp, flexspline.face_width, circular_spline.face_width,
                             design.name)
        written = sorted(p.name for p in staging.iterdir())
        _apply_umask(staging, picture_tmp)
        _commit(staging, out)
        committed = True
        if picture_tmp is not None:
            os.replace(picture_tmp, args.picture)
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

    print(_summary(design.name, out, written, flexspline, circular_spline,
                   time.perf_counter() - started))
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


def _summary(name, out, written, flexspline, circular_spline, seconds) -> str:
    fs, cs = flexspline.outline, circular_spline.outline
    lines = [
        f"design: {name}",
        f"wrote {', '.join(written)} into {out}/ ({seconds:.1f} s)",
        f"flexspline:      {fs.teeth} teeth, tip radius {fs.tip_radius:.6f} mm, root radius "
        f"{fs.root_radius:.6f} mm, volume {flexspline.expected_volume:.3f} mm^3",
        f"circular spline: {cs.teeth} teeth, tip radius {cs.tip_radius:.6f} mm, root radius "
        f"{cs.root_radius:.6f} mm, volume {circular_spline.expected_volume:.3f} mm^3",
    ]
    return "\n".join(lines)
