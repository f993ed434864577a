"""What the sweep tests share: the small grid of the 1-worker / 2-workers / Dask comparisons,
a sweep run into a folder, and a results table without its seconds column."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from cli_runner import run_cli

__all__ = ["GRID", "sweep_into", "without_seconds"]

#: 12 designs of the reference tooth (in mm, as the paper gives it: the preset's tooth in
#: modules would scale with gear.module) at 300 profile samples (a quarter of the default), 3 of
#: them ok; refused: 2 by the solver (deformation coefficient 0.95: no dual conjugation), 1 by
#: the flank fit (module 0.3175 mm at 1.01: the CED-2 convex piece is empty) and 6 by the
#: design loader (z2 - z1 odd).
GRID = """
stages = ["solve", "analyze"]
[fixed]
"tooth.unit" = "mm"
"solver.profile_samples" = 300
"solver.angle_grid_points" = 361
[grid]
"gear.module" = [0.3, 0.3175]
"wave_generator.deformation_coefficient" = [0.95, 1.0, 1.01]
teeth = [{"gear.flexspline_teeth" = 160, "gear.circular_spline_teeth" = 162},
         {"gear.flexspline_teeth" = 160, "gear.circular_spline_teeth" = 163}]
"""


def sweep_into(folder: Path, text: str, *args: str):
    """Write the sweep file ``folder/<name>.toml`` (name: the folder's) and run it into
    ``folder/out`` with ``args``; returns (sweep file, out folder, run), the run passed."""
    path = folder / f"{folder.name.rstrip('0123456789') or 'sweep'}.toml"
    path.write_text(text, encoding="utf-8")
    done = run_cli("sweep", path, "--out", folder / "out", *args)
    assert done.returncode == 0, done.stderr
    return path, folder / "out", done


def without_seconds(text: str) -> list[list[str]]:
    rows = list(csv.reader(io.StringIO(text)))
    k = rows[0].index("seconds")
    return [row[:k] + row[k + 1:] for row in rows]
