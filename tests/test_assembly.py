"""assembly.step: the CS and the FS deformed at one WG angle, named and coloured, and the
overlap regions of the interference check as red solids."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import textwrap

import pytest

from strainwave.cad.assembly import deformed_flexspline_solid
from strainwave.cad.params import CheckParams, CircularSplineParams, FlexsplineParams
from strainwave.profiles import REFERENCE_GEAR as GEAR
from strainwave.profiles import SolverParams, deformation_model


@pytest.fixture(scope="module")
def checked():
    """The reference gear with CS teeth 5 um too thick: its parts and a short check."""
    from strainwave.cad.flank import active_cs_flank
    from strainwave.cad.check import CheckSettings
    from strainwave.cad.interference import interference_check
    from strainwave.cad.layout import drive_layout
    from strainwave.cad.params import ExportParams
    from strainwave.cad.solids import build_parts

    layout = drive_layout(GEAR, active_cs_flank(GEAR, SolverParams()), FlexsplineParams(),
                          CircularSplineParams(flank_offset=-0.005))
    parts = build_parts(layout)
    report = interference_check(parts, CheckSettings.of(CheckParams(angles=4, volume_angles=1),
                                                        ExportParams()))
    return parts, report


@pytest.fixture(scope="module")
def assembly(checked, tmp_path_factory):
    from strainwave.export.interference_files import write_interference_assembly

    parts, report = checked
    path = tmp_path_factory.mktemp("assembly") / "assembly.step"
    written = write_interference_assembly(parts, report.settings, report.sweep, path,
                                          angle=math.radians(7.5))
    return written, report


def test_deformed_flexspline_is_one_valid_solid():
    fs_dims = FlexsplineParams().resolve(GEAR)
    fs = deformed_flexspline_solid(deformation_model(GEAR, "exact"), 0.3, fs_dims.bore_radius,
                                   fs_dims.face_width)
    assert fs.is_valid
    # 160 teeth of 8 exact edges each (lines and circles) plus joints and the bore.
    assert len(fs.faces()) > 160 * 8


def test_assembly_step_holds_named_coloured_products(assembly):
    """The STEP text itself: one PRODUCT per part and per overlap region, under its name,
    and their colours (overlaps red).

    (FreeCAD 0.20.2's STEP importer with names, Import.open, crashes headless here even on
    two boxes, so the names are read from the file, and FreeCAD checks the solids below.)
    """
    written, report = assembly
    regions = report.overlap_regions(written.angle)
    assert written.angle == pytest.approx(math.radians(7.5))
    assert written.overlaps == len(regions) > 10
    text = written.path.read_text()
    products = re.findall(r"PRODUCT\('([^']*)'", text)
    expected = ["circular_spline", "flexspline_deformed"] + [f"overlap_{i}" for i in
                                                             range(1, written.overlaps + 1)]
    assert sorted(products) == sorted(expected)
    colours = re.findall(r"COLOUR_RGB\('[^']*',([0-9.E+-]+),([0-9.E+-]+),([0-9.E+-]+)\)", text)
    rgb = {tuple(round(float(v), 2) for v in c) for c in colours}
    # OCCT writes pure red (1, 0, 0) as STEP's predefined colour 'red', not as COLOUR_RGB.
    named = re.findall(r"DRAUGHTING_PRE_DEFINED_COLOUR\('([^']*)'\)", text)
    assert rgb | {(1.0, 0.0, 0.0) for name in named if name == "red"} \
        == {(0.6, 0.6, 0.65), (0.2, 0.5, 0.9), (1.0, 0.0, 0.0)}
    # One style per product: every overlap solid carries the (shared) red.
    assert len(re.findall(r"=\s*STYLED_ITEM\(", text)) == len(expected)


def test_overlap_solids_are_the_2d_overlaps_over_the_width(checked):
    """The red solids hold the 2D overlap area of that angle times the band width (their
    outlines simplified to 0.05 um move it by about 0.2 %)."""
    from strainwave.cad.assembly import overlap_solids

    _, report = checked
    regions = report.overlap_regions(math.radians(7.5))
    solids = overlap_solids([r.contours for r in regions], report.face_width)
    assert len(solids) == len(regions)
    area = sum(r.area for r in regions)
    assert sum(s.volume for s in solids) == pytest.approx(area * report.face_width, rel=5e-3)
    assert all(s.is_valid for s in solids)


_FREECAD_SCRIPT = textwrap.dedent("""
    import json, os
    import Part
    shape = Part.Shape()
    shape.read(os.environ["SW_STEP"])
    with open(os.environ["SW_RESULT"], "w") as handle:
        json.dump({"valid": shape.isValid(), "solids": len(shape.Solids),
                   "valid_solids": sum(s.isValid() for s in shape.Solids)}, handle)
""")


def test_freecad_opens_the_assembly(assembly, tmp_path):
    freecad = shutil.which("freecadcmd")
    if freecad is None:
        if os.environ.get("CI") == "true":
            pytest.fail("freecadcmd is missing in CI: .ci/run must install freecad-python3")
        pytest.skip("freecadcmd not found (apt-get install freecad-python3)")
    written, _ = assembly
    script, result = tmp_path / "check.py", tmp_path / "result.json"
    script.write_text(_FREECAD_SCRIPT)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env.update(SW_STEP=str(written.path), SW_RESULT=str(result))
    done = subprocess.run([freecad, str(script)], capture_output=True, text=True, env=env,
                          timeout=600, cwd=tmp_path)
    assert result.exists(), done.stdout[-2000:] + done.stderr[-2000:]
    solids = 2 + written.overlaps
    assert json.loads(result.read_text()) == {"valid": True, "solids": solids,
                                              "valid_solids": solids}
