"""2D interference of the deformed FS with the CS (cad/interference.py): negative controls,
agreement with the analytic backlash, and 3D volume against 2D area."""

from __future__ import annotations

import math

import numpy as np
import pytest

from strainwave.cad.interference import (check_angle, cs_local_geometry, cs_ring_section,
                                         deformed_fs_section, fs_tooth_outline, space_polyline,
                                         sweep_2d)
from strainwave.cad.outline import circular_spline_outline
from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.profiles import REFERENCE_GEAR
from strainwave.profiles.analysis import analyze

TOLERANCE = 5e-4            # the default interference tolerance, 0.5 um
GEAR = REFERENCE_GEAR
ANGLES = np.radians(np.arange(0.0, 360.0, 4.0))      # 90 of the 720 default angles


@pytest.fixture(scope="module")
def setup():
    analysis = analyze(GEAR)
    fs_dims = FlexsplineParams().resolve(GEAR)
    cs_dims = CircularSplineParams().resolve(GEAR, fs_dims)
    fs = fs_tooth_outline(GEAR)

    def cs_for(flank):
        outline = circular_spline_outline(GEAR, flank, cs_dims)
        space = space_polyline(outline.flank, outline.root_radius)
        return cs_local_geometry(space, GEAR.circular_spline_teeth, cs_dims.outer_diameter / 2), space

    return analysis, fs, fs_dims, cs_dims, cs_for


def test_reference_gear_does_not_interfere(setup):
    analysis, fs, _, _, cs_for = setup
    cs, _ = cs_for(analysis.flanks["exact"])
    sweep = sweep_2d(analysis.results["exact"].model, fs, cs, ANGLES)
    assert sweep.min_clearance.min() > -TOLERANCE
    assert np.all(sweep.overlap_area == 0.0)
    assert np.all(sweep.teeth_checked >= 40)          # both lobes in mesh at every angle


def test_thicker_cs_teeth_interfere_by_the_offset_minus_the_clearance(setup):
    analysis, fs, _, _, cs_for = setup
    model = analysis.results["exact"].model
    nominal, _ = cs_for(analysis.flanks["exact"])
    thick, _ = cs_for(analysis.flanks["exact"].offset(-0.005))
    angles = ANGLES[::3]
    base = sweep_2d(model, fs, nominal, angles)
    moved = sweep_2d(model, fs, thick, angles)
    assert np.all(moved.min_clearance < -TOLERANCE)
    assert np.all(moved.overlap_area > 0)
    # The depth is 5 um minus the nominal clearance of the tightest tooth, to 0.5 um.
    np.testing.assert_allclose(-moved.min_clearance, 0.005 - base.min_clearance, atol=TOLERANCE)
    # Overlaps are attributed to neighbouring FS and CS teeth of the same lobe region.
    pairs = moved.pair_area[0]
    assert len(pairs) >= 10 and all(0 <= cs_tooth < GEAR.circular_spline_teeth for _, cs_tooth in pairs)


def test_fs_turned_by_a_quarter_pitch_interferes(setup):
    analysis, fs, _, _, cs_for = setup
    cs, _ = cs_for(analysis.flanks["exact"])
    quarter = 2 * math.pi / GEAR.flexspline_teeth / 4
    sweep = sweep_2d(analysis.results["exact"].model, fs, cs, ANGLES[:10], fs_rotation=quarter)
    assert np.all(sweep.min_clearance < -0.01)          # tens of microns deep
    assert np.all(sweep.overlap_area > 1e-3)


def test_mesh_clearance_agrees_with_the_analytic_backlash(setup):
    analysis, fs, _, _, cs_for = setup
    cs, _ = cs_for(analysis.flanks["exact"])
    result = check_angle(analysis.results["exact"].model, fs, cs, 0.0)
    table = analysis.backlash["exact", "exact"]
    z1 = GEAR.flexspline_teeth
    for i in range(1, analysis.teeth + 1):
        j = (z1 - (i - 1)) % z1              # analytic tooth i sits at phi = -(i - 1) pitch
        (row,) = np.flatnonzero(result.teeth == j)
        assert result.clearance[row] == pytest.approx(table.normal[i - 1], abs=TOLERANCE)
    # The agreement is in fact far tighter than the acceptance's 0.5 um.
    rows = [np.flatnonzero(result.teeth == (z1 - (i - 1)) % z1)[0] for i in range(1, analysis.teeth + 1)]
    assert np.max(np.abs(result.clearance[rows] - table.normal)) < 5e-5


