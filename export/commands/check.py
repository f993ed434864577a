"""``strainwave check``: does the deformed FS collide with the CS anywhere in a WG turn?

With ``--out DIR`` it also writes ``interference.csv`` and ``assembly.step`` into DIR
(:mod:`strainwave.export.interference_files`), atomically: both are made in a temporary folder
beside DIR, which is then renamed to DIR (or, when DIR exists, each file is renamed into it),
so a failed or interrupted run leaves nothing behind. It exits with code 3 when it finds
interference (the files are written either way); ``--junit FILE`` writes the verdict as JUnit
XML.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

from strainwave.profiles import KEYS, PRINCIPLES, ParameterError

from ..staging import interrupts_held, staged_folder, target_problem
from .common import (EXIT_CHECK_FAILED, EXIT_CODES, EXIT_OK, InputError, add_design_arguments,
                     add_junit_argument, check_folder_option, design_error, junit_problem,
                     read_design, write_junit_option)

#: The files ``--out`` writes.
OUT_FILES = ("interference.csv", "assembly.step")

NAME = "check"
HELP = "interference of the deformed flexspline with the circular spline over a WG turn"
DESCRIPTION = ("Place every FS tooth by the deformation model at sampled WG angles and "
               "intersect it with the CS as built (manifold3d): overlap areas, the smallest "
               "clearance per angle, 3D overlap volumes on the meshes of the built parts, and the "
               f"verdict against the design's tolerance (check.tolerance, default "
               f"{KEYS['check.tolerance'].default * 1e3:g} um). With "
               "--out DIR also interference.csv and assembly.step (FreeCAD). Interference is "
               "a failed check: " + EXIT_CODES)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--angles", type=int, metavar="N",
                        help="WG angles over one turn (default: the design's check.angles)")
    parser.add_argument("--principle", choices=PRINCIPLES,
                        help="deformation model that places the FS (default: check.principle)")
    parser.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="also write interference.csv and assembly.step into DIR")
    parser.add_argument("--assembly-angle", type=float, metavar="DEG",
                        help="WG angle of the FS in assembly.step (default: the worst angle)")
    add_junit_argument(parser)


def _progress(done: int, total: int) -> None:
    if done == total or done % max(total // 20, 1) == 0:
        bar = "#" * (30 * done // total)
        print(f"\rstrainwave check: sweeping [{bar:<30}] {done}/{total} angles", end="",
              file=sys.stderr, flush=True)
        if done == total:
            print(file=sys.stderr)


def _output_problem(out: Path) -> str | None:
    """Why ``--out`` cannot be written (None when it can)."""
    check_folder_option("--out", out)
    return target_problem(out, "--out")


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import DesignError

    started = time.perf_counter()
    design = read_design(args)
    if args.angles is not None:
        try:
            KEYS["check.angles"].check(args.angles)
        except ParameterError as err:
            raise InputError(f"--angles {args.angles}: {err.requirement}") from None
    if args.assembly_angle is not None:
        if args.out is None:
            raise InputError("--assembly-angle: needs --out DIR (it sets the angle of "
                             "assembly.step)")
        if not math.isfinite(args.assembly_angle):
            raise InputError(f"--assembly-angle {args.assembly_angle}: must be a finite "
                             "angle in degrees")
    if args.out is not None and (problem := _output_problem(args.out)):
        raise InputError(problem)
    if problem := junit_problem(args.junit):
        raise InputError(problem)
    check = design.check
    if args.angles is not None:
        check = dataclasses.replace(check, angles=args.angles)
    if args.principle is not None:
        check = dataclasses.replace(check, principle=args.principle)
    try:
        with interrupts_held():       # see staging.interrupts_held: the CAD kernel loads
            from strainwave.cad.check import CheckSettings
            from strainwave.cad.flank import active_cs_flank
            from strainwave.cad.interference import interference_check
            from strainwave.cad.layout import drive_layout
            from strainwave.cad.solids import build_parts

        # The parts once, for the mesh check and the assembly.
        layout = drive_layout(design.gear, active_cs_flank(design.gear, design.solver),
                              design.flexspline, design.circular_spline)
        parts = build_parts(layout)
        report = interference_check(parts, CheckSettings.of(check, design.export),
                                    progress=_progress)
    except DesignError as err:
        raise design_error(design, "checked", err) from None
    from ..interference_files import check_to_dict, interference_verdict

    data = check_to_dict(report)
    assembly = None
    if args.out is not None:
        theta = None if args.assembly_angle is None else math.radians(args.assembly_angle)
        assembly = _write_outputs(design.name, report, parts, args.out, theta)
        data["assembly"] = {"angle_deg": math.degrees(assembly.angle),
                            "overlap_solids": assembly.overlaps,
                            "files": list(OUT_FILES), "folder": str(args.out)}
    if args.json:
        data["design"] = design.name
        json.dump(data, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        worst = data["worst"]
        verdict = "INTERFERENCE" if data["interference"] else "no interference"
        print(f"design: {design.name}; {report.principle} deformation; "
              f"{len(data['angles_deg'])} WG angles")
        print(f"verdict: {verdict} (tolerance {data['tolerance_um']:g} um); smallest clearance "
              f"{min(data['min_clearance_um']):.3f} um at WG {worst['angle_deg']:.2f} deg "
              f"(FS tooth {worst['fs_tooth']}, CS tooth {worst['cs_tooth']})")
        mesh = data["mesh_check"]
        print(f"3D on the part meshes ({mesh['triangles']['flexspline_band']} FS band and "
              f"{mesh['triangles']['circular_spline']} CS triangles, "
              f"{mesh['stl_tolerance_um']:g} um chordal):")
        for row in data["volume_check"]:
            print(f"  WG {row['angle_deg']:7.2f} deg: overlap {row['overlap_volume_mm3']:.6g}"
                  f" mm^3, 2D area x width {row['area_times_width_mm3']:.6g} mm^3")
        if assembly is not None:
            print(f"wrote {', '.join(OUT_FILES)} into {args.out}/ (assembly at WG "
                  f"{math.degrees(assembly.angle):.2f} deg, {assembly.overlaps} overlap "
                  f"solid{'s' if assembly.overlaps != 1 else ''})")
    verdict_check = interference_verdict(report)
    write_junit_option(args.junit, NAME, [verdict_check], time.perf_counter() - started,
                       {"design": design.name})
    return EXIT_CHECK_FAILED if not verdict_check.passed else EXIT_OK


def _write_outputs(name: str, report, parts, out: Path, theta: float | None):
    """interference.csv and assembly.step into ``out``, all or nothing."""
    from strainwave.profiles import DesignError

    from ..interference_files import write_interference_assembly, write_interference_csv

    try:
        with staged_folder(out) as staging:
            write_interference_csv(report, staging / OUT_FILES[0])
            assembly = write_interference_assembly(parts, report.settings, report.sweep,
                                                   staging / OUT_FILES[1], angle=theta)
    except OSError as err:
        raise InputError(f"cannot write {str(err.filename or out)!r}: "
                         f"{err.strerror or err}") from None
    except DesignError as err:
        raise InputError(f"design {name!r}: assembly.step cannot be made: {err}") from None
    return dataclasses.replace(assembly, path=out / OUT_FILES[1])
