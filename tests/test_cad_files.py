"""The STEP and STL files of `strainwave build`, re-read from disk and checked against figures
computed here independently of the code that made them.

One build of the reference gear (default parts: cup flexspline, plain CS ring) runs once per
module through the real command line. The independent figures:

* section areas by Green's theorem, evaluated here by Gauss-Legendre quadrature along the
  DCA profile (FS) and along the fitted CS circles (CS), whose ends at the CS root and tip
  radii are found here with brentq; tip and root arcs in closed form;
* the cup body as a stack of annular cylinders from the part dimensions;
* tooth counts from the crossings of the mid-face section with a circle at mid-depth.

OCCT's Volume() is trusted only because every surface is a plane or a cylinder (asserted);
for B-spline solids it was measured wrong (issue 4).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import textwrap
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.export.commands.build import PART_FILES
from strainwave.profiles import REFERENCE_GEAR, DCAProfile
from strainwave.profiles.swept import active_points

OCP = pytest.importorskip("OCP")
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface  # noqa: E402
from OCP.BRepAlgoAPI import BRepAlgoAPI_Section  # noqa: E402
from OCP.BRepCheck import BRepCheck_Analyzer  # noqa: E402
from OCP.BRepGProp import BRepGProp  # noqa: E402
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType  # noqa: E402
from OCP.GProp import GProp_GProps  # noqa: E402
from OCP.gp import gp_Dir, gp_Pln, gp_Pnt  # noqa: E402
from OCP.IFSelect import IFSelect_ReturnStatus  # noqa: E402
from OCP.STEPControl import STEPControl_Reader  # noqa: E402
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SOLID  # noqa: E402
from OCP.TopExp import TopExp_Explorer  # noqa: E402
from OCP.TopoDS import TopoDS  # noqa: E402

GEAR = REFERENCE_GEAR
UM = 1e-3   # mm


# -- the build, once ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def built(reference_build) -> Path:
    """The session's reference build (tests/conftest.py): the part files are among its
    outputs, and --picture copied parts.png to a folder it created."""
    out, picture, _, _ = reference_build
    assert set(PART_FILES) <= {p.name for p in out.iterdir()}
    assert picture.read_bytes() == (out / "parts.png").read_bytes()
    assert picture.read_bytes().startswith(b"\x89PNG")
    assert sorted(p.name for p in out.parent.parent.iterdir()) == ["out", "pictures"]
    return out


@pytest.fixture(scope="module")
def analysis(reference_analysis):
    """The meshing analysis: its exact-principle CS flank (fitted to the active CTP points,
    those on the swept boundary) is the flank the CS solid must have."""
    return reference_analysis


@pytest.fixture(scope="module")
def flank(analysis):
    return analysis.flanks["exact"]


@pytest.fixture(scope="module")
def dims():
    fs = FlexsplineParams().resolve(GEAR)
    return fs, CircularSplineParams().resolve(GEAR, fs)


def read_step(path: Path):
    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_ReturnStatus.IFSelect_RetDone
    reader.TransferRoots()
    return reader.OneShape()


def sub_shapes(shape, kind) -> list:
    explorer, found = TopExp_Explorer(shape, kind), []
    while explorer.More():
        found.append(explorer.Current())
        explorer.Next()
    return found


@pytest.fixture(scope="module")
def steps(built):
    return {name: read_step(built / f"{name}.step") for name in ("flexspline", "circular_spline")}


def step_volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


def section_curves(shape, z: float) -> list:
    """Curves (BRepAdaptor_Curve) of every edge of the plane section at height z."""
    section = BRepAlgoAPI_Section(shape, gp_Pln(gp_Pnt(0, 0, z), gp_Dir(0, 0, 1)))
    section.Build()
    assert section.IsDone()
    return [BRepAdaptor_Curve(TopoDS.Edge(e)) for e in sub_shapes(section.Shape(), TopAbs_EDGE)]


def sample(curve, count: int) -> np.ndarray:
    """(count, 2) points of a planar section curve, ends included."""
    u = np.linspace(curve.FirstParameter(), curve.LastParameter(), count)
    pts = np.array([[curve.Value(t).X(), curve.Value(t).Y(), curve.Value(t).Z()] for t in u])
    return pts[:, :2]


def section_points(shape, z: float, per_edge: int = 60) -> list[np.ndarray]:
    """Sampled points (n, 2) of every edge of the plane section at height z."""
    return [sample(c, per_edge) for c in section_curves(shape, z)]


# -- independent analytic areas --------------------------------------------------------------

def _gauss(f, a: float, b: float, n: int = 64) -> float:
    x, w = np.polynomial.legendre.leggauss(n)
    t = 0.5 * (b - a) * x + 0.5 * (a + b)
    return 0.5 * (b - a) * float(np.sum(w * f(t)))


def fs_section_area(gear) -> float:
    """Area inside the FS toothed outline (mm^2): Green's theorem per tooth pitch."""
    profile = DCAProfile(gear.tooth)
    r_m = gear.neutral_radius
    green = 0.0   # integral of (x dy - y dx) along the right flank, tip A to root D
    for a, b in zip(profile.breakpoints[:-1], profile.breakpoints[1:]):
        def integrand(s):
            sample = profile.evaluate(s)
            x, y = sample.point[:, 0], sample.point[:, 1] + r_m
            return x * sample.tangent[:, 1] - y * sample.tangent[:, 0]
        green += _gauss(integrand, a, b)
    tip, root = profile.point(0.0), profile.point(profile.length)
    tip_r, root_r = math.hypot(tip[0], r_m + tip[1]), math.hypot(root[0], r_m + root[1])
    tip_span = 2 * math.atan2(tip[0], r_m + tip[1])
    root_span = 2 * math.pi / gear.flexspline_teeth - 2 * math.atan2(root[0], r_m + root[1])
    # Counter-clockwise: both flanks run against the tip-to-root direction, each giving
    # -green (mirror symmetry); the arcs give r^2 * span.
    per_pitch = -2 * green + tip_r**2 * tip_span + root_r**2 * root_span
    return 0.5 * gear.flexspline_teeth * per_pitch


