"""Interference of the deformed FS with the CS (cad/clearance.py, cad/mesh_check.py,
cad/interference.py):
negative controls, agreement with the analytic backlash, the 3D overlap on the part meshes
against the 2D area, and the files of ``strainwave check --out``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cli_runner import run_cli

from strainwave.cad.clearance import check_angle, sweep_2d
from strainwave.cad.flank import circular_spline_flank
from strainwave.cad.sections import (cs_local_geometry, cs_ring_section, deformed_fs_section,
                                     fs_tooth_outline)
from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.profiles import REFERENCE_GEAR

TOLERANCE = 5e-4            # the default interference tolerance, 0.5 um
GEAR = REFERENCE_GEAR
ANGLES = np.radians(np.arange(0.0, 360.0, 4.0))      # 90 of the 720 default angles


@pytest.fixture(scope="module")
def setup(reference_analysis):
    analysis = reference_analysis
    fs_dims = FlexsplineParams().resolve(GEAR)
    cs_dims = CircularSplineParams().resolve(GEAR, fs_dims)
    fs = fs_tooth_outline(GEAR)

    def cs_for(offset):
        """The CS around a space and the CS flank it is made of, the flank moved by offset."""
        flank = circular_spline_flank(GEAR, analysis.fits["exact"], cs_dims, offset)
        return cs_local_geometry(flank, cs_dims.outer_diameter / 2), flank

    return analysis, fs, fs_dims, cs_dims, cs_for


def test_reference_gear_does_not_interfere(setup):
    analysis, fs, _, _, cs_for = setup
    cs, _ = cs_for(0.0)
    sweep = sweep_2d(analysis.results["exact"].model, fs, cs, ANGLES)
    assert sweep.min_clearance.min() > -TOLERANCE
    assert np.all(sweep.overlap_area == 0.0)
    assert np.all(sweep.teeth_checked >= 40)          # both lobes in mesh at every angle


def test_thicker_cs_teeth_interfere_by_the_offset_minus_the_clearance(setup):
    analysis, fs, _, _, cs_for = setup
    model = analysis.results["exact"].model
    nominal, _ = cs_for(0.0)
    thick, _ = cs_for(-0.005)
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
    cs, _ = cs_for(0.0)
    quarter = 2 * math.pi / GEAR.flexspline_teeth / 4
    sweep = sweep_2d(analysis.results["exact"].model, fs, cs, ANGLES[:10], fs_rotation=quarter)
    assert np.all(sweep.min_clearance < -0.01)          # tens of microns deep
    assert np.all(sweep.overlap_area > 1e-3)


def test_mesh_clearance_agrees_with_the_analytic_backlash(setup):
    analysis, fs, _, _, cs_for = setup
    cs, _ = cs_for(0.0)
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
    _, flank = cs_for(0.0)
    ring = cs_ring_section(flank, cs_dims.outer_diameter / 2)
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

    from strainwave.cad.placement import tooth_frames

    analysis, fs, fs_dims, _, _ = setup
    model = analysis.results["exact"].model
    z1 = GEAR.flexspline_teeth
    polys = tooth_frames(model, 0.4, np.arange(z1)).place(fs.polygon)
    sections = [manifold3d.CrossSection([p]) for p in polys]
    union = manifold3d.CrossSection.batch_boolean(sections, manifold3d.OpType.Add)
    total = sum(s.area() for s in sections)
    assert union.area() == pytest.approx(total, rel=1e-3)
    half = z1 // 2
    np.testing.assert_allclose(polys[half:], -polys[:half], atol=1e-9)
    ring = deformed_fs_section(model, fs, 0.4, fs_dims.bore_radius)
    assert ring.num_contour() == 2                       # teeth outside, bore inside


@pytest.fixture(scope="module")
def parts():
    """The reference gear's parts as ``strainwave build`` makes them (cup FS), the CS nominal
    and with its teeth 5 um thicker."""
    from strainwave.cad.flank import active_cs_flank
    from strainwave.cad.layout import drive_layout
    from strainwave.cad.solids import DriveParts, build_circular_spline, build_flexspline

    fit = active_cs_flank(GEAR)
    layouts = {name: drive_layout(GEAR, fit, FlexsplineParams(),
                                  CircularSplineParams(flank_offset=offset))
               for name, offset in (("nominal", 0.0), ("thick", -0.005))}
    flexspline = build_flexspline(GEAR, layouts["nominal"].flexspline)
    return {name: DriveParts(layout, flexspline, build_circular_spline(layout))
            for name, layout in layouts.items()}


def _report(parts):
    from strainwave.cad.check import CheckSettings
    from strainwave.cad.interference import interference_check
    from strainwave.cad.params import ExportParams

    export = ExportParams()
    settings = CheckSettings(principle="exact", tolerance=TOLERANCE, angles=tuple(ANGLES[::4]),
                             mesh_tolerance=export.stl_tolerance,
                             mesh_angular_tolerance=export.stl_angular_tolerance,
                             volume_angles=2)
    return interference_check(parts, settings)


@pytest.fixture(scope="module")
def reports(parts):
    """interference_check on the parts: 23 angles, 3D at 2 of them plus the worst."""
    return {"nominal": _report(parts["nominal"]), "thick": _report(parts["thick"])}


def test_part_mesh_overlap_volume_is_area_times_width(reports):
    """The acceptance's 2 %: the 3D overlap of the part meshes against the 2D overlap area
    times the face width, at the worst angle of CS teeth 5 um too thick (measured -0.82 %)."""
    report = reports["thick"]
    worst = report.sweep.worst_index
    (row,) = [r for r in report.volume_check if r.index == worst]
    assert report.interference and row.area_times_width > 0.4
    assert row.overlap_volume == pytest.approx(row.area_times_width, rel=0.02)
    assert report.worst["overlap_volume"] == row.overlap_volume
    # The extruded-section comparison still holds, and tighter (same sections in 2D and 3D).
    assert row.section_volume == pytest.approx(row.section_area_times_width, rel=1e-4)
    assert row.overlap_volume == pytest.approx(row.section_volume, rel=0.02)
    # Per pair: the same (FS tooth, CS tooth) pairs overlap in 3D as in 2D, each to 10 % or
    # 2 % of the largest pair (the facets weigh more on the short slivers at the ends of
    # the engagement: measured 1.3 % of the largest pair at most).
    pairs = report.sweep.pair_area[worst]
    assert set(row.pair_volume) == set(pairs)
    largest = max(pairs.values()) * report.face_width
    for key, area in pairs.items():
        assert row.pair_volume[key] == pytest.approx(area * report.face_width, rel=0.1,
                                                     abs=0.02 * largest)
    assert sum(row.pair_volume.values()) == pytest.approx(row.overlap_volume, rel=1e-9)
    assert row.seconds < 2.0                  # the benchmark target is 0.5 s; leave CI slack


def test_reference_parts_do_not_interfere(reports):
    report, thick = reports["nominal"], reports["thick"]
    assert not report.interference
    assert np.all(report.sweep.overlap_area == 0.0)
    assert report.sweep.min_clearance.min() > -report.tolerance
    # What the meshes still share is the arc fit's sub-0.1 um residual plus the facets: below
    # a thousandth of the 5 um case.
    largest = max(r.overlap_volume for r in thick.volume_check)
    assert all(0.0 <= r.overlap_volume < 1e-3 * largest for r in report.volume_check)
    assert all(r.relative_difference is None for r in report.volume_check)


def test_the_clearance_pair_names_the_cs_tooth_it_touches(reports):
    """The pair of the smallest clearance is an overlapping pair (FS tooth, CS tooth), the CS
    tooth on the side of the contact, not the tooth space."""
    sweep = reports["thick"].sweep
    for a in range(len(sweep.angles)):
        assert sweep.clearance_pair[a] in sweep.pair_area[a]


def test_the_cs_mesh_is_the_stl_triangulation(parts, tmp_path):
    """Same triangles as the binary STL that write_stl makes; the STL's float32 moves a
    vertex by nanometres, not microns."""
    from strainwave.cad.meshing import mesh_part
    from strainwave.cad.params import ExportParams
    from strainwave.export.cad_files import write_stl

    export = ExportParams()
    solid = parts["nominal"].circular_spline.solid
    path = write_stl(mesh_part(solid, export.stl_tolerance, export.stl_angular_tolerance),
                     tmp_path / "cs.stl")
    # Meshed again (the old mesh dropped): the mesher gives the same triangles every time.
    mesh = mesh_part(solid, export.stl_tolerance, export.stl_angular_tolerance).triangles()
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    stl = np.frombuffer(path.read_bytes()[84:], dtype=record)["v"]
    ours = mesh.vertices[mesh.triangles]                     # (m, 3, 3) float64
    assert stl.shape == ours.shape
    # The same triangles, vertex for vertex up to one float32 step (our vertices are snapped
    # to a 1e-9 mm grid first): every STL corner names its nearest mesh vertex, and the
    # triangles so named are exactly the mesh's triangles.
    from scipy.spatial import cKDTree

    distance, nearest = cKDTree(mesh.vertices).query(stl.reshape(-1, 3).astype(np.float64))
    assert distance.max() < 4e-6
    named = nearest.reshape(-1, 3)
    assert np.all((named[:, 0] != named[:, 1]) & (named[:, 1] != named[:, 2])
                  & (named[:, 0] != named[:, 2]))           # no triangle collapses
    key = lambda t: np.unique(np.sort(t, axis=1), axis=0)   # noqa: E731
    np.testing.assert_array_equal(key(named), key(mesh.triangles))
    # Both wound outwards: the same signed volume.
    assert _signed_volume(stl) == pytest.approx(_signed_volume(ours), rel=1e-6)
    assert np.max(np.abs(ours.astype(np.float32) - ours)) < 2e-6      # mm: float32 at 33 mm
    assert mesh.manifold().volume() == pytest.approx(solid.volume, rel=1e-4)


def _signed_volume(triangles: np.ndarray) -> float:
    t = triangles.astype(float)
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6)


def test_fs_band_mesh_keeps_its_volume_when_deformed(parts, setup):
    """The band is the toothed ring (section area x width) and stays a closed manifold of
    the same volume when every tooth is moved (inextensible neutral layer)."""
    from strainwave.cad.mesh_check import mesh_interference
    from strainwave.cad.meshing import mesh_part
    from strainwave.cad.params import ExportParams

    analysis = setup[0]
    export = ExportParams()
    tolerances = export.stl_tolerance, export.stl_angular_tolerance
    fs = parts["nominal"].flexspline
    meshes = mesh_interference(GEAR, mesh_part(fs.solid, *tolerances).triangles(),
                               mesh_part(parts["nominal"].circular_spline.solid,
                                         *tolerances).triangles(),
                               fs.face_width, *tolerances)
    assert meshes.band == (0.0, fs.face_width)
    assert meshes.triangles["flexspline_band"] < meshes.triangles["flexspline"]
    model = analysis.results["exact"].model
    flat = meshes.fs_band.manifold()
    assert flat.volume() == pytest.approx(fs.section_area * fs.face_width, rel=1e-3)
    bent, polar = meshes.deformed_fs(model, 0.7)
    assert bent.num_tri() == flat.num_tri() and bent.genus() == flat.genus()
    assert bent.volume() == pytest.approx(flat.volume(), rel=1e-5)
    # Negative control in 3D: the FS turned a quarter tooth pitch off its place interferes,
    # and the overlap volume is the 2D overlap area times the width.
    quarter = 2 * math.pi / GEAR.flexspline_teeth / 4
    overlap = meshes.overlap(model, 0.3, fs_rotation=quarter)
    _, flank = setup[4](0.0)
    ring = cs_ring_section(flank, setup[3].outer_diameter / 2)
    area = (deformed_fs_section(model, fs_tooth_outline(GEAR), 0.3, setup[2].bore_radius,
                                fs_rotation=quarter) ^ ring).area()
    assert overlap.volume > 0.1
    assert overlap.volume == pytest.approx(area * fs.face_width, rel=0.02)


def _check_cli(*args: str, cwd=None):
    """``strainwave check ARGS`` in-process (tests/cli_runner.py)."""
    return run_cli("check", *args, cwd=cwd)


def test_check_cli_json_contract_and_out_files(tmp_path):
    """``strainwave check --json --out DIR`` with the default 720 angles: the issue's JSON
    keys, interference.csv (header, 720 rows) and assembly.step without overlap solids."""
    import csv
    import json
    import re

    from junit_schema import validate_junit

    out = tmp_path / "deep" / "check"
    done = _check_cli("--json", "--out", str(out), "--junit", str(out / "check.xml"),
                      cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    junit = validate_junit(out / "check.xml")
    assert junit.failures == [] and len(junit.passes) == 1
    (out / "check.xml").unlink()
    d = json.loads(done.stdout)
    assert d["tolerance_um"] == 0.5 and d["interference"] is False
    assert len(d["angles_deg"]) == len(d["overlap_area_mm2"]) == len(d["min_clearance_um"]) == 720
    assert {"angle_deg", "fs_tooth", "cs_tooth", "overlap_area_mm2",
            "overlap_volume_mm3"} <= set(d["worst"])
    assert d["worst"]["overlap_volume_mm3"] is not None        # the worst angle is in 3D
    for row in d["volume_check"]:
        assert {"angle_deg", "overlap_volume_mm3", "area_times_width_mm3"} <= set(row)
        assert row["area_times_width_mm3"] == 0.0 and 0 <= row["overlap_volume_mm3"] < 1e-3
        assert row["section_volume_mm3"] == pytest.approx(row["section_area_times_width_mm3"],
                                                          rel=0.02, abs=1e-6)
    assert d["mesh_check"]["triangles"]["circular_spline"] > 10_000
    assert d["assembly"]["overlap_solids"] == 0
    assert d["assembly"]["angle_deg"] == pytest.approx(d["worst"]["angle_deg"])
    assert sorted(p.name for p in out.iterdir()) == ["assembly.step", "interference.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["deep"]          # no staging left

    with (out / "interference.csv").open(newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["wg_angle_deg", "overlap_area_mm2", "overlap_volume_mm3",
                       "min_clearance_um", "fs_tooth", "cs_tooth"]
    body = rows[1:]
    assert len(body) == 720
    np.testing.assert_allclose([float(r[0]) for r in body], np.arange(720) * 0.5, atol=1e-9)
    assert [float(r[3]) for r in body] == d["min_clearance_um"]            # bit for bit
    assert [list(map(int, r[4:])) for r in body] == d["worst_pair"]
    with_volume = [i for i, r in enumerate(body) if r[2] != ""]
    assert len(with_volume) == len(d["volume_check"])
    for i, row in zip(with_volume, d["volume_check"]):
        assert float(body[i][0]) == pytest.approx(row["angle_deg"])
        assert float(body[i][2]) == row["overlap_volume_mm3"]

    text = (out / "assembly.step").read_text()
    assert sorted(re.findall(r"PRODUCT\('([^']*)'", text)) == ["circular_spline",
                                                               "flexspline_deformed"]


def test_check_cli_thicker_cs_interferes(tmp_path):
    import json

    from junit_schema import validate_junit

    junit = tmp_path / "check.xml"
    done = _check_cli("--json", "--angles", "12", "--set", "circular_spline.flank_offset=-0.005",
                      "--junit", str(junit))
    assert done.returncode == 3, done.stderr            # completed, a check failed
    d = json.loads(done.stdout)
    assert d["interference"] is True
    result = validate_junit(junit)
    assert result.passes == [] and len(result.failures) == 1
    assert "FS tooth" in junit.read_text() and "CS tooth" in junit.read_text()
    assert all(c < -4.0 for c in d["min_clearance_um"])
    assert d["worst"]["overlap_volume_mm3"] == pytest.approx(d["worst"]["overlap_area_mm2"]
                                                             * d["face_width_mm"], rel=0.02)
    for row in d["volume_check"]:
        assert abs(row["relative_difference"]) < 0.02
        assert row["overlap_volume_mm3"] == pytest.approx(
            sum(p["overlap_volume_mm3"] for p in row["pairs"]), rel=1e-9)
    assert "assembly" not in d                       # no --out, no files


def test_check_out_must_be_a_writable_folder(tmp_path):
    (tmp_path / "file").write_text("x")
    for out in ("file", "file/sub"):
        done = _check_cli("--out", out, cwd=tmp_path)
        assert done.returncode == 2, done.stderr
        assert done.stderr.count("\n") == 1 and "--out" in done.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["file"]


def test_check_out_leaves_nothing_when_a_write_fails(tmp_path, monkeypatch, capsys):
    """The assembly fails after interference.csv is written: exit 2, one line, and neither
    the files, the staging folder nor the parent folders made for DIR are left."""
    from strainwave.export import cli, interference_files

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device", "assembly.step")

    monkeypatch.setattr(interference_files, "write_interference_assembly", broken)
    code = cli.main(["check", "--angles", "2", "--out", str(tmp_path / "a" / "b")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1] == "strainwave: error: cannot write 'assembly.step': No space left on device"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("args", "named"), [
    (["--angles", "0"], "--angles"),
    (["--set", "check.tolerance=-1"], "check.tolerance"),
    (["--set", "check.principle=\"fuzzy\""], "check.principle"),
    (["--set", "circular_spline.flank_offset=0.5"], "circular_spline.flank_offset"),
    (["--principle", "other"], "--principle"),
    (["--assembly-angle", "10"], "--assembly-angle"),                    # without --out
    (["--out", "o", "--assembly-angle", "nan"], "--assembly-angle"),
    (["--out", "o", "--assembly-angle", "ten"], "--assembly-angle"),
    (["--out", "o/x", "--set", "check.angles=0"], "check.angles"),
])
def test_check_cli_bad_input(args, named, tmp_path):
    done = _check_cli(*args, cwd=tmp_path)
    assert done.returncode == 2 and named in done.stderr
    assert "Traceback" not in done.stderr and list(tmp_path.iterdir()) == []
