"""Benchmark: `strainwave verify` of the reference gear's part files, as a CI job runs it.

Run: python tests/benchmarks/bench_verify.py [PARTS_DIR] [REPEATS]
Without PARTS_DIR it builds the reference gear into a temporary folder first (not timed).
Each verify is a fresh process (target: at most 20 s on this machine). Prints the wall and
CPU time of every run, the peak memory, the time of every stage from the command's progress
lines, and the load average (the machine is shared: CPU time is the
figure that does not depend on the other processes).
"""

from __future__ import annotations

import math
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# "strainwave verify [ 12.3 s] reading ... 4.5 s" (a stage's own time at the end)
_STAGE = re.compile(r"^strainwave verify \[\s*[\d.]+ s\] (.+?)(?: \.\.\.| \[[#.]+\] \d+/\d+)"
                    r" ([\d.]+) s$")


def one_run(parts: Path) -> tuple[float, float, dict[str, float], int]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "verify", "--parts",
                           str(parts)], capture_output=True, text=True)
    seconds = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    stages = {}
    for line in done.stderr.replace("\r", "\n").splitlines():
        match = _STAGE.match(line)
        if match:
            stages[match[1]] = float(match[2])
    return seconds, cpu, stages, done.returncode


def main(parts: Path | None, repeats: int) -> None:
    with tempfile.TemporaryDirectory() as folder:
        if parts is None:
            parts = Path(folder) / "reference"
            subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--out",
                            str(parts)], capture_output=True, check=True)
        runs = [one_run(parts) for _ in range(repeats)]
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024**2
    print(f"`strainwave verify` of the reference parts, {repeats} fresh processes "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores):")
    print("  exit codes: " + ", ".join(str(r[3]) for r in runs))
    print("  wall time: " + ", ".join(f"{r[0]:.1f} s" for r in runs)
          + f" (median {statistics.median(r[0] for r in runs):.1f} s; target <= 20 s)")
    print("  CPU time:  " + ", ".join(f"{r[1]:.1f} s" for r in runs)
          + f" (median {statistics.median(r[1] for r in runs):.1f} s)")
    print(f"  peak memory (max RSS of a process): {peak:.2f} GiB")
    print("  stages after the files are opened and the design solved (wall time, run by run):")
    for name in dict.fromkeys(stage for run in runs for stage in run[2]):
        times = "  ".join(f"{run[2].get(name, math.nan):6.2f}" for run in runs)
        print(f"    {times} s  {name}")


if __name__ == "__main__":
    arguments = sys.argv[1:]
    folder = Path(arguments.pop(0)) if arguments and not arguments[0].isdigit() else None
    main(folder, int(arguments[0]) if arguments else 2)
