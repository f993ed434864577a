"""Bad design input through the whole command line: every case exits with code 2 and one
line on stderr that names the key and the value, without a traceback, and leaves the output
folder of a previous run exactly as it was (no staging folder beside it either).

The cases run in-process (:func:`strainwave.export.cli.main`); stderr holding the error line
only also proves that the refusal comes before the CAD kernel is loaded (the build prints a
progress line for every stage from "loading the CAD kernel" on). A few run the installed
``strainwave`` console script as a real process, so the entry point is tested as a user runs
it.
"""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import NamedTuple

import pytest
from cli_runner import console_script, run_cli


class Case(NamedTuple):
    id: str
    toml: str | None        # the design file's text; None: no file (the reference preset)
    sets: tuple[str, ...]   # --set KEY=VALUE arguments
    named: str              # what the error line must say: the key and its value
    command: str = "build"


CASES = [
    # Keys and types
    Case("unknown-key", '[tooth]\ncolour = "red"\n', (), "tooth.colour = 'red'"),
    Case("unknown-section", '[paint]\ncolour = "red"\n', (), "paint = {'colour': 'red'}"),
    Case("section-not-a-table", "wave_generator = 3\n", (), "wave_generator = 3"),
    Case("string-for-a-number", '[tooth]\naddendum = "0.19"\n', (), "tooth.addendum = '0.19'"),
    Case("bool-for-a-count", "[gear]\nflexspline_teeth = true\n", (),
         "gear.flexspline_teeth = True"),
    Case("float-for-a-count", "[circular_spline]\nbolt_holes = 12.0\n", (),
         "circular_spline.bolt_holes = 12.0"),
    Case("infinite-module", "[gear]\nmodule = inf\n", (), "gear.module = inf"),
    Case("name-dot-dot", 'name = ".."\n', (), "name = '..'"),
    # Lengths and the tooth
    Case("negative-length", "[tooth]\nconvex_radius = -0.6\n", (),
         "tooth.convex_radius = -0.6 mm"),
    Case("zero-length", "[flexspline]\nface_width = 0\n", (), "flexspline.face_width = 0 mm"),
    Case("pressure-angle-95", "[tooth]\npressure_angle_deg = 95\n", (),
         "tooth.pressure_angle_deg = 95 deg"),
    Case("arcs-not-tangent", "[tooth]\nconcave_shift = 0.11\nconcave_offset = 0.3214\n", (),
         "tooth.concave_offset = 0.3214 mm"),
    Case("half-a-concave-centre", "[tooth]\nconcave_shift = 0.11\n", (),
         "tooth.concave_shift = 0.11 mm"),
    Case("tooth-wider-than-the-pitch", "[gear]\nmodule = 0.195\n[tooth]\nunit = \"mm\"\n", (),
         "tooth.concave_radius = 0.65 mm"),
    Case("teeth-overlap-at-the-root",
         "[gear]\nmodule = 0.21\nflexspline_teeth = 20\ncircular_spline_teeth = 22\n"
         "[wave_generator]\ndeformation_coefficient = 0.5\n", (), "gear.flexspline_teeth = 20"),
    Case("whole-depth-in-the-wrong-unit", "[tooth]\nwhole_depth = 4.85\n", (),
         "tooth.whole_depth = 4.85 mm"),
    # Counts and the wave generator
    Case("odd-tooth-difference", "[gear]\ncircular_spline_teeth = 163\n", (),
         "gear.circular_spline_teeth = 163"),
    Case("too-many-teeth", "[gear]\nflexspline_teeth = 5000\ncircular_spline_teeth = 5002\n",
         (), "gear.flexspline_teeth = 5000"),
    Case("too-few-samples", "[solver]\nprofile_samples = 10\n", (),
         "solver.profile_samples = 10"),
    Case("no-deformation", "[wave_generator]\ndeformation_coefficient = 0.0\n", (),
         "wave_generator.deformation_coefficient = 0"),
    Case("deformation-over-10-percent", "[wave_generator]\ndeformation_coefficient = 8.0\n",
         (), "wave_generator.deformation_coefficient = 8"),
    Case("unknown-law", '[wave_generator]\nlaw = "sine"\n', (), "wave_generator.law = 'sine'"),
    # Parts and export
    Case("unknown-shape", '[flexspline]\nshape = "cone"\n', (), "flexspline.shape = 'cone'"),
    Case("outer-diameter-inside-the-root", "[circular_spline]\nouter_diameter = 40.0\n", (),
         "circular_spline.outer_diameter = 40 mm"),
    Case("bolt-holes-overlap-each-other", "[circular_spline]\nbolt_holes = 100\n", (),
         "circular_spline.bolt_holes = 100"),
    Case("bolt-holes-cut-the-tooth-spaces",
         "[circular_spline]\nbolt_holes = 12\nbolt_circle_diameter = 52.5\n", (),
         "circular_spline.bolt_circle_diameter = 52.5 mm"),
    Case("stl-tolerance-too-coarse", "[export]\nstl_tolerance = 0.5\n", (),
         "export.stl_tolerance = 0.5 mm"),
    # Only the solved flank can tell these (refused after the solve, before the kernel).
    Case("cs-root-inside-the-fs-tip", "[circular_spline]\nroot_radius = 20.0\n", (),
         "circular_spline.root_radius = 20 mm"),
    Case("cs-tip-past-the-flank", None, ("circular_spline.tip_radius=30",),
         "circular_spline.tip_radius = 30 mm"),
    # --set values
    Case("set-a-word-for-a-number", None, ("tooth.addendum=big",), "tooth.addendum = 'big'"),
    Case("set-unknown-key", None, ("flexspline.colour=red",), "flexspline.colour=red"),
    Case("set-fewer-cs-teeth", None, ("gear.circular_spline_teeth=158",),
         "gear.circular_spline_teeth = 158"),
    Case("set-on-a-good-file", "[gear]\nmodule = 0.3175\n",
         ("export.stl_angular_tolerance_deg=90",), "export.stl_angular_tolerance_deg = 90 deg"),
    # Other commands
    Case("check-tolerance-too-large", None, ("check.tolerance=0.5",),
         "check.tolerance = 0.5 mm", "check"),
    Case("check-no-angles", "[check]\nangles = 0\n", (), "check.angles = 0", "check"),
    Case("check-unknown-principle", None, ('check.principle="fuzzy"',),
         "check.principle = 'fuzzy'", "check"),
    Case("solve-convex-arc-misses-the-tip", None, ("tooth.convex_shift=0.5",),
         "tooth.convex_shift = 0.5 mm", "solve"),
    Case("solve-float-grid", "[solver]\nangle_grid_points = 1441.0\n", (),
         "solver.angle_grid_points = 1441.0", "solve"),
    Case("analyze-grid-too-big", None, ("solver.profile_samples=100000000",),
         "solver.profile_samples = 100000000", "analyze"),
    Case("analyze-flank-offset", None, ("circular_spline.flank_offset=0.5",),
         "circular_spline.flank_offset = 0.5 mm", "analyze"),
]


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every path under ``folder`` (hidden ones too) with its bytes (None for folders)."""
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _arguments(tmp_path: Path, case: Case) -> list[str]:
    previous = tmp_path / "previous"
    previous.mkdir()
    (previous / "sentinel.txt").write_bytes(b"from a previous run\n")
    (previous / "flexspline.step").write_bytes(b"ISO-10303-21; not really\n")
    args = [case.command]
    if case.toml is not None:
        (tmp_path / "bad.toml").write_text(case.toml, encoding="utf-8")
        args.append("bad.toml")
    for text in case.sets:
        args += ["--set", text]
    if case.command == "build":
        args += ["--out", "previous"]
    return args


def _refused_in_one_line(done, case: Case) -> None:
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stdout + done.stderr
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("strainwave: error: "), lines[0]
    assert case.named in lines[0], lines[0]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_refused_in_one_line_and_writes_nothing(tmp_path, case):
    args = _arguments(tmp_path, case)
    before = _snapshot(tmp_path)
    _refused_in_one_line(run_cli(*args, cwd=tmp_path), case)
    assert _snapshot(tmp_path) == before


#: One case per command kind, run through the installed console script.
_PROCESS_CASES = ("unknown-key", "cs-tip-past-the-flank", "check-no-angles",
                  "solve-convex-arc-misses-the-tip")


@pytest.mark.parametrize("case", [c for c in CASES if c.id in _PROCESS_CASES],
                         ids=list(_PROCESS_CASES))
def test_the_console_script_refuses_in_one_line(tmp_path, case):
    args = _arguments(tmp_path, case)
    before = _snapshot(tmp_path)
    done = subprocess.run([str(console_script()), *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    _refused_in_one_line(done, case)
    assert _snapshot(tmp_path) == before
