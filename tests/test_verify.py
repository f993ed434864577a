"""`strainwave verify`, the cheap part (the default run): the reference build's flexspline
files pass every file check, and the bad files that can be made in memory or in a fraction
of a second are caught with a message that names the file, the tooth and the figure.

Only the flexspline STEP file of the session's reference build (tests/conftest.py) is read
here, once (a few seconds: OCCT's reader, BRepCheck and one section). The controls, at the
level of :mod:`strainwave.export.file_checks`: a solid that crosses itself, a box in inches,
the FS STL scaled by 1.001, with a facet removed and inside out, an assembly.step without its
products; the 2D sweep on the file's FS tooth against the design's CS, and
on that tooth 5 um higher; the command refuses a truncated STEP and bad options (exit 2, one
line). tests/test_verify_slow.py runs the whole command once on the good folder and once on
a folder with a CS 5 um too thick (exit 3, JUnit), and checks the files that take seconds to
make (the CS 5 um thick, 159 teeth, two solids, another design) at the level of their checks.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from bad_parts import (checks_of, failed, in_memory_part, parts_folder, reference_figures,
                       self_intersecting_solid, stray_cube, write_scaled_stl, write_truncated)
from cli_runner import run_cli
from junit_schema import validate_junit

from strainwave.cad.check import CheckSettings, interference_sweep, sweep_sections
from strainwave.cad.file_geometry import UM, fs_tooth_from_loop
from strainwave.cad.params import CheckParams, ExportParams
from strainwave.cad.sections import cs_local_geometry, fs_tooth_outline
from strainwave.export.file_checks import stl_checks
from strainwave.export.verify import assembly_checks
from strainwave.profiles import REFERENCE_GEAR

GEAR = REFERENCE_GEAR
#: The outside radius of the reference CS (mm), as its STEP file has it.
CS_OUTSIDE = 33.6071195


# -- fixtures --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def good(reference_build) -> Path:
    return reference_build[0]


@pytest.fixture(scope="module")
def reference():
    """(design, layout, DesignFigures) of the reference design."""
    return reference_figures()


@pytest.fixture(scope="module")
def good_fs(good, reference):
    """The reference build's flexspline.step, read once: (StepPart, checks by name,
    PartSection)."""
    from strainwave.cad.part_files import read_step

    step = read_step(good / "flexspline.step")
    return (step, *checks_of("flexspline", step, reference[2]))


def fs_stl_checks(mesh, good_fs, expected) -> dict:
    step, _, cut = good_fs
    found: list = []
    stl_checks("flexspline", mesh, step, cut, expected, found, {})
    return {c.name.split(": ", 1)[1]: c for c in found}


# -- the good files --------------------------------------------------------------------------

def test_the_reference_flexspline_files_pass_every_file_check(good, good_fs, reference):
    from strainwave.cad.part_files import read_stl

    _, checks, _ = good_fs
    assert len(checks) == 8 and not failed(checks)
    assert checks["teeth counted on the section at z = 4.0640 mm"].value == 160
    assert checks["flank of every tooth against the DCA profile"].value < 0.01   # 5 um chords
    stl = fs_stl_checks(read_stl(good / "flexspline.stl"), good_fs, reference[2])
    assert len(stl) == 3 and not failed(stl)
    section = next(c for name, c in stl.items() if name.startswith("section"))
    assert 0.2 < section.value <= 1.0            # the facets sag, within the 1 um tolerance


def test_the_reference_builds_junit_file_lists_every_check(good):
    """The session's reference build ran with --junit (tests/conftest.py)."""
    report = json.loads((good / "report.json").read_text())
    result = validate_junit(good.parent / "build-junit.xml")
    assert result.failures == []
    assert result.passes == [c["name"] for c in report["checks"]]


# -- the sweep -------------------------------------------------------------------------------

def _settings(angles: int) -> CheckSettings:
    return CheckSettings.of(CheckParams(angles=angles), ExportParams())


def test_the_sweep_on_the_files_fs_tooth_clears_as_the_designs_and_sees_it_5um_higher(
        good_fs, reference):
    """At the 4 distinct of 8 WG angles, against the design's CS: the file's FS tooth clears
    as the design's own tooth does (to 0.01 um: the file's edges are sampled every 5 um,
    whose chords sag 0.006 um on the 0.5 mm tip arcs); the same tooth 5 um further out
    (its section scaled about the axis) overlaps by more than the check's tolerance."""
    _, layout, _ = reference
    settings = _settings(8)
    cs = cs_local_geometry(layout.flank, CS_OUTSIDE)
    design = interference_sweep(layout, settings)
    loop = good_fs[2].loop
    radius = GEAR.neutral_radius + GEAR.tooth.addendum
    for lift, low, high in ((0.0, -0.11, 0.0), (5 * UM, -5.0, -2.0)):
        fs = fs_tooth_from_loop(loop * (1 + lift / radius), GEAR.flexspline_teeth, 0,
                                GEAR.neutral_radius)
        sweep = sweep_sections(GEAR, settings, fs, cs, distinct=True)
        assert len(sweep.angles) == 4
        assert low < sweep.min_clearance.min() / UM < high, lift
        if lift == 0.0:
            assert np.allclose(sweep.min_clearance, design.min_clearance[:4], rtol=0.0,
                               atol=1e-2 * UM)
        else:
            assert -sweep.min_clearance.min() > settings.tolerance