def _circle_end(centre, radius, start, towards, target) -> float:
    """Angle about ``centre`` where the circle, walked from ``start`` past ``towards``,
    first reaches distance ``target`` from the origin (brentq on a bracket from a scan)."""
    a0 = math.atan2(*(start - centre)[::-1])
    turn = math.copysign(1.0, math.remainder(math.atan2(*(towards - centre)[::-1]) - a0,
                                             2 * math.pi))
    def dist(t):
        return math.hypot(centre[0] + radius * math.cos(t), centre[1] + radius * math.sin(t)) \
            - target
    grid = a0 + turn * np.linspace(0.0, 1.5, 3001)
    values = np.array([dist(t) for t in grid])
    k = int(np.argmax(np.sign(values[1:]) != np.sign(values[:-1])))
    assert np.sign(values[k + 1]) != np.sign(values[k])
    return brentq(dist, grid[k], grid[k + 1], xtol=1e-15)


def _arc_green(centre, radius, a0, a1) -> float:
    def integrand(t):
        x, y = centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)
        return radius * (x * np.cos(t) + y * np.sin(t))
    return _gauss(integrand, a0, a1)


def cs_flank_ends(flank, root_r, tip_r):
    """Angles (about their centres) of the CS flank ends at the root and tip radii."""
    a_root = _circle_end(flank.concave.center, flank.concave.radius, flank.tangent_start,
                         flank.root_point, root_r)
    a_tip = _circle_end(flank.convex.center, flank.convex.radius, flank.tangent_end,
                        flank.tip_point, tip_r)
    return a_root, a_tip


def cs_hole_area(gear, flank, root_r, tip_r) -> float:
    """Area inside the CS toothed outline (mm^2), Green's theorem per space pitch."""
    a_root, a_tip = cs_flank_ends(flank, root_r, tip_r)
    c1, r1, c2, r2 = flank.concave.center, flank.concave.radius, flank.convex.center, \
        flank.convex.radius
    a_ts = math.atan2(*(flank.tangent_start - c1)[::-1])
    a_te = math.atan2(*(flank.tangent_end - c2)[::-1])
    root_pt = c1 + r1 * np.array([math.cos(a_root), math.sin(a_root)])
    tip_pt = c2 + r2 * np.array([math.cos(a_tip), math.sin(a_tip)])
    ts, te = flank.tangent_start, flank.tangent_end
    # Root-to-tip along the right flank of space 0 (the angles unwrapped the short way).
    green = (_arc_green(c1, r1, a_root, a_root + math.remainder(a_ts - a_root, 2 * math.pi))
             + (ts[0] * te[1] - te[0] * ts[1])
             + _arc_green(c2, r2, a_te, a_te + math.remainder(a_tip - a_te, 2 * math.pi)))
    root_span = 2 * math.atan2(root_pt[0], root_pt[1])
    tip_span = 2 * math.pi / gear.circular_spline_teeth - 2 * math.atan2(tip_pt[0], tip_pt[1])
    # Counter-clockwise the right flank runs tip -> root (-green), the left root -> tip
    # (-green again by mirror symmetry).
    per_pitch = -2 * green + root_r**2 * root_span + tip_r**2 * tip_span
    return 0.5 * gear.circular_spline_teeth * per_pitch


