"""Benchmark: the exact solve of the reference gear, in-process and as a whole process.

Run: python tests/benchmarks/bench_solve.py
Prints the figures the issue asks for (targets: < 0.3 s in-process for both CEDs, all CTPs
and both fits at >= 1,000 s samples; < 2 s for `strainwave solve --json` as a process).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

from strainwave.profiles import REFERENCE_GEAR, SolverParams, solve
from strainwave.profiles.fitting import synthesize_cs_flank


def in_process(repeats: int = 15) -> list[float]:
    solver = SolverParams()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = solve(REFERENCE_GEAR, "exact", "kinematic", solver)
        synthesize_cs_flank(result)
        times.append(time.perf_counter() - start)
    assert result.success, result.message
    return times


def whole_process(repeats: int = 5) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "solve", "--json"],
                              capture_output=True, check=True)
        times.append(time.perf_counter() - start)
        assert done.stdout.startswith(b"{")
    return times


def main() -> None:
    samples = SolverParams().profile_samples
    t = in_process()
    print(f"exact solve + both CS fits, {samples} s samples, "
          f"{SolverParams().angle_grid_points} grid angles:")
    print(f"  in-process: first {t[0]:.3f} s, median of the rest {statistics.median(t[1:]):.3f} s,"
          f" max {max(t[1:]):.3f} s (target < 0.3 s)")
    p = whole_process()
    print(f"  `strainwave solve --json` as a process: median {statistics.median(p):.3f} s, "
          f"max {max(p):.3f} s (target < 2 s)")
    modules = subprocess.run(
        [sys.executable, "-c", "import sys, runpy; sys.argv=['strainwave','solve','--json'];"
         "import io, contextlib\nwith contextlib.redirect_stdout(io.StringIO()):\n"
         "    import strainwave.export.cli as c; c.main(['solve','--json'])\n"
         "print(sorted(m for m in ('build123d','OCP','manifold3d','trimesh','matplotlib') "
         "if m in sys.modules))"], capture_output=True, text=True, check=True).stdout.strip()
    print(f"  heavy modules imported by the solve path: {modules}")


if __name__ == "__main__":
    main()
