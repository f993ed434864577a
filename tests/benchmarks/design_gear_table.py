"""The README's table of `strainwave design` over the seeded gear set (issue 12).

Run: python tests/benchmarks/design_gear_table.py [INDEX ...]
For each gear of tests/design_gear_set.py (or the given indices): `strainwave design` as a
fresh process (--json), then `strainwave build` of the written file as a fresh process, and
the verdict of every check in its report.json. Prints one Markdown row per gear and the
success rate: a gear succeeds when design exits 0 and build exits 0 with every check passing.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from design_gear_set import GEARS, overrides  # noqa: E402

_CLI = [sys.executable, "-m", "strainwave.export.cli"]


def one_gear(gear) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        design_file = Path(folder) / "designed.toml"
        started = time.perf_counter()
        design = subprocess.run([*_CLI, "design", *overrides(gear), "--json", "--output",
                                 str(design_file)], capture_output=True, text=True)
        row = {"gear": gear, "design_s": time.perf_counter() - started,
               "design_exit": design.returncode}
        row["report"] = json.loads(design.stdout) if design.stdout.strip() else None
        if design.returncode != 0:
            row["why"] = design.stderr.strip().splitlines()[-1] if design.stderr else "?"
            return row
        started = time.perf_counter()
        build = subprocess.run([*_CLI, "build", str(design_file), "--out",
                                str(Path(folder) / "out")], capture_output=True, text=True)
        row.update(build_s=time.perf_counter() - started, build_exit=build.returncode)
        if build.returncode == 0:
            checks = json.loads((Path(folder) / "out" / "report.json").read_text())["checks"]
            failed = [c["name"] for c in checks if not c["passed"]]
            row.update(checks=len(checks), failed=failed)
        else:
            row["why"] = build.stderr.strip().splitlines()[-1] if build.stderr else "?"
    return row


def _line(row: dict) -> str:
    module, teeth, law = row["gear"]
    ok = row.get("build_exit") == 0 and not row.get("failed", ["?"])
    report = row["report"] or {}
    figures = report.get("figures", {})
    p = figures.get("proportions") or {}
    chosen = report.get("chosen", {})
    cells = [f"{module:g}", str(teeth), law, "yes" if ok else "NO: " + row.get("why", str(
             row.get("failed"))), f"{row['design_s']:.0f} + {row.get('build_s', 0):.0f}"]
    if report.get("success"):
        cells += [f"{chosen['deformation_coefficient']:.4f}",
                  f"{chosen['backlash_allowance_mm'] * 1e3:.2f}",
                  f"{figures['backlash_min_um']:.3f} / {figures['backlash_max_um']:.3f}",
                  str(figures["teeth_in_mesh"]),
                  f"{p['whole_depth']:.2f} / {p['addendum']:.2f}", f"{p['thickness_ratio']:.2f}",
                  f"{p['convex_radius']:.2f} / {p['concave_radius']:.2f}",
                  f"{p['pressure_angle_deg']:.1f}"]
    else:
        cells += ["-"] * 8
    return "| " + " | ".join(cells) + " |"


def main(indices: list[int]) -> None:
    print("| m (mm) | z1 | law | every check passes | design + build (s) | kappa | allowance "
          "(um) | backlash min / max (um) | teeth in mesh | h / h_a (m) | thickness ratio | "
          "rho_a / rho_f (m) | delta_L (deg) |")
    print("|" + "---|" * 13)
    good = 0
    for index in indices:
        row = one_gear(GEARS[index])
        good += row.get("build_exit") == 0 and not row.get("failed", ["?"])
        print(_line(row), flush=True)
    print(f"\nsuccess: {good} of {len(indices)} gears")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or list(range(len(GEARS))))