def test_volume_of_the_3d_overlap_is_area_times_width(setup):
    analysis, fs, fs_dims, cs_dims, cs_for = setup
    model = analysis.results["exact"].model
    _, space = cs_for(analysis.flanks["exact"])
    ring = cs_ring_section(space, GEAR.circular_spline_teeth, cs_dims.outer_diameter / 2)
    quarter = 2 * math.pi / GEAR.flexspline_teeth / 4
    fs_ring = deformed_fs_section(model, fs, 0.3, fs_dims.bore_radius, fs_rotation=quarter)
    area = (fs_ring ^ ring).area()
    width = 5.0
    volume = (fs_ring.extrude(width) ^ ring.extrude(width)).volume()
    assert area > 1e-2
    assert volume == pytest.approx(area * width, rel=0.02)


def test_deformed_fs_teeth_are_placed_around_the_whole_ring(setup):
    """The teeth of both lobes sit side by side: their union has the area of their sum (no
    tooth lands on a neighbour), and tooth j + z1/2 is tooth j turned by a half turn."""
    import manifold3d

    from strainwave.cad.interference import place_fs_teeth

    analysis, fs, fs_dims, _, _ = setup
    model = analysis.results["exact"].model
    z1 = GEAR.flexspline_teeth
    polys = place_fs_teeth(model, 0.4, np.arange(z1), fs.polygon)[0]
    sections = [manifold3d.CrossSection([p]) for p in polys]
    union = manifold3d.CrossSection.batch_boolean(sections, manifold3d.OpType.Add)
    total = sum(s.area() for s in sections)
    assert union.area() == pytest.approx(total, rel=1e-3)
    half = z1 // 2
    np.testing.assert_allclose(polys[half:], -polys[:half], atol=1e-9)
    ring = deformed_fs_section(model, fs, 0.4, fs_dims.bore_radius)
    assert ring.num_contour() == 2                       # teeth outside, bore inside


def _check_cli(*args: str, cwd=None):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "strainwave.export.cli", "check", *args],
                          capture_output=True, text=True, timeout=600, cwd=cwd)


def test_check_cli_json_contract():
    import json

    done = _check_cli("--json", "--angles", "36")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["tolerance_um"] == 0.5 and d["interference"] is False
    assert len(d["angles_deg"]) == len(d["overlap_area_mm2"]) == len(d["min_clearance_um"]) == 36
    assert {"angle_deg", "fs_tooth", "cs_tooth", "overlap_area_mm2",
            "overlap_volume_mm3"} <= set(d["worst"])
    for row in d["volume_check"]:
        assert row["overlap_volume_mm3"] == pytest.approx(row["area_times_width_mm3"], rel=0.02,
                                                          abs=1e-6)


def test_check_cli_thicker_cs_interferes():
    import json

    done = _check_cli("--json", "--angles", "12", "--set", "circular_spline.flank_offset=-0.005")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["interference"] is True
    assert all(c < -4.0 for c in d["min_clearance_um"])
    assert d["worst"]["overlap_volume_mm3"] == pytest.approx(d["worst"]["overlap_area_mm2"]
                                                             * d["face_width_mm"], rel=0.02)


@pytest.mark.parametrize(("args", "named"), [
    (["--angles", "0"], "--angles"),
    (["--set", "check.tolerance=-1"], "check.tolerance"),
    (["--set", "check.principle=\"fuzzy\""], "check.principle"),
    (["--set", "circular_spline.flank_offset=0.5"], "circular_spline.flank_offset"),
    (["--principle", "other"], "--principle"),
])
def test_check_cli_bad_input(args, named, tmp_path):
    done = _check_cli(*args, cwd=tmp_path)
    assert done.returncode == 2 and named in done.stderr
    assert "Traceback" not in done.stderr and list(tmp_path.iterdir()) == []
