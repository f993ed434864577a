"""The deformed flexspline as one clean solid, and the topology rules of every written solid
(issue 17): one shell, annular end faces (teeth and bore on one planar face), no face under
1e-6 mm^2, no self-intersecting end-face wire; the old constructions fail the same check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from build123d import Edge, Solid, Vector, Wire
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
from OCP.TopAbs import TopAbs_SHELL
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from strainwave.cad.deformed_flexspline import (deformed_flexspline_segments,
                                                deformed_flexspline_solid, placed_teeth,
                                                repeats_by_turning)
from strainwave.cad.placement import ring_points
from strainwave.cad.outline import Line, loop_area
from strainwave.cad.params import FlexsplineParams
from strainwave.cad.solids import planar_face, segments_wire
from strainwave.cad.topology import MIN_FACE_AREA, solid_topology, topology_problems
from strainwave.profiles import REFERENCE_GEAR as GEAR
from strainwave.profiles.planar import rotate

DIMS = FlexsplineParams().resolve(GEAR)


def _bore_wire(model, theta: float) -> Wire:
    n = 4 * GEAR.flexspline_teeth
    bore = ring_points(model, theta, 2 * math.pi * np.arange(n) / n,
                       np.array([0.0, DIMS.bore_radius - GEAR.neutral_radius]))
    return Wire([Edge.make_spline([Vector(x, y, 0.0) for x, y in bore], periodic=True)])


def _old_joint_line_section(model, theta: float) -> list:
    """The construction before issue 17: rigid teeth, every joint closed by a line (across a
    crossing too, which makes a tiny self-intersecting loop)."""
    placed = [segment for tooth in placed_teeth(model, theta) for segment in tooth]
    loop = []
    for k, s in enumerate(placed):
        loop.append(s)
        following = placed[(k + 1) % len(placed)]
        if np.hypot(*(following.start - s.end)) > 1e-9:
            loop.append(Line(s.end, following.start))
    return loop


def _solid_of(model, theta: float, loop) -> Solid:
    face = planar_face(segments_wire(loop), [_bore_wire(model, theta)])
    return Solid.extrude(face, Vector(0.0, 0.0, DIMS.face_width))


@pytest.fixture(scope="module")
def exact(models):
    return models["exact", "ellipse"]


WORST_DEG = 170.0        # the reference gear's worst WG angle: two joints crossed there
SLOW = pytest.mark.slow   # 1.3 s a solid: the default run builds the worst angle's only


@pytest.fixture(scope="module")
def deformed(exact):
    """The deformed FS at a WG angle (deg), each built once."""
    built = {}

    def at(deg: float) -> Solid:
        if deg not in built:
            built[deg] = deformed_flexspline_solid(exact, math.radians(deg), DIMS.bore_radius,
                                                   DIMS.face_width)
        return built[deg]
    return at


@pytest.fixture(scope="module")
def old_at_worst(exact) -> Solid:
    theta = math.radians(WORST_DEG)
    return _solid_of(exact, theta, _old_joint_line_section(exact, theta))


@pytest.mark.parametrize("deg", [WORST_DEG, *(pytest.param(d, marks=SLOW)
                                              for d in (0.0, 45.0, 91.5, 300.0))])
def test_deformed_fs_is_one_shell_with_annular_end_faces(deformed, deg):
    solid = deformed(deg)
    topology = solid_topology(solid)
    assert topology_problems(topology, 2) == []
    assert topology.shells == 1 and topology.end_face_wires == ((2,), (2,))
    assert topology.smallest_face_area > 10 * MIN_FACE_AREA     # joint lines >= 10 nm
    assert solid.is_valid


def test_deformed_fs_keeps_the_volume_of_the_old_construction(deformed, old_at_worst):
    """The joint-line construction's volume to 1e-9 at WG 170 deg, where it crossed itself
    at two joints (0 deg, where it crossed nowhere: the slow test below)."""
    assert deformed(WORST_DEG).volume == pytest.approx(old_at_worst.volume, rel=1e-9)


@SLOW
def test_deformed_fs_keeps_the_volume_where_no_joint_crossed(exact, deformed):
    theta = 0.0
    old = _solid_of(exact, theta, _old_joint_line_section(exact, theta))
    assert deformed(0.0).volume == pytest.approx(old.volume, rel=1e-9)


def test_the_old_construction_fails_the_check_where_its_joints_cross(old_at_worst):
    """Negative control: the joint-line section at WG 170 deg crosses itself (the STEP reader
    split that face into a toothed disc and a bore disc, issue 17)."""
    assert topology_problems(solid_topology(old_at_worst), 2) == ["2 self-intersecting wires"]


def test_a_disc_with_a_zero_thickness_void_fails_the_check(exact):
    """Negative control: the shape the STEP reader made of the old ring (a filled toothed
    disc and a void shell of the bore whose caps lie on the end faces): two shells, each end
    two stacked faces of one wire each."""
    theta = math.radians(170.0)
    outer = segments_wire(deformed_flexspline_segments(exact, theta))
    disc = Solid.extrude(planar_face(outer, []), Vector(0.0, 0.0, DIMS.face_width))
    void = Solid.extrude(planar_face(_bore_wire(exact, theta), []),
                         Vector(0.0, 0.0, DIMS.face_width))
    shells = []
    for solid in (disc, void):
        explorer = TopExp_Explorer(solid.wrapped, TopAbs_SHELL)
        shells.append(TopoDS.Shell(explorer.Current()))
    maker = BRepBuilderAPI_MakeSolid(shells[0])
    maker.Add(TopoDS.Shell(shells[1].Reversed()))
    hollow = Solid(maker.Solid())
    assert hollow.volume == pytest.approx(disc.volume - void.volume, rel=1e-6)
    problems = topology_problems(solid_topology(hollow), 2)
    assert problems[0] == "2 shells, not 1"
    assert "the lowest end: planar faces with [1, 1] wires, not one face with 2" in problems


def test_joints_are_lines_over_gaps_and_crossings_elsewhere(exact):
    """The section is one closed loop; neighbouring rigid teeth leave gaps of up to 0.7 um,
    closed by lines, and cross at two joints at WG 170 deg, cut at the crossing."""
    theta = math.radians(170.0)
    loop = deformed_flexspline_segments(exact, theta)
    assert all(np.array_equal(a.end, b.start) for a, b in zip(loop, (*loop[1:], loop[0])))
    tooth_lines = 2 * GEAR.flexspline_teeth
    joints = sum(isinstance(s, Line) for s in loop) - tooth_lines
    assert joints == GEAR.flexspline_teeth - 2
    lengths = [float(np.hypot(*(s.end - s.start))) for s in loop if isinstance(s, Line)]
    assert 1e-5 <= min(lengths) and max(lengths) < 0.1
    # Green's theorem on the exact loop, against the joint-line loop: the two crossings'
    # loops are all that differ (far below 1e-9 of the section).
    old = loop_area(_old_joint_line_section(exact, theta))
    assert abs(loop_area(loop) - old) < 1e-9 * 159.6


def test_the_ring_repeats_turned_by_whole_cs_pitches(models):
    pitch = 2 * math.pi / GEAR.circular_spline_teeth
    base = math.radians(170.0)
    for principle in ("exact", "approximate"):
        model = models[principle, "ellipse"]
        steps = base + pitch * np.array([6, 36, 72])
        assert repeats_by_turning(model, base, steps).all()
        # Negative control: half a pitch off, the teeth are elsewhere.
        assert not repeats_by_turning(model, base, steps + pitch / 2).any()
    # The turned solid is the solid built at that angle (vertices as point sets, mm).
    exact = models["exact", "ellipse"]
    here = deformed_flexspline_segments(exact, base + 6 * pitch)
    turned = [rotate(s.start, 6 * pitch) for s in deformed_flexspline_segments(exact, base)]
    starts = np.array([s.start for s in here])
    gap = np.hypot(*(starts[:, None, :] - np.array(turned)[None]).transpose(2, 0, 1)).min(axis=1)
    assert gap.max() < 1e-9


@SLOW
def test_approximate_deformation_ring_bridges_its_minor_axis_gap(models):
    """The approximate model's tangential displacement does not close at the minor axis: the
    two teeth there are 12.7 um apart; the ring still closes, one shell."""
    model = models["approximate", "ellipse"]
    solid = deformed_flexspline_solid(model, 0.0, DIMS.bore_radius, DIMS.face_width)
    assert topology_problems(solid_topology(solid), 2) == []