def cup_body_volume(fs) -> float:
    """Cup body behind the toothed ring as annular cylinders (mm^3)."""
    def ring(r_out, r_in, length):
        return math.pi * (r_out**2 - r_in**2) * length
    tube = ring(fs.root_radius, fs.bore_radius, fs.cup_length - fs.face_width
                - fs.diaphragm_thickness)
    disc = ring(fs.root_radius, fs.hub_diameter / 2, fs.diaphragm_thickness)
    hub = ring(fs.hub_diameter / 2, fs.hub_bore_diameter / 2, fs.hub_length)
    return tube + disc + hub


# -- STEP ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["flexspline", "circular_spline"])
def test_step_holds_one_valid_named_ap214_solid_in_mm(built, steps, name):
    shape = steps[name]
    solids = sub_shapes(shape, TopAbs_SOLID)
    assert len(solids) == 1
    assert BRepCheck_Analyzer(solids[0]).IsValid()
    text = (built / f"{name}.step").read_text()
    assert "FILE_SCHEMA(('AUTOMOTIVE_DESIGN" in text        # AP214
    assert "SI_UNIT(.MILLI.,.METRE.)" in text
    assert f"PRODUCT('{name}','{name}'" in text


@pytest.mark.parametrize("name", ["flexspline", "circular_spline"])
def test_step_is_true_arcs_lines_planes_and_cylinders(steps, name):
    curves = {BRepAdaptor_Curve(TopoDS.Edge(e)).GetType() for e in sub_shapes(steps[name],
                                                                            TopAbs_EDGE)}
    surfaces = {BRepAdaptor_Surface(TopoDS.Face(f)).GetType()
                for f in sub_shapes(steps[name], TopAbs_FACE)}
    assert curves <= {GeomAbs_CurveType.GeomAbs_Line, GeomAbs_CurveType.GeomAbs_Circle}
    assert surfaces <= {GeomAbs_SurfaceType.GeomAbs_Plane, GeomAbs_SurfaceType.GeomAbs_Cylinder}


def test_flexspline_volume_is_section_area_times_width_plus_cup(steps, dims):
    fs, _ = dims
    ring = (fs_section_area(GEAR) - math.pi * fs.bore_radius**2) * fs.face_width
    expected = ring + cup_body_volume(fs)
    assert step_volume(steps["flexspline"]) == pytest.approx(expected, rel=1e-6)


def test_flexspline_toothed_ring_alone_matches_its_section(tmp_path):
    """The ring shape is the bare toothed section extruded: its volume is area x width."""
    from strainwave.cad.solids import build_flexspline
    from strainwave.export.cad_files import write_step

    fs = FlexsplineParams(shape="ring", face_width=5.0).resolve(GEAR)
    part = build_flexspline(GEAR, fs)
    shape = read_step(write_step(part.solid, tmp_path / "ring.step", "flexspline"))
    expected = (fs_section_area(GEAR) - math.pi * fs.bore_radius**2) * 5.0
    assert step_volume(shape) == pytest.approx(expected, rel=1e-6)
    # A negative control: a section area off by one root-arc sliver (1e-5) is caught.
    assert step_volume(shape) != pytest.approx(expected * (1 + 1e-5), rel=1e-6)


