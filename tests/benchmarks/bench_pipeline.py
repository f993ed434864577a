"""Benchmark: the whole `strainwave build` of the reference gear, as a user runs it.

Run: python tests/benchmarks/bench_pipeline.py [REPEATS]
Each run is a fresh process writing into a new folder (target: < 60 s on this machine).
Prints the wall time of every run, the peak memory of the process, and the median time of
every stage from the build's own build.log.
"""

from __future__ import annotations

import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_LINE = re.compile(r"^\s*([\d.]+) s  (.+)$")


def one_run() -> tuple[float, dict[str, float]]:
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "reference"
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--out",
                        str(out)], capture_output=True, check=True)
        seconds = time.perf_counter() - started
        stages = {}
        for line in (out / "build.log").read_text().splitlines():
            match = _LINE.match(line)
            if match:
                stages[match[2]] = float(match[1])
    return seconds, stages


def main(repeats: int = 2) -> None:
    runs = [one_run() for _ in range(repeats)]
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024**2
    print(f"`strainwave build` of the reference gear, {repeats} fresh processes:")
    print("  wall time: " + ", ".join(f"{s:.1f} s" for s, _ in runs)
          + f" (median {statistics.median(s for s, _ in runs):.1f} s; target < 60 s)")
    print(f"  peak memory (max RSS of a build process): {peak:.2f} GiB")
    print("  stages (median of the runs, from build.log):")
    for stage in runs[0][1]:
        values = [r[1].get(stage, float("nan")) for r in runs]
        print(f"    {statistics.median(values):6.2f} s  {stage}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
