"""Benchmark: `strainwave sweep`, solve + analyze over a 64-design grid (8 modules x 8
pressure angles of the reference gear, default solver sampling), with 1 and 2 local workers.

Run: python tests/benchmarks/bench_sweep.py [--repeats N]

Prints per run: the sweep's own rate (designs evaluated / wall time of its loop, as its
summary line says), the whole process's wall time, the CPU time of the process tree (user +
sys of the sweep and its workers) per design, the ok / refused mix and the load average of
the machine around the run. The machine is shared: the wall-time rates fall with the load of
other processes, the CPU time per design much less, so the last line also gives the rate the
CPU time allows on two idle cores (an estimate, labelled as such).
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GRID = """
stages = ["solve", "analyze"]
[fixed]
"tooth.unit" = "mm"
[grid]
"gear.module" = [0.29, 0.295, 0.3, 0.305, 0.31, 0.3175, 0.32, 0.325]
"tooth.pressure_angle_deg" = [11.6, 11.7, 11.8, 11.9, 12.0, 12.1, 12.2, 12.3]
"""
DESIGNS = 64


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(sweep: Path, workers: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as folder:
        load_before = os.getloadavg()[0]
        cpu = _children_cpu()
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "sweep",
                               str(sweep), "--out", str(Path(folder) / "out"), "--workers",
                               str(workers)], capture_output=True, text=True, check=True)
        wall = time.perf_counter() - start
        cpu = _children_cpu() - cpu
    rate = float(re.search(r"([0-9.]+) designs/s", done.stdout).group(1))
    ok, refused, failed = (int(v) for v in re.search(
        r"(\d+) ok, (\d+) refused, (\d+) failed", done.stdout).groups())
    return {"rate": rate, "wall": wall, "cpu_per_design": cpu / DESIGNS, "ok": ok,
            "refused": refused, "failed": failed, "load": (load_before + os.getloadavg()[0]) / 2}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=2)
    repeats = parser.parse_args().repeats
    with tempfile.TemporaryDirectory() as folder:
        sweep = Path(folder) / "bench.toml"
        sweep.write_text(GRID, encoding="utf-8")
        cpu = []
        for workers in (1, 2):
            runs = [run(sweep, workers) for _ in range(repeats)]
            best = max(runs, key=lambda r: r["rate"])
            rates = ", ".join(f"{r['rate']:.2f}" for r in runs)
            cpu += [r["cpu_per_design"] for r in runs]
            print(f"{workers} worker(s): {statistics.median(r['rate'] for r in runs):.2f} "
                  f"designs/s median, best {best['rate']:.2f} "
                  f"({rates}); process wall time "
                  f"{statistics.median(r['wall'] for r in runs):.1f} s; CPU "
                  f"{statistics.median(r['cpu_per_design'] for r in runs):.3f} s per design; "
                  f"{best['ok']} ok, {best['refused']} refused, {best['failed']} failed; "
                  f"load average {statistics.median(r['load'] for r in runs):.1f} on "
                  f"{os.cpu_count()} cores")
    per_design = statistics.median(cpu)
    print(f"estimate for two idle cores, from the CPU time ({per_design:.3f} s per design, "
          f"start-up and maps included): {2 / per_design:.1f} designs/s with 2 workers")


if __name__ == "__main__":
    main()
