"""``strainwave presets``: the built-in designs."""

from __future__ import annotations

import argparse

NAME = "presets"
HELP = "list the built-in designs"
DESCRIPTION = "List the built-in designs (usable as --preset NAME)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    del parser  # no options


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles import PRESETS

    for name, gear in PRESETS.items():
        print(f"{name}: m = {gear.module} mm, z1 = {gear.flexspline_teeth}, "
              f"z2 = {gear.circular_spline_teeth}, {gear.wave_generator.law} wave generator, "
              f"deformation coefficient {gear.wave_generator.deformation_coefficient}")
    return 0
