"""Benchmark: `strainwave analyze` for the reference gear as a whole process (target < 5 s).

Run: python tests/benchmarks/bench_analyze.py
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time


def run(*extra: str, repeats: int = 3) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "strainwave.export.cli", "analyze", *extra],
                       capture_output=True, check=True)
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    t = run("--json")
    print(f"strainwave analyze --json: median {statistics.median(t):.2f} s, max {max(t):.2f} s "
          "(target < 5 s)")
    with tempfile.TemporaryDirectory() as folder:
        t = run("--json", "--plots", folder)
    print(f"strainwave analyze --json --plots DIR: median {statistics.median(t):.2f} s, "
          f"max {max(t):.2f} s")


if __name__ == "__main__":
    main()
