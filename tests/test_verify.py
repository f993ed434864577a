"""`strainwave verify`: the reference build's part files verify clean, and each bad file is
caught with a message that names the file, the tooth and the figure.

The bad files are made cheaply from the session's reference build (tests/conftest.py):
edited where that is possible (an STL scaled by 1.001, a truncated STEP, two solids in one
STEP, one FS tooth cut away: 159 teeth) and built only where it is not (a CS whose flank is
offset 5 um, an FS of another design, module 0.32). Each is checked here file by file, at
the level of :mod:`strainwave.export.file_checks` (a few seconds each); the whole command
runs on the good folder, on one bad folder (exit 3, the JUnit file) and on the unreadable
file (exit 2). tests/test_verify_slow.py runs the command on every bad folder.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from bad_parts import (parts_folder, write_offset_circular_spline, write_other_flexspline,
                       write_scaled_stl, write_truncated, write_two_solids,
                       write_without_tooth_zero)
from cli_runner import run_cli
from junit_schema import validate_junit

from strainwave.export.design import load_design
from strainwave.export.file_checks import (UM, VerifyTolerances, design_figures, step_checks,
                                           stl_checks)
from strainwave.profiles import REFERENCE_GEAR

GEAR = REFERENCE_GEAR


# -- fixtures --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def good(reference_build) -> Path:
    return reference_build[0]


@pytest.fixture(scope="module")
def expected():
    return design_figures(load_design())


def checks_of(part: str, step, expected) -> tuple[dict, object]:
    """The STEP checks of one file (a path or a read StepPart) by name, and its section."""
    from strainwave.cad.part_files import read_step

    found: list = []
    figures: dict = {}
    step = read_step(step) if isinstance(step, Path) else step
    cut = step_checks(part, step, expected, VerifyTolerances(), found, figures)
    # Whatever the file, --json can print it (no inf, no NaN).
    json.dumps([c.as_dict() for c in found] + [figures], allow_nan=False)
    return {c.name.split(": ", 1)[1]: c for c in found}, cut


def failed(checks: dict) -> set[str]:
    return {name for name, c in checks.items() if not c.passed}


@pytest.fixture(scope="module")
def good_steps(good) -> dict:
    """The reference build's STEP files, read once: {part: StepPart}."""
    from strainwave.cad.part_files import read_step

    return {part: read_step(good / f"{part}.step") for part in ("flexspline", "circular_spline")}


@pytest.fixture(scope="module")
def good_fs(good_steps, expected):
    return checks_of("flexspline", good_steps["flexspline"], expected)


@pytest.fixture(scope="module")
def offset_cs(tmp_path_factory):
    """The CS built 5 um too thick (circular_spline.flank_offset = -0.005), read back."""
    from strainwave.cad.part_files import read_step

    path = tmp_path_factory.mktemp("offset-cs") / "circular_spline.step"
    return read_step(write_offset_circular_spline(path))


# -- the good files --------------------------------------------------------------------------

def test_reference_parts_verify_clean(good, tmp_path, reference_build):
    junit = tmp_path / "verify.xml"
    done = run_cli("verify", "--parts", good, "--json", "--junit", junit)
    assert done.returncode == 0, done.stderr[-2000:]
    data = json.loads(done.stdout)
    assert data["passed"] and not data["failed"]
    names = [c["name"] for c in data["checks"]]
    assert len(names) == len(set(names)) == 25
    assert all(c["passed"] for c in data["checks"])
    # The figures the README states for the built files, measured here on the files.
    figure = {c["name"]: c for c in data["checks"]}
    assert figure["flexspline.step: teeth counted on the section at z = 4.0640 mm"]["value"] \
        == 160
    assert figure["circular_spline.step: teeth counted on the section at z = 4.0640 mm"][
        "value"] == 162
    cs_flank = next(c for c in data["checks"] if c["name"].startswith(
        "circular_spline.step: flank"))
    assert 0.01 < cs_flank["value"] < 0.2          # the arc fit's residual against the CTP
    # The sweep on the files' sections finds what the build's check found on its sections.
    report = json.loads((good / "report.json").read_text())
    build_clearance = min(report["interference"]["min_clearance_um"])
    assert data["figures"]["interference"]["min_clearance_um"] == pytest.approx(
        build_clearance, abs=1e-3)
    report_junit = validate_junit(junit)
    assert report_junit.failures == [] and len(report_junit.passes) == 25


# -- each bad file, file by file -------------------------------------------------------------