def test_the_sweep_repeats_after_the_distinct_angles(reference):
    """Of 36 WG angles the reference gear (z2 = 162) has 36 / gcd(36, 162) = 2 distinct ones:
    angle a clears as angle a mod 2 does (to 1e-9 um), and angles 0 and 1 differ (the period
    is not shorter; with z1 = 160 in the formula it would be 9)."""
    _, layout, _ = reference
    fs, cs = fs_tooth_outline(GEAR), cs_local_geometry(layout.flank, CS_OUTSIDE)
    settings = _settings(36)
    full = sweep_sections(GEAR, settings, fs, cs)
    distinct = sweep_sections(GEAR, settings, fs, cs, distinct=True)
    assert len(full.angles) == 36 and len(distinct.angles) == 2
    assert np.allclose(full.min_clearance, np.tile(distinct.min_clearance, 18), rtol=0.0,
                       atol=1e-12)
    assert np.all(np.abs(np.diff(distinct.min_clearance)) > 1e-3 * UM)
    uneven = CheckSettings(principle="exact", tolerance=5e-4, angles=(0.0, 0.1, 0.3),
                           mesh_tolerance=1e-3, mesh_angular_tolerance=0.1, volume_angles=0)
    with pytest.raises(ValueError, match="not evenly spread"):
        sweep_sections(GEAR, uneven, fs, cs, distinct=True)


# -- bad files, at the level of their checks -------------------------------------------------

def test_a_self_intersecting_solid_is_invalid(tmp_path, reference):
    from strainwave.export.cad_files import write_step

    path = write_step(self_intersecting_solid(), tmp_path / "flexspline.step", "flexspline")
    checks, _ = checks_of("flexspline", path, reference[2])
    assert checks["solids in the file"].passed                   # one solid, read from disk
    assert not checks["the solid is valid (OCCT BRepCheck)"].passed


def test_a_box_in_inches_fails_every_gear_check(tmp_path, reference):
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
    checks, _ = checks_of("flexspline", tmp_path / "box.step", reference[2])
    assert checks["lengths in mm"].detail.lower() == "the file declares inch"
    assert failed(checks) >= {"lengths in mm", "face width of every tooth"}
    assert checks["solids in the file"].passed
    assert checks["the solid is valid (OCCT BRepCheck)"].passed


def test_an_stl_scaled_by_1001(tmp_path, good, good_fs, reference):
    from strainwave.cad.part_files import read_stl

    stl = read_stl(write_scaled_stl(good / "flexspline.stl", tmp_path / "flexspline.stl"))
    checks = fs_stl_checks(stl, good_fs, reference[2])
    section = next(c for name, c in checks.items() if name.startswith("section"))
    # 1.001 x 25.6 mm: 25 um off at the tips.
    assert not section.passed and 24.0 < section.value < 26.0
    assert "FS tooth" in section.detail
    volume = checks["volume against the STEP solid"]
    # 1.001^3 - 1 = +3.0e-03, on top of the good STL's +1.3e-04
    assert not volume.passed and "(+3.13e-03)" in volume.detail
    assert checks["watertight, consistently wound, facing outwards"].passed


@pytest.mark.parametrize("damage", ["a-facet-removed", "inside-out"])
def test_an_stl_with_a_hole_or_inside_out_is_not_a_closed_mesh(good, good_fs, reference,
                                                               damage):
    from strainwave.cad.part_files import read_stl

    mesh = read_stl(good / "flexspline.stl")
    if damage == "a-facet-removed":
        keep = np.ones(len(mesh.faces), dtype=bool)
        keep[0] = False
        mesh.update_faces(keep)
    else:
        mesh.invert()
    checks = fs_stl_checks(mesh, good_fs, reference[2])
    closed = checks["watertight, consistently wound, facing outwards"]
    assert not closed.passed
    assert ("watertight False" in closed.detail) == (damage == "a-facet-removed")
    assert ("volume -" in closed.detail) == (damage == "inside-out")


def test_an_assembly_without_its_products(tmp_path):
    """A STEP file of one cube named "cube" as assembly.step: the products check fails and
    names the missing ones (the volume check needs the circular_spline product: not run)."""
    from strainwave.cad.part_files import StepFile
    from strainwave.export.cad_files import write_step

    path = write_step(stray_cube(), tmp_path / "assembly.step", "cube")
    found: list = []
    figures: dict = {}
    assembly_checks(StepFile(path), in_memory_part(path, stray_cube()), found, figures)
    assert [c.passed for c in found] == [False]
    assert "products ['cube']; missing ['circular_spline', 'flexspline_deformed']" \
        in found[0].detail
    assert figures["assembly.step"]["products"] == ["cube"]


# -- the command: bad input ------------------------------------------------------------------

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


@pytest.mark.parametrize("case", ["not-a-folder", "missing-stl", "junit-is-a-folder",
                                  "flank-tolerance-0"])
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
    elif case == "junit-is-a-folder":
        args += ["--junit", tmp_path]
    else:
        args += ["--set", "verify.flank_tolerance=0"]
    done = run_cli(*args)
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1
    message = done.stderr.strip()
    assert {"not-a-folder": "is not a folder", "missing-stl": "circular_spline.stl missing",
            "junit-is-a-folder": "is a folder",
            "flank-tolerance-0": "verify.flank_tolerance = 0 mm: must lie in (0, 0.1] mm"}[
        case] in message


@pytest.mark.parametrize("command", ["verify", "build", "check"])
def test_help_states_the_exit_codes(command):
    done = run_cli(command, "--help")
    assert done.returncode == 0
    text = " ".join(done.stdout.split())
    assert ("Exit codes: 0 every check passes, 3 the run completed but a check failed, 2 bad "
            "input, 130 interrupted.") in text
    assert "--junit FILE" in text
    assert ("--no-fail-on-check" in text) == (command == "build")