@pytest.mark.slow            # two more full solids and STEP round trips: 11 s in CI
def test_hat_flexspline_and_bolted_circular_spline(tmp_path, flank, analysis):
    """The other options, through a STEP round trip: the hat body as annular cylinders, the
    bolt holes as circles taken off the CS section."""
    from strainwave.cad.layout import drive_layout
    from strainwave.cad.solids import build_circular_spline, build_flexspline
    from strainwave.export.cad_files import write_step

    fs = FlexsplineParams(shape="hat").resolve(GEAR)
    hat = read_step(write_step(build_flexspline(GEAR, fs).solid, tmp_path / "hat.step", "fs"))
    rim_out = fs.flange_diameter / 2
    rim_in = rim_out - fs.flange_width
    body = (math.pi * (fs.root_radius**2 - fs.bore_radius**2)
            * (fs.cup_length - fs.face_width - fs.diaphragm_thickness)
            + math.pi * (rim_in**2 - fs.bore_radius**2) * fs.diaphragm_thickness
            + math.pi * (rim_out**2 - rim_in**2) * fs.flange_thickness)
    ring = (fs_section_area(GEAR) - math.pi * fs.bore_radius**2) * fs.face_width
    assert len(sub_shapes(hat, TopAbs_SOLID)) == 1
    assert step_volume(hat) == pytest.approx(ring + body, rel=1e-6)

    bolts = CircularSplineParams(bolt_holes=12, bolt_hole_diameter=3.4)
    cs = bolts.resolve(GEAR, fs)
    layout = drive_layout(GEAR, analysis.fits["exact"], FlexsplineParams(shape="hat"), bolts)
    bolted = read_step(write_step(build_circular_spline(layout).solid,
                                  tmp_path / "cs.step", "cs"))
    tip_r = float(np.hypot(*flank.tip_point))
    area = (math.pi * (cs.outer_diameter / 2) ** 2 - 12 * math.pi * 1.7**2
            - cs_hole_area(GEAR, flank, cs.root_radius, tip_r))
    assert step_volume(bolted) == pytest.approx(area * cs.face_width, rel=1e-6)
    # The holes sit on the bolt circle: 12 circles of radius 1.7 centred at its radius.
    circles = [BRepAdaptor_Curve(TopoDS.Edge(e)) for e in sub_shapes(bolted, TopAbs_EDGE)]
    holes = {(round(c.Circle().Radius(), 9), round(math.hypot(c.Circle().Location().X(),
                                                              c.Circle().Location().Y()), 9))
             for c in circles if c.GetType() == GeomAbs_CurveType.GeomAbs_Circle
             and abs(c.Circle().Radius() - 1.7) < 1e-9}
    assert holes == {(1.7, round(cs.bolt_circle_diameter / 2, 9))}


def test_circular_spline_volume_is_section_area_times_width(steps, dims, flank):
    _, cs = dims
    tip_r = float(np.hypot(*flank.tip_point))
    area = math.pi * (cs.outer_diameter / 2) ** 2 - cs_hole_area(GEAR, flank, cs.root_radius,
                                                                  tip_r)
    assert step_volume(steps["circular_spline"]) == pytest.approx(area * cs.face_width, rel=1e-6)


def count_teeth(edges: list[np.ndarray], radius: float, pitch: float) -> int:
    """Teeth of a section: crossings of the circle ``radius`` (two per tooth), checked to
    repeat with the pitch."""
    angles = []
    for pts in edges:
        r = np.hypot(pts[:, 0], pts[:, 1]) - radius
        for k in np.nonzero(np.sign(r[1:]) != np.sign(r[:-1]))[0]:
            t = r[k] / (r[k] - r[k + 1])
            p = pts[k] + t * (pts[k + 1] - pts[k])
            angles.append(math.atan2(-p[0], p[1]))
    phase = np.sort(np.remainder(angles, pitch))
    # Two crossings per pitch, each at one phase for every tooth: the pattern is regular.
    assert len(angles) % 2 == 0
    half = len(angles) // 2
    assert np.ptp(phase[:half]) < 1e-9 and np.ptp(phase[half:]) < 1e-9
    return half


def test_flexspline_mid_face_section_has_z1_teeth_and_the_design_radii(steps, dims):
    fs, _ = dims
    edges = section_points(steps["flexspline"], fs.face_width / 2)
    r_m, t = GEAR.neutral_radius, GEAR.tooth
    mid_depth = r_m + t.root_distance + t.whole_depth / 2
    assert count_teeth(edges, mid_depth, 2 * math.pi / GEAR.flexspline_teeth) == 160
    radius = np.concatenate([np.hypot(*e.T) for e in edges])
    outer = radius[radius > fs.bore_radius + fs.wall_thickness / 2]
    # The design's radii, from the tooth frame: corner A and root end D mapped to the ring.
    profile = DCAProfile(t)
    a, d = profile.point(0.0), profile.point(profile.length)
    assert abs(outer.max() - math.hypot(a[0], r_m + a[1])) < 0.1 * UM
    assert abs(outer.min() - math.hypot(d[0], r_m + d[1])) < 0.1 * UM
    assert abs(radius.min() - fs.bore_radius) < 0.1 * UM


