"""``strainwave check``: does the deformed FS collide with the CS anywhere in a WG turn?"""

from __future__ import annotations

import argparse
import json
import math
import sys

from .common import InputError, add_design_arguments, read_design

NAME = "check"
HELP = "interference of the deformed flexspline with the circular spline over a WG turn"
DESCRIPTION = ("Place every FS tooth by the deformation model at sampled WG angles and "
               "intersect it with the CS as built (manifold3d): overlap areas, the smallest "
               "clearance per angle, 3D overlap volumes, and the verdict against the design's "
               "tolerance (check.tolerance, default 0.5 um).")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--angles", type=int, metavar="N",
                        help="WG angles over one turn (default: the design's check.angles)")
    parser.add_argument("--principle", choices=("exact", "approximate"),
                        help="deformation model that places the FS (default: check.principle)")
    parser.add_argument("--json", action="store_true", help="print one JSON object to stdout")


def _progress(done: int, total: int) -> None:
    if done == total or done % max(total // 20, 1) == 0:
        bar = "#" * (30 * done // total)
        print(f"\rstrainwave check: sweeping [{bar:<30}] {done}/{total} angles", end="",
              file=sys.stderr, flush=True)
        if done == total:
            print(file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    from strainwave.cad.interference import interference_check
    from strainwave.profiles import DesignError

    design = read_design(args)
    if args.angles is not None and not 1 <= args.angles <= 100_000:
        raise InputError(f"--angles {args.angles}: must be a whole number from 1 to 100000")
    angles = None
    if args.angles is not None:
        angles = [2 * math.pi * i / args.angles for i in range(args.angles)]
    try:
        report = interference_check(design.gear, design.solver, design.flexspline,
                                    design.circular_spline, design.check, angles,
                                    args.principle, progress=_progress)
    except DesignError as err:
        raise InputError(f"design {design.name!r} cannot be checked: {err}") from None
    data = check_to_dict(report)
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
        for row in data["volume_check"]:
            print(f"  3D at WG {row['angle_deg']:7.2f} deg: overlap {row['overlap_volume_mm3']:.6g}"
                  f" mm^3, 2D area x width {row['area_times_width_mm3']:.6g} mm^3")
    return 0


def check_to_dict(report) -> dict:
    """The JSON object of a check (degrees, um, mm^2, mm^3)."""
    sweep = report.sweep
    worst = report.worst
    return {
        "principle": report.principle,
        "tolerance_um": report.tolerance * 1e3,
        "interference": report.interference,
        "angles_deg": [math.degrees(a) for a in sweep.angles],
        "overlap_area_mm2": [float(v) for v in sweep.overlap_area],
        "min_clearance_um": [float(v * 1e3) for v in sweep.min_clearance],
        "worst_pair": [list(p) for p in sweep.clearance_pair],
        "worst": {"angle_deg": math.degrees(worst["angle"]), "fs_tooth": worst["fs_tooth"],
                  "cs_tooth": worst["cs_tooth"], "overlap_area_mm2": worst["overlap_area"],
                  "overlap_volume_mm3": worst["overlap_volume"],
                  "min_clearance_um": worst["min_clearance"] * 1e3},
        "volume_check": [{"angle_deg": math.degrees(a), "overlap_volume_mm3": v,
                          "area_times_width_mm3": w} for a, v, w in report.volume_check],
        "face_width_mm": report.face_width,
        "definitions": {
            "min_clearance_um": "smallest signed distance between the FS teeth (flanks, tip) "
                                "and the CS outline at that angle; < 0 is the overlap depth",
            "interference": "true when some overlap is deeper than tolerance_um",
            "wg": "WG angle counter-clockwise from its position with tooth #1 on the major "
                  "axis; the FS turns by -angle/ratio (CS fixed)",
        },
    }
