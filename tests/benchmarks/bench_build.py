"""Benchmark: build both parts of the reference gear and write both STEP and both STL files.

Run: python tests/benchmarks/bench_build.py
Each measurement runs in a fresh child process (so the CAD kernel's import and its memory
are counted, and peak memory is the child's own). Prints the figures the issue asks for
(targets: < 15 s for building both parts and writing both STEP and STL files; peak memory
< 2 GB), the split by stage, and the whole `strainwave build` command for comparison.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time

_CHILD = r"""
import json, math, resource, sys, time
from pathlib import Path
t0 = time.perf_counter()
from strainwave.cad.layout import drive_layout
from strainwave.cad.meshing import mesh_part
from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.cad.solids import build_parts
from strainwave.export.cad_files import write_step, write_stl
from strainwave.profiles import REFERENCE_GEAR, solve
from strainwave.profiles.flank import fit_all_points
stages = {"import": time.perf_counter() - t0}
out = Path(sys.argv[1])
start = time.perf_counter()
layout = drive_layout(REFERENCE_GEAR, fit_all_points(solve(REFERENCE_GEAR)), FlexsplineParams(),
                      CircularSplineParams())
stages["solve + fit"] = time.perf_counter() - start
t = time.perf_counter()
parts = list(build_parts(layout))
stages["build both"] = time.perf_counter() - t
t = time.perf_counter()
for part in parts:
    write_step(part.solid, out / f"{part.name}.step", part.name)
stages["write both STEP"] = time.perf_counter() - t
t = time.perf_counter()
for part in parts:
    write_stl(mesh_part(part.solid, 1e-3, math.radians(5)), out / f"{part.name}.stl")
stages["write both STL"] = time.perf_counter() - t
stages["total after import"] = time.perf_counter() - start
stages["total with import"] = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2   # KiB -> GiB
print(json.dumps({"stages": stages, "peak_gib": peak}))
"""


def child_run() -> dict:
    with tempfile.TemporaryDirectory() as folder:
        done = subprocess.run([sys.executable, "-c", _CHILD, folder], capture_output=True,
                              text=True, check=True)
    return json.loads(done.stdout)


def whole_command() -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--out",
                        f"{folder}/reference"], capture_output=True, check=True)
        seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024**2
    return seconds, peak


def main(repeats: int = 3) -> None:
    runs = [child_run() for _ in range(repeats)]
    print(f"reference gear (z1 = 160 cup, z2 = 162 ring), {repeats} fresh processes:")
    for stage in runs[0]["stages"]:
        values = [r["stages"][stage] for r in runs]
        print(f"  {stage:<20} median {statistics.median(values):6.2f} s  max {max(values):6.2f} s")
    total = [r["stages"]["total with import"] for r in runs]
    peak = max(r["peak_gib"] for r in runs)
    print(f"build both parts + write both STEP and STL, import included: median "
          f"{statistics.median(total):.2f} s (target < 15 s)")
    print(f"peak memory (max RSS of the process): {peak:.2f} GiB (target < 2 GB)")
    seconds, cli_peak = whole_command()
    print(f"`strainwave build` as a process (also solves both principles and plots): "
          f"{seconds:.2f} s, peak {cli_peak:.2f} GiB")


if __name__ == "__main__":
    main()
