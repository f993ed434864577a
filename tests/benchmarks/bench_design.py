"""Benchmark: `strainwave design` for the reference gear and two others, as a user runs it.

Run: python tests/benchmarks/bench_design.py
Each gear is one fresh process writing a new design file (goal: under 60 s a gear on this
2-core machine). Prints per gear the wall time, the CPU time of the process (the machine is
shared: wall time over CPU time says how busy it was), the teeth judged and the figures
reached, from the command's --json.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: (label, --set overrides): the paper's gear, a small reducer, a large gear.
GEARS = (
    ("reference m 0.3175, z1 160, ellipse", []),
    ("m 0.2, z1 100, ellipse", ["gear.module=0.2", "gear.flexspline_teeth=100",
                                "gear.circular_spline_teeth=102"]),
    ("m 0.5, z1 200, cosine", ["gear.module=0.5", "gear.flexspline_teeth=200",
                               "gear.circular_spline_teeth=202", "wave_generator.law=cosine"]),
)


def one_gear(overrides: list[str]) -> tuple[float, float, dict]:
    with tempfile.TemporaryDirectory() as folder:
        args = [sys.executable, "-m", "strainwave.export.cli", "design", "--json", "--output",
                str(Path(folder) / "designed.toml")]
        for item in overrides:
            args += ["--set", item]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        done = subprocess.run(args, capture_output=True, text=True)
        seconds = time.perf_counter() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    report = json.loads(done.stdout) if done.stdout else {"success": False,
                                                           "message": done.stderr[-300:]}
    return seconds, cpu, report


def main() -> None:
    print("`strainwave design`, one fresh process per gear:")
    for label, overrides in GEARS:
        seconds, cpu, report = one_gear(overrides)
        figures = report.get("figures", {})
        print(f"  {label}: {seconds:.1f} s wall, {cpu:.1f} s CPU, "
              f"{report.get('evaluations', '?')} teeth judged, "
              f"{'met every criterion' if report.get('success') else 'FAILED: ' + report['message']}"
              + (f"; backlash {figures['backlash_min_um']:.3f} to {figures['backlash_max_um']:.3f}"
                 f" um, {figures['teeth_in_mesh']} teeth in mesh" if report.get("success") else ""))


if __name__ == "__main__":
    main()
