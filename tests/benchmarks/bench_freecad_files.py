"""Benchmark: the files for FreeCAD, CAM and inspection, and the topology checks (issue 14, 17).

Run: python tests/benchmarks/bench_freecad_files.py [--interfering]
In one process (the CAD kernel loaded first, not counted): the reference gear's parts, its
interference check at 4 WG angles (or with the CS teeth 5 um thicker: 96 overlap solids),
then the time of each new step of `strainwave build` and the size of each file it writes.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--interfering", action="store_true",
                        help="circular_spline.flank_offset = -0.005 mm (96 overlap solids)")
    args = parser.parse_args()
    from strainwave.cad.check import CheckSettings
    from strainwave.cad.deformed_flexspline import deformed_flexspline_solid
    from strainwave.cad.flank import active_cs_flank
    from strainwave.cad.interference import interference_check
    from strainwave.cad.layout import drive_layout
    from strainwave.cad.params import (CheckParams, CircularSplineParams, ExportParams,
                                       FlexsplineParams)
    from strainwave.cad.solids import build_parts
    from strainwave.export.assembly_document import step_products, write_assembly_document
    from strainwave.export.cad_files import write_assembly_step, write_brep
    from strainwave.export.flank_points import write_flank_points_csv
    from strainwave.export.interference_files import assembly_solids_of
    from strainwave.export.section_dxf import write_part_sections
    from strainwave.export.solid_checks import build_topology_checks
    from strainwave.profiles import REFERENCE_GEAR, SolverParams

    offset = -0.005 if args.interfering else 0.0
    layout = drive_layout(REFERENCE_GEAR, active_cs_flank(REFERENCE_GEAR, SolverParams()),
                          FlexsplineParams(), CircularSplineParams(flank_offset=offset))
    parts = build_parts(layout)
    report = interference_check(parts, CheckSettings.of(CheckParams(angles=4, volume_angles=1),
                                                        ExportParams()))
    fs_dims, cs_dims = layout.flexspline, layout.circular_spline
    times = {}

    def timed(name, call):
        started = time.perf_counter()
        value = call()
        times[name] = time.perf_counter() - started
        return value

    angle = math.radians(170.0)
    timed("deformed FS solid (one)", lambda: deformed_flexspline_solid(
        report.model, angle, fs_dims.bore_radius, fs_dims.face_width))
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch)
        solids = timed("assembly solids (FS, overlaps, step check)",
                       lambda: assembly_solids_of(parts, report.settings, report.sweep, angle))
        timed("assembly.step", lambda: write_assembly_step(step_products(solids),
                                                           out / "assembly.step", "assembly"))
        timed("assembly.FCStd", lambda: write_assembly_document(solids, out / "assembly.FCStd",
                                                                "bench"))
        timed("BREP files", lambda: [write_brep(p.solid, out / f"{p.name}.brep") for p in parts])
        timed("DXF files", lambda: write_part_sections(out, *parts, fs_dims, cs_dims))
        timed("cs_flank_points.csv", lambda: write_flank_points_csv(
            out / "cs_flank_points.csv", layout.flank.segments, layout.flank.fit.flank,
            parts.flexspline.outline.segments[:3], offset))
        checks = timed("topology checks", lambda: build_topology_checks(
            parts, solids, cs_dims.bolt_holes))
        sizes = {p.name: p.stat().st_size for p in sorted(out.iterdir())}
    print(f"reference gear{' (CS teeth 5 um thicker)' if args.interfering else ''}: "
          f"{len(solids.overlaps)} overlap solids at WG 170 deg")
    for name, seconds in times.items():
        print(f"  {seconds:6.2f} s  {name}")
    for check in checks:
        print(f"  {'pass' if check.passed else 'FAIL'}  {check.name}: {check.value:g} problems")
    for name, size in sizes.items():
        print(f"  {size / 1e6:7.3f} MB  {name}")


if __name__ == "__main__":
    main()
