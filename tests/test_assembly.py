"""assembly.step: the CS and the FS deformed at one WG angle, named and coloured."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import textwrap

import pytest

from strainwave.cad.assembly import deformed_flexspline_solid
from strainwave.cad.outline import active_cs_flank
from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.cad.solids import build_circular_spline
from strainwave.export.cad_files import write_assembly_step
from strainwave.profiles import REFERENCE_GEAR as GEAR
from strainwave.profiles import deformation_model


@pytest.fixture(scope="module")
def assembly(tmp_path_factory):
    fs_dims = FlexsplineParams().resolve(GEAR)
    cs_dims = CircularSplineParams().resolve(GEAR, fs_dims)
    fs = deformed_flexspline_solid(deformation_model(GEAR, "exact"), 0.3, fs_dims.bore_radius,
                                   fs_dims.face_width)
    cs = build_circular_spline(GEAR, active_cs_flank(GEAR).flank, cs_dims).solid
    path = tmp_path_factory.mktemp("assembly") / "assembly.step"
    write_assembly_step([(cs, "circular_spline", (0.6, 0.6, 0.65)),
                         (fs, "flexspline_deformed", (0.2, 0.5, 0.9))], path, "assembly")
    return path, fs


def test_deformed_flexspline_is_one_valid_solid(assembly):
    _, fs = assembly
    assert fs.is_valid
    # 160 teeth of 8 exact edges each (lines and circles) plus joints and the bore.
    assert len(fs.faces()) > 160 * 8


def test_assembly_step_holds_two_named_coloured_products(assembly):
    """The STEP text itself: one PRODUCT per part, under its name, and a colour for each.

    (FreeCAD 0.20.2's STEP importer with names, Import.open, crashes headless here even on
    two boxes, so the names are read from the file, and FreeCAD checks the solids below.)
    """
    import re

    path, _ = assembly
    text = path.read_text()
    products = re.findall(r"PRODUCT\('([^']*)'", text)
    assert sorted(products) == ["circular_spline", "flexspline_deformed"]
    colours = re.findall(r"COLOUR_RGB\('[^']*',([0-9.E+-]+),([0-9.E+-]+),([0-9.E+-]+)\)", text)
    rgb = {tuple(round(float(v), 2) for v in c) for c in colours}
    assert {(0.6, 0.6, 0.65), (0.2, 0.5, 0.9)} <= rgb


_FREECAD_SCRIPT = textwrap.dedent("""
    import json, os
    import Part
    shape = Part.Shape()
    shape.read(os.environ["SW_STEP"])
    with open(os.environ["SW_RESULT"], "w") as handle:
        json.dump({"valid": shape.isValid(), "solids": len(shape.Solids)}, handle)
""")


def test_freecad_opens_the_assembly(assembly, tmp_path):
    freecad = shutil.which("freecadcmd")
    if freecad is None:
        if os.environ.get("CI") == "true":
            pytest.fail("freecadcmd is missing in CI: .ci/run must install freecad-python3")
        pytest.skip("freecadcmd not found (apt-get install freecad-python3)")
    path, _ = assembly
    script, result = tmp_path / "check.py", tmp_path / "result.json"
    script.write_text(_FREECAD_SCRIPT)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env.update(SW_STEP=str(path), SW_RESULT=str(result))
    done = subprocess.run([freecad, str(script)], capture_output=True, text=True, env=env,
                          timeout=300, cwd=tmp_path)
    assert result.exists(), done.stdout[-2000:] + done.stderr[-2000:]
    report = json.loads(result.read_text())
    assert report == {"valid": True, "solids": 2}