def test_circular_spline_mid_face_section_has_z2_spaces_and_the_design_radii(steps, dims,
                                                                             flank):
    _, cs = dims
    edges = section_points(steps["circular_spline"], cs.face_width / 2)
    tip_r = float(np.hypot(*flank.tip_point))
    mid = 0.5 * (tip_r + cs.root_radius)
    assert count_teeth(edges, mid, 2 * math.pi / GEAR.circular_spline_teeth) == 162
    radius = np.concatenate([np.hypot(*e.T) for e in edges])
    inner = radius[radius < cs.outer_diameter / 2 - 1.0]
    # Default root radius: FS tip at the major axis + 0.25 m (written out independently).
    design_root = (math.hypot(DCAProfile(GEAR.tooth).point(0.0)[0], GEAR.neutral_radius + 0.9)
                   + GEAR.radial_deformation + 0.25 * GEAR.module)
    assert abs(cs.root_radius - design_root) < 1e-12
    assert abs(inner.max() - design_root) < 0.1 * UM
    assert abs(inner.min() - tip_r) < 0.1 * UM
    assert abs(radius.max() - cs.outer_diameter / 2) < 0.1 * UM


def _to_space_zero(points: np.ndarray, z2: int) -> np.ndarray:
    """Rotate each point into the frame of its nearest CS space and mirror left flanks to
    the right (x > 0)."""
    pitch = 2 * math.pi / z2
    angle = np.arctan2(-points[:, 0], points[:, 1])
    k = np.round(angle / pitch)
    c, s = np.cos(-k * pitch), np.sin(-k * pitch)
    local = np.c_[c * points[:, 0] - s * points[:, 1], s * points[:, 0] + c * points[:, 1]]
    local[:, 0] = np.abs(local[:, 0])
    return local


def test_circular_spline_flank_edges_lie_on_the_fitted_arcs(steps, dims, flank):
    _, cs = dims
    points = np.concatenate(section_points(steps["circular_spline"], cs.face_width / 2, 40))
    radius = np.hypot(*points.T)
    tip_r = float(np.hypot(*flank.tip_point))
    on_flanks = (radius > tip_r + 1e-6) & (radius < cs.root_radius - 1e-6)
    local = _to_space_zero(points[on_flanks], GEAR.circular_spline_teeth)
    r = np.hypot(*local.T)
    r_ts, r_te = np.hypot(*flank.tangent_start), np.hypot(*flank.tangent_end)
    d_concave = np.abs(np.hypot(*(local - flank.concave.center).T) - flank.concave.radius)
    d_convex = np.abs(np.hypot(*(local - flank.convex.center).T) - flank.convex.radius)
    line = flank.tangent_end - flank.tangent_start
    normal = np.array([-line[1], line[0]]) / np.hypot(*line)
    d_line = np.abs((local - flank.tangent_start) @ normal)
    deviation = np.where(r >= r_ts, d_concave, np.where(r <= r_te, d_convex, d_line))
    assert on_flanks.sum() > 162 * 2 * 3 * 30      # every space, both flanks, three edges
    assert deviation.max() < 0.1 * UM


