"""Benchmark: the 2D interference sweep of the reference gear (720 WG angles, target < 10 s)
and the 3D check at one angle on the part meshes (target < 0.5 s), with the mesh sizes.

The 3D check per angle moves the FS band's vertices, builds its manifold and intersects it
with the CS manifold (made once, in the set-up). Timed on the nominal CS and on CS teeth
5 um too thick (real overlap: ~100 pieces to split per tooth pair); the median of 5 runs.

Run: python tests/benchmarks/bench_interference.py
"""

from __future__ import annotations

import math
import statistics
import time
import warnings

import numpy as np

from strainwave.cad.clearance import sweep_2d
from strainwave.cad.layout import drive_layout
from strainwave.cad.mesh_check import mesh_interference
from strainwave.cad.meshing import mesh_part
from strainwave.cad.params import CircularSplineParams, ExportParams, FlexsplineParams
from strainwave.cad.sections import cs_local_geometry, fs_tooth_outline
from strainwave.cad.solids import build_circular_spline, build_flexspline
from strainwave.profiles import REFERENCE_GEAR as GEAR
from strainwave.profiles.analysis import analyze


def _median_seconds(call, runs: int = 5) -> tuple[float, object]:
    times, result = [], None
    for _ in range(runs):
        start = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    warnings.simplefilter("ignore", DeprecationWarning)
    start = time.perf_counter()
    analysis = analyze(GEAR)
    layouts = {name: drive_layout(GEAR, analysis.fits["exact"], FlexsplineParams(),
                                  CircularSplineParams(flank_offset=offset))
               for name, offset in (("nominal", 0.0), ("5 um thicker", -0.005))}
    flexspline = build_flexspline(GEAR, layouts["nominal"].flexspline)
    circular = {name: build_circular_spline(layout) for name, layout in layouts.items()}
    print(f"set-up (analysis, both parts, cup FS): {time.perf_counter() - start:.2f} s")

    model = analysis.results["exact"].model
    nominal = layouts["nominal"]
    cs = cs_local_geometry(nominal.flank, nominal.circular_spline.outer_diameter / 2)
    fs = fs_tooth_outline(GEAR)
    angles = np.linspace(0.0, 2 * math.pi, 720, endpoint=False)
    start, cpu = time.perf_counter(), time.process_time()
    sweep = sweep_2d(model, fs, cs, angles)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(f"2D sweep, 720 angles: {elapsed:.2f} s, CPU {cpu:.2f} s (target < 10 s); "
          f"{int(sweep.teeth_checked.mean())} teeth checked per angle; smallest clearance "
          f"{sweep.min_clearance.min() * 1e3:.3f} um")

    export = ExportParams()
    theta = float(angles[sweep.worst_index])
    for name, part in circular.items():
        start = time.perf_counter()
        tolerances = export.stl_tolerance, export.stl_angular_tolerance
        meshes = mesh_interference(GEAR, mesh_part(flexspline.solid, *tolerances).triangles(),
                                   mesh_part(part.solid, *tolerances).triangles(),
                                   flexspline.face_width, *tolerances)
        setup = time.perf_counter() - start
        tri = meshes.triangles
        print(f"part meshes, CS {name} ({export.stl_tolerance * 1e3:g} um, "
              f"{math.degrees(export.stl_angular_tolerance):g} deg): CS {tri['circular_spline']}"
              f" triangles, FS {tri['flexspline']} (band {tri['flexspline_band']}); "
              f"mesh both + read + merge + trim {setup:.2f} s (once)")
        seconds, overlap = _median_seconds(lambda: meshes.overlap(model, theta))
        print(f"  3D check at WG {math.degrees(theta):.1f} deg: {seconds:.3f} s (target < 0.5 s), "
              f"overlap {overlap.volume:.4g} mm^3 in {overlap.pieces} pieces")


if __name__ == "__main__":
    main()
