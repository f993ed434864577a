"""`strainwave verify` and the exit codes through whole runs (slow: each is a whole
`strainwave verify` or `strainwave build`, 10 s or more), and the bad files that take seconds
to make, at the level of their checks. tests/test_verify.py has the cheap controls.

The command runs twice: on the reference build's folder (every check passes, --json,
--junit; shared by the tests of the good files) and on that folder with a CS built 5 um too
thick and the good assembly.step (exit 3; the printed summary and the JUnit file name the
failing checks, the tooth and the figure: flank, tip, the files' own interference, the STL
and the assembly's CS against that STEP). Every other bad file is checked with the checks of
its own file: the CS 5 um too thick, an FS with 159 teeth, a STEP file with two solids, an
FS of another design (module 0.32).
`strainwave build` of a design that fails a check writes every file and exits 3, or 0 with
--no-fail-on-check.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from bad_parts import (checks_of, failed, in_memory_part, parts_folder, reference_figures,
                       stray_cube, without_tooth_zero, write_offset_circular_spline,
                       write_other_flexspline)
from cli_runner import run_cli
from junit_schema import validate_junit

from strainwave.cad.check import CheckSettings, interference_sweep
from strainwave.cad.file_geometry import UM, sweep_file_sections
from strainwave.cad.params import CheckParams, ExportParams
from strainwave.profiles import REFERENCE_GEAR

pytestmark = pytest.mark.slow

GEAR = REFERENCE_GEAR
CS_FLANK = ("flank of every tooth against the conjugate profile (the exact principle's "
            "active CTP)")


@pytest.fixture(scope="module")
def reference():
    """(design, layout, DesignFigures) of the reference design."""
    return reference_figures()


@pytest.fixture(scope="module")
def good_run(reference_build, tmp_path_factory):
    """`strainwave verify --json --junit` on the reference build's folder, once:
    (completed process, its JSON, the validated JUnit file)."""
    junit = tmp_path_factory.mktemp("verify-good") / "verify.xml"
    done = run_cli("verify", "--parts", reference_build[0], "--json", "--junit", junit)
    assert done.returncode == 0, done.stderr[-2000:]
    return done, json.loads(done.stdout), validate_junit(junit)


@pytest.fixture(scope="module")
def good_steps(reference_build) -> dict:
    from strainwave.cad.part_files import read_step

    return {part: read_step(reference_build[0] / f"{part}.step")
            for part in ("flexspline", "circular_spline")}


@pytest.fixture(scope="module")
def thick_cs_file(tmp_path_factory) -> Path:
    """The reference CS built with circular_spline.flank_offset = -0.005 (5 um too thick),
    written once."""
    return write_offset_circular_spline(tmp_path_factory.mktemp("thick-cs")
                                        / "circular_spline.step")


@pytest.fixture(scope="module")
def thick_cs(thick_cs_file, reference):
    """Its checks against the nominal design, and its section."""
    return checks_of("circular_spline", thick_cs_file, reference[2])


# -- the whole command -----------------------------------------------------------------------

def test_the_reference_parts_verify_clean(good_run, reference_build):
    _, data, junit = good_run
    assert data["passed"] and not data["failed"]
    names = [c["name"] for c in data["checks"]]
    assert len(names) == len(set(names)) == 25
    assert all(c["passed"] for c in data["checks"])
    figure = {c["name"]: c for c in data["checks"]}
    assert figure["flexspline.step: teeth counted on the section at z = 4.0640 mm"]["value"] \
        == 160
    assert figure["circular_spline.step: teeth counted on the section at z = 4.0640 mm"][
        "value"] == 162
    # The two-arc fit's residual against the CTP.
    assert 0.01 < figure[f"circular_spline.step: {CS_FLANK}"]["value"] < 0.2
    # The sweep on the files' sections (40 distinct of 720 angles) finds what the build's
    # check found on the design's sections over all 720.
    report = json.loads((reference_build[0] / "report.json").read_text())
    build_clearance = min(report["interference"]["min_clearance_um"])
    sweep = data["figures"]["interference"]
    assert (sweep["angles"], sweep["distinct_angles"]) == (720, 40)
    assert sweep["min_clearance_um"] == pytest.approx(build_clearance, abs=1e-2)
    assert data["tolerances_um"] == {"radius": 1.0, "face_width": 1.0, "flank": 1.0,
                                     "stl_rounding": 0.005}
    assert junit.failures == [] and junit.passes == names


def test_verify_exits_3_on_a_cs_5um_too_thick(tmp_path, reference_build, thick_cs_file):
    folder = parts_folder(reference_build[0], tmp_path / "parts", assembly=True,
                          circular_spline_step=thick_cs_file)
    junit = tmp_path / "verify.xml"
    done = run_cli("verify", "--parts", folder, "--junit", junit)
    assert done.returncode == 3, done.stderr[-2000:]
    lines = done.stdout.splitlines()
    # A failing check's line, "FAIL  name: figure rule limit unit", and its detail below.
    fails = {line.split("FAIL  ", 1)[1].rsplit(": ", 1)[0]: lines[i + 1].strip()
             for i, line in enumerate(lines) if line.startswith("  FAIL  ")}
    flank = fails[f"circular_spline.step: {CS_FLANK}"]
    assert "CS tooth" in flank and "material added" in flank
    sweep = fails["interference: the files' teeth over one WG turn (2D sweep on their "
                  "sections)"]
    assert "FS tooth" in sweep and "against CS tooth" in sweep
    assert "circular_spline.step: tip radius of every tooth" in fails
    # The good assembly's CS is not this one.
    assert "volume" in fails["assembly.step: its circular_spline is the solid of "
                             "circular_spline.step"]
    result = validate_junit(junit)
    assert sorted(result.failures) == sorted(fails)
    # The good STL against the thick STEP fails too.
    assert len(result.passes) + len(fails) == 25
    assert f"verify: {len(result.passes)} of 25 checks pass" in done.stdout


# -- bad files that take seconds to make, at the level of their checks ----------------------

def test_a_circular_spline_with_its_flank_5um_off(thick_cs):
    checks, cut = thick_cs
    flank = checks[CS_FLANK]
    assert not flank.passed
    assert 4.9 < flank.value < 5.2                  # 5 um, less the fit's 0.1 um
    assert "CS tooth" in flank.detail and "material added" in flank.detail
    # Every tooth carries it: the smallest deviation is 5 um too.
    assert np.min(cut.deviation.worst) > 4.8 * UM
    assert not checks["tip radius of every tooth"].passed        # the tip arc moves too
    assert {"solids in the file", "the solid is valid (OCCT BRepCheck)", "lengths in mm",
            "root radius of every tooth", "face width of every tooth"} <= (
        set(checks) - failed(checks))


def test_the_sweep_on_the_files_sections_matches_the_designs_and_sees_a_5um_thicker_cs(
        good_steps, thick_cs, reference):
    """At the 4 distinct of 8 WG angles: the files' sections clear as the design's own do
    (to 0.01 um: the files' edges are sampled every 5 um, whose chords sag 0.006 um on the
    0.5 mm tip arcs), the CS 5 um too thick overlaps by 5 um."""
    design, layout, expected = reference
    settings = CheckSettings.of(CheckParams(angles=8), ExportParams())
    own = interference_sweep(layout, settings)
    fs_loop = checks_of("flexspline", good_steps["flexspline"], expected)[1].loop
    good_cs = checks_of("circular_spline", good_steps["circular_spline"], expected)
    for name, (_, cut), low, high in (("good", good_cs, -0.11, 0.0),
                                      ("5 um thicker", thick_cs, -5.2, -4.9)):
        outer = max(np.hypot(*loop.T).max() for loop in cut.section.loops)
        assert math.isclose(outer, 33.6071195, abs_tol=1e-6)
        sweep = sweep_file_sections(GEAR, settings, fs_loop, cut.loop, outer, 0, 0)
        assert len(sweep.angles) == 4
        assert low < sweep.min_clearance.min() / UM < high, name
        if name == "good":
            assert np.allclose(sweep.min_clearance, own.min_clearance[:4], rtol=0.0,
                               atol=1e-2 * UM)


def test_a_flexspline_with_159_teeth(good_steps, reference):
    checks, _ = checks_of("flexspline", in_memory_part(
        Path("flexspline.step"), without_tooth_zero(good_steps["flexspline"].solids[0])),
        reference[2])
    count = next(c for name, c in checks.items() if name.startswith("teeth counted"))
    assert count.value == 159 and not count.passed
    tip = checks["tip radius of every tooth"]
    assert not tip.passed and "FS tooth 0:" in tip.detail      # the tooth that is gone
    width = checks["face width of every tooth"]
    assert not width.passed and "FS tooth 0: no material on its centre line" in width.detail
    assert width.value == pytest.approx(8128.0)                 # all of it missing, in um
    assert checks["solids in the file"].passed and checks["root radius of every tooth"].passed


def test_a_flexspline_of_another_design(tmp_path, reference):
    checks, _ = checks_of("flexspline", write_other_flexspline(tmp_path / "flexspline.step"),
                          reference[2])
    # m 0.32 instead of 0.3175: the pitch radius is 0.2 mm larger, and the reference tooth,
    # given in modules, scales with the module: the tip circle is 201.5 um larger.
    from strainwave.cad.params import flexspline_tip_radius
    from strainwave.export.design import load_design
    from strainwave.profiles import REFERENCE_GEAR

    other = load_design(overrides=["gear.module=0.32"]).gear
    larger_um = (flexspline_tip_radius(other) - flexspline_tip_radius(REFERENCE_GEAR)) * 1e3
    assert larger_um == pytest.approx(201.5, abs=0.1)
    tip = checks["tip radius of every tooth"]
    assert not tip.passed and tip.value == pytest.approx(larger_um, abs=0.5)
    said = re.search(r"\(([+-][0-9.]+) um\)", tip.detail)
    assert said and float(said[1]) == pytest.approx(larger_um, abs=0.5), tip.detail
    assert not checks["root radius of every tooth"].passed
    assert not checks["flank of every tooth against the DCA profile"].passed
    assert not checks["face width of every tooth"].passed      # 0.16 d, d = 51.2 mm
    assert checks["solids in the file"].passed
    assert checks["teeth counted on the section at z = 4.0960 mm"].passed   # 160 as well


def test_a_step_file_with_two_solids(good_steps, reference):
    checks, _ = checks_of("flexspline", in_memory_part(
        Path("flexspline.step"), good_steps["flexspline"].solids[0], stray_cube()),
        reference[2])
    solids = checks["solids in the file"]
    assert solids.value == 2 and not solids.passed
    assert "the checks below use the largest, solid 1" in solids.detail
    assert failed(checks) == {"solids in the file"}


# -- build -----------------------------------------------------------------------------------

def test_build_that_fails_a_check_writes_everything_and_exits_3(tmp_path):
    args = ["build", "--set", "circular_spline.flank_offset=-0.005", "--set", "check.angles=8"]
    junit = tmp_path / "build.xml"
    done = run_cli(*args, "--out", tmp_path / "failing", "--junit", junit)
    assert done.returncode == 3, done.stderr[-2000:]
    report = json.loads((tmp_path / "failing" / "report.json").read_text())
    failing = [c["name"] for c in report["checks"] if not c["passed"]]
    assert any(name.startswith("interference") for name in failing)
    assert sorted(validate_junit(junit).failures) == sorted(failing)
    assert "FAIL  interference" in done.stdout
    again = run_cli(*args, "--out", tmp_path / "tolerant", "--no-fail-on-check")
    assert again.returncode == 0, again.stderr[-2000:]
    assert (tmp_path / "tolerant" / "report.json").read_bytes() == (
        tmp_path / "failing" / "report.json").read_bytes()