def _polyline_distance(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    a, b = line[:-1], line[1:]
    d = b - a
    u = np.clip(np.einsum("mnk,nk->mn", points[:, None] - a[None], d)
                / np.einsum("nk,nk->n", d, d), 0.0, 1.0)
    foot = a[None] + u[..., None] * d[None]
    return np.hypot(*(points[:, None] - foot).transpose(2, 0, 1)).min(axis=1)


def test_circular_spline_edges_follow_the_active_ctp_within_the_fit_residual(steps, dims,
                                                                           flank, analysis):
    """The active CTP points (on the swept boundary) of CED-1 convex (fitted by the concave
    arc) and CED-2 convex (the convex arc)."""
    _, cs = dims
    # The right flank of space 0: edges in the window 0 < x < 0.4 near the flank radii,
    # then sampled densely (4000 points on < 0.3 mm: chord error far below 1 nm).
    def in_window(points: np.ndarray) -> bool:
        return bool(np.all((points[:, 0] > 0) & (points[:, 0] < 0.4)
                           & (np.abs(points[:, 1] - 25.75) < 0.3)))

    flank_edges = [sample(c, 4000) for c in section_curves(steps["circular_spline"],
                                                           cs.face_width / 2)
                   if in_window(sample(c, 5))]
    assert len(flank_edges) == 3      # concave arc, common tangent, convex arc
    result, keep = analysis.results["exact"], active_points(analysis.boundaries["exact"])
    for piece_name, fit in (("CED-1", flank.concave), ("CED-2", flank.convex)):
        points = result.piece(piece_name, "convex").points
        edge_pts, ctp = np.concatenate(flank_edges), points[keep(points)]
        assert len(ctp) == len(fit.residual_um) > 100
        # Points in chunks to bound the memory of the pairwise distances.
        distance = np.concatenate([_polyline_distance(ctp[i:i + 50], edge_pts)
                                   for i in range(0, len(ctp), 50)])
        assert np.all(distance <= np.abs(fit.residual_um) * UM + 0.1 * UM), piece_name


# -- STL -------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["flexspline", "circular_spline"])
def test_stl_is_watertight_and_its_volume_within_the_tolerance_bound(built, steps, dims, name):
    import trimesh

    mesh = trimesh.load_mesh(built / f"{name}.stl")
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.volume > 0                      # outward normals
    exact = step_volume(steps[name])
    # Every facet lies within the chordal tolerance of the surface, so the two volumes can
    # differ by at most tolerance x surface area.
    tolerance = 1e-3
    assert abs(mesh.volume - exact) <= tolerance * mesh.area
    # The tolerance was used: on a full circle of the part (FS bore, CS outside) at z = 0,
    # the largest chord's sagitta is at most the tolerance and not far below it.
    fs, cs = dims
    circle = fs.bore_radius if name == "flexspline" else cs.outer_diameter / 2
    v = mesh.vertices
    on_circle = (np.abs(np.hypot(v[:, 0], v[:, 1]) - circle) < 2e-5) & (np.abs(v[:, 2]) < 1e-4)
    angles = np.sort(np.arctan2(v[on_circle, 1], v[on_circle, 0]))
    largest_gap = np.diff(np.r_[angles, angles[0] + 2 * math.pi]).max()
    sagitta = circle * (1 - math.cos(largest_gap / 2))
    assert 0.1 * tolerance < sagitta <= tolerance


# -- FreeCAD, a real client ------------------------------------------------------------------

_FREECAD_SCRIPT = textwrap.dedent("""
    import json, os
    import Part
    report = {}
    for path in os.environ["SW_STEP_FILES"].split(os.pathsep):
        shape = Part.Shape()
        shape.read(path)
        report[os.path.basename(path)] = {"valid": shape.isValid(), "solids": len(shape.Solids),
                                          "volume": shape.Volume}
    with open(os.environ["SW_RESULT"], "w") as handle:
        json.dump(report, handle)
""")


def test_freecad_opens_both_step_files(built, dims, steps, tmp_path):
    freecad = shutil.which("freecadcmd")
    if freecad is None:
        if os.environ.get("CI") == "true":
            pytest.fail("freecadcmd is missing in CI: .ci/run must install freecad-python3")
        pytest.skip("freecadcmd not found (apt-get install freecad-python3)")
    script, result = tmp_path / "check.py", tmp_path / "result.json"
    script.write_text(_FREECAD_SCRIPT)
    files = [str(built / "flexspline.step"), str(built / "circular_spline.step")]
    # FreeCAD embeds the system Python: keep this interpreter's paths out of it.
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env.update(SW_STEP_FILES=os.pathsep.join(files), SW_RESULT=str(result))
    done = subprocess.run([freecad, str(script)], capture_output=True, text=True, env=env,
                          timeout=300, cwd=tmp_path)
    assert result.exists(), done.stdout[-2000:] + done.stderr[-2000:]
    report = json.loads(result.read_text())
    for name in ("flexspline", "circular_spline"):
        entry = report[f"{name}.step"]
        assert entry["valid"] and entry["solids"] == 1
        assert entry["volume"] == pytest.approx(step_volume(steps[name]), rel=1e-6)