def test_circular_spline_with_its_flank_5um_off(offset_cs, expected):
    checks, cut = checks_of("circular_spline", offset_cs, expected)
    flank = checks["flank of every tooth against the conjugate profile (the exact principle's "
                   "active CTP)"]
    assert not flank.passed
    assert 4.9 < flank.value < 5.2                  # 5 um, less the fit's 0.1 um
    assert "CS tooth" in flank.detail and "material added" in flank.detail
    # Every tooth carries it: the smallest deviation is 5 um too.
    assert np.min(cut.deviation.worst) > 4.8 * UM
    assert {"solids in the file", "the solid is valid (OCCT BRepCheck)", "lengths in mm",
            "root radius of every tooth", "face width of every tooth"} <= (
        set(checks) - failed(checks))


def test_flexspline_with_159_teeth(tmp_path, good_steps, expected):
    checks, _ = checks_of("flexspline", write_without_tooth_zero(
        good_steps["flexspline"].solids[0], tmp_path / "flexspline.step"), expected)
    count = next(c for name, c in checks.items() if name.startswith("teeth counted"))
    assert count.value == 159 and not count.passed
    tip = checks["tip radius of every tooth"]
    assert not tip.passed and "FS tooth 0:" in tip.detail      # the tooth that is gone
    width = checks["face width of every tooth"]
    assert not width.passed and "FS tooth 0: no material on its centre line" in width.detail
    assert width.value == pytest.approx(8128.0)                 # all of it missing, in um
    assert checks["solids in the file"].passed and checks["root radius of every tooth"].passed


def test_flexspline_of_another_design(tmp_path, expected):
    checks, _ = checks_of("flexspline", write_other_flexspline(tmp_path / "flexspline.step"),
                          expected)
    # m 0.32 instead of 0.3175: the pitch radius is 0.2 mm larger, the tooth the same.
    tip = checks["tip radius of every tooth"]
    assert not tip.passed and tip.value == pytest.approx(200.0, abs=2.0)
    assert "+199." in tip.detail or "+200." in tip.detail
    assert not checks["flank of every tooth against the DCA profile"].passed
    assert not checks["face width of every tooth"].passed      # 0.16 d, d = 51.2 mm
    assert checks["solids in the file"].passed
    assert checks["teeth counted on the section at z = 4.0960 mm"].passed   # 160 as well


def test_step_file_with_two_solids(tmp_path, good_steps, expected):
    checks, _ = checks_of("flexspline", write_two_solids(good_steps["flexspline"].solids[0],
                                                         tmp_path / "flexspline.step"), expected)
    solids = checks["solids in the file"]
    assert solids.value == 2 and not solids.passed
    assert "the checks below use the largest" in solids.detail
    assert failed(checks) == {"solids in the file"}


def test_scaled_stl(tmp_path, good, good_steps, good_fs, expected):
    from strainwave.cad.part_files import read_stl

    stl = read_stl(write_scaled_stl(good / "flexspline.stl", tmp_path / "flexspline.stl"))
    found: list = []
    stl_checks("flexspline", stl, good_steps["flexspline"], good_fs[1], expected,
               VerifyTolerances(), found, {})
    checks = {c.name.split(": ", 1)[1]: c for c in found}
    section = next(c for name, c in checks.items() if name.startswith("section"))
    # 1.001 x 25.6 mm: 25 um off at the tips.
    assert not section.passed and 24.0 < section.value < 26.0
    assert "FS tooth" in section.detail
    volume = checks["volume against the STEP solid"]
    # 1.001^3 - 1 = +3.0e-03, on top of the good STL's +1.3e-04
    assert not volume.passed and "(+3.13e-03)" in volume.detail
    assert checks["watertight, consistently wound, facing outwards"].passed


def test_stl_checks_pass_on_the_good_stl(good, good_steps, good_fs, expected):
    from strainwave.cad.part_files import read_stl

    found: list = []
    stl_checks("flexspline", read_stl(good / "flexspline.stl"), good_steps["flexspline"],
               good_fs[1], expected, VerifyTolerances(), found, {})
    assert len(found) == 3 and all(c.passed for c in found)
    section = next(c for c in found if "section" in c.name)
    assert 0.2 < section.value <= 1.0        # the facets sag, within the 1 um tolerance


def test_a_box_in_inches_fails_every_gear_check(tmp_path, expected):
    """Not a gear and not in mm: every check that measures teeth fails, nothing raises."""
    from build123d import Box
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_StepModelType, STEPControl_Writer

    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.unit", "INCH")
    try:
        writer.Transfer(Box(10, 10, 10).wrapped, STEPControl_StepModelType.STEPControl_AsIs)
        writer.Write(str(tmp_path / "box.step"))
    finally:
        Interface_Static.SetCVal_s("write.step.unit", "MM")
    checks, _ = checks_of("flexspline", tmp_path / "box.step", expected)
    assert checks["lengths in mm"].detail.lower() == "the file declares inch"
    assert failed(checks) >= {"lengths in mm", "face width of every tooth"}
    assert checks["solids in the file"].passed


# -- the command -----------------------------------------------------------------------------

