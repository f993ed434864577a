"""Benchmark: the 2D interference sweep of the reference gear (720 WG angles, target < 10 s)
and a 3D overlap at one angle (target < 0.5 s).

Run: python tests/benchmarks/bench_interference.py
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from strainwave.cad.interference import (cs_local_geometry, cs_ring_section, deformed_fs_section,
                                         fs_tooth_outline, space_polyline, sweep_2d)
from strainwave.cad.outline import circular_spline_outline
from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.profiles import REFERENCE_GEAR as GEAR
from strainwave.profiles.analysis import analyze


def main() -> None:
    warnings.simplefilter("ignore", DeprecationWarning)
    start = time.perf_counter()
    analysis = analyze(GEAR)
    fs_dims = FlexsplineParams().resolve(GEAR)
    cs_dims = CircularSplineParams().resolve(GEAR, fs_dims)
    outline = circular_spline_outline(GEAR, analysis.flanks["exact"], cs_dims)
    space = space_polyline(outline.flank, outline.root_radius)
    cs = cs_local_geometry(space, GEAR.circular_spline_teeth, cs_dims.outer_diameter / 2)
    fs = fs_tooth_outline(GEAR)
    print(f"set-up (analysis, outlines): {time.perf_counter() - start:.2f} s")
    model = analysis.results["exact"].model
    angles = np.linspace(0.0, 2 * math.pi, 720, endpoint=False)
    start = time.perf_counter()
    sweep = sweep_2d(model, fs, cs, angles)
    elapsed = time.perf_counter() - start
    print(f"2D sweep, 720 angles: {elapsed:.2f} s (target < 10 s); "
          f"{int(sweep.teeth_checked.mean())} teeth checked per angle; smallest clearance "
          f"{sweep.min_clearance.min() * 1e3:.3f} um, largest overlap area "
          f"{sweep.overlap_area.max():.3g} mm^2")
    # 3D meshes sampled every 10 um (chord sagitta on the 0.5 mm arcs: 0.025 um; the volume
    # moves by 0.003 % against 5 um sampling).
    ring = cs_ring_section(space, GEAR.circular_spline_teeth, cs_dims.outer_diameter / 2, step=0.01)
    cs_solid = ring.extrude(cs_dims.face_width)
    fs_coarse = fs_tooth_outline(GEAR, step=0.01)
    quarter = 2 * math.pi / GEAR.flexspline_teeth / 4
    start = time.perf_counter()
    fs_ring = deformed_fs_section(model, fs_coarse, 0.3, fs_dims.bore_radius, fs_rotation=quarter)
    volume = (fs_ring.extrude(fs_dims.face_width) ^ cs_solid).volume()
    elapsed = time.perf_counter() - start
    print(f"3D overlap at one angle (FS turned a quarter pitch, extruded CS ring): "
          f"{elapsed:.2f} s (target < 0.5 s), volume {volume:.4f} mm^3")


if __name__ == "__main__":
    main()
