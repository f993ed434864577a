"""The seeded set of gears that `strainwave design` is accepted on (issue 12).

Module 0.1 to 1.0 mm, z1 60 to 400 (z2 = z1 + 2), both wave-generator laws: the four corners
of that range, the gear of the small-reducer preset and ten gears drawn with a fixed seed
(module log-uniform, to 0.01 mm; z1 even).
``DEFAULT_RUN`` names the two that the default test run designs with a short search and
builds, every check of report.json passing; tests/test_design_gears.py designs and builds all
of them under ``-m slow`` and tests/benchmarks/design_gear_table.py prints the README's table.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GEARS", "DEFAULT_RUN", "overrides"]


def _drawn(count: int, seed: int = 12) -> list[tuple[float, int, str]]:
    rng = np.random.default_rng(seed)
    gears = []
    for i in range(count):
        module = float(np.round(10 ** rng.uniform(-1.0, 0.0), 2))
        teeth = int(rng.integers(30, 201)) * 2
        gears.append((module, teeth, ("ellipse", "cosine")[i % 2]))
    return gears


#: (module mm, z1, law): the corners, the small-reducer preset's gear, ten drawn.
GEARS: tuple[tuple[float, int, str], ...] = (
    (0.1, 60, "cosine"), (1.0, 60, "ellipse"), (0.1, 400, "ellipse"), (1.0, 400, "cosine"),
    (0.2, 100, "ellipse"), *_drawn(10))

#: The two gears the default run designs and builds, {index into GEARS: teeth the search
#: judges}: the cheapest of the set to design and build (few teeth, small modules; measured
#: 9 and 8 s a build, 15 and 12 s of CPU, at a load of 3 on 2 cores, where m 0.79 z1 98 and
#: m 0.26 z1 148 took 17 and 15 s), one per law:
#: m 0.2, z1 100, ellipse (a tooth near the paper's meets the criteria within 10 teeth) and
#: m 0.35, z1 60, cosine (100 teeth, 4 s: the short, wide-arc start of 60-tooth gears; 80 do
#: not meet them yet).
DEFAULT_RUN: dict[int, int] = {4: 10, 12: 100}


def overrides(gear: tuple[float, int, str]) -> list[str]:
    """``--set`` arguments of a gear."""
    module, teeth, law = gear
    return ["--set", f"gear.module={module}", "--set", f"gear.flexspline_teeth={teeth}",
            "--set", f"gear.circular_spline_teeth={teeth + 2}",
            "--set", f"wave_generator.law={law}"]