def test_a_failing_run_exits_3_and_its_junit_lists_the_failures(tmp_path, good):
    folder = parts_folder(good, tmp_path / "parts", flexspline_stl=write_scaled_stl(
        good / "flexspline.stl", tmp_path / "scaled.stl"))
    junit = tmp_path / "out" / "verify.xml"
    done = run_cli("verify", "--parts", folder, "--junit", junit, "--set", "check.angles=24")
    assert done.returncode == 3, done.stderr[-2000:]
    assert "FAIL  flexspline.stl: section at z = 4.0640 mm" in done.stdout
    assert "verify: 21 of 23 checks pass" in done.stdout        # no assembly.step here
    result = validate_junit(junit)
    failing = [line.split("FAIL  ", 1)[1].split(": ", 2) for line in done.stdout.splitlines()
               if "FAIL  " in line]
    assert sorted(result.failures) == sorted(": ".join(f[:2]) for f in failing)
    assert len(result.passes) == 21
    assert result.failures == ["flexspline.stl: section at z = 4.0640 mm within the chordal "
                               "tolerance of the STEP section",
                               "flexspline.stl: volume against the STEP solid"]


def test_a_truncated_step_is_bad_input(tmp_path, good):
    folder = parts_folder(good, tmp_path / "parts", flexspline_step=write_truncated(
        good / "flexspline.step", tmp_path / "cut.step"))
    junit = tmp_path / "verify.xml"
    done = run_cli("verify", "--parts", folder, "--junit", junit)
    assert done.returncode == 2
    lines = [line for line in done.stderr.splitlines() if line.startswith("strainwave")]
    assert lines == [f"strainwave: error: --parts {str(folder)!r}: flexspline.step: not a "
                     "readable STEP file (OCCT's parser stops: "
                     f"{(good / 'flexspline.step').stat().st_size // 2} bytes and no "
                     "END-ISO-10303-21 line at the end: cut short?)"]
    assert "Traceback" not in done.stderr and "ERR" not in done.stderr + done.stdout
    assert not junit.exists() and done.stdout == ""


@pytest.mark.parametrize("case", ["not-a-folder", "missing-stl", "junit-is-a-folder"])
def test_bad_options_are_one_line_and_exit_2(tmp_path, good, case):
    args = ["verify", "--parts", good]
    if case == "not-a-folder":
        args = ["verify", "--parts", good / "report.json"]
    elif case == "missing-stl":
        folder = tmp_path / "parts"
        folder.mkdir()
        for name in ("flexspline.step", "circular_spline.step", "flexspline.stl"):
            os.symlink(good / name, folder / name)
        args = ["verify", "--parts", folder]
    else:
        args += ["--junit", tmp_path]
    done = run_cli(*args)
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1
    message = done.stderr.strip()
    assert {"not-a-folder": "is not a folder", "missing-stl": "circular_spline.stl missing",
            "junit-is-a-folder": "is a folder"}[case] in message


@pytest.mark.parametrize("command", ["verify", "build", "check"])
def test_help_states_the_exit_codes(command):
    done = run_cli(command, "--help")
    assert done.returncode == 0
    text = " ".join(done.stdout.split())
    assert ("Exit codes: 0 every check passes, 3 the run completed but a check failed, 2 bad "
            "input, 130 interrupted.") in text
    assert "--junit FILE" in text
    assert ("--no-fail-on-check" in text) == (command == "build")


def test_the_reference_builds_junit_file_lists_every_check(good):
    """The session's reference build ran with --junit (tests/conftest.py)."""
    report = json.loads((good / "report.json").read_text())
    result = validate_junit(good.parent / "build-junit.xml")
    assert result.failures == []
    assert result.passes == [c["name"] for c in report["checks"]]


def test_sweep_on_the_files_sections_sees_a_5um_thicker_cs(good_steps, good_fs, offset_cs):
    """The interference check's own controls, on a few WG angles: the good sections clear
    (the fit's -0.1 um), the CS 5 um too thick overlaps by 5 um."""
    from strainwave.cad.file_geometry import sweep_file_sections
    from strainwave.cad.part_files import section_loops

    fs = good_fs[1].loop
    angles = np.radians([0.0, 90.0, 170.0])
    for name, step, low, high in (("good", good_steps["circular_spline"], -0.11, 0.0),
                                  ("5 um thicker", offset_cs, -5.2, -4.9)):
        section = section_loops(step.solids[0], 4.064)
        outer = max(np.hypot(*p.T).max() for p in section.loops)
        assert math.isclose(outer, 33.6071195, abs_tol=1e-6)
        sweep = sweep_file_sections(GEAR, "exact", fs, section.loops[section.toothed()], outer,
                                    0, 0, angles)
        assert low < sweep.min_clearance.min() / UM < high, name
