"""Flexspline and circular-spline solids (build123d direct API on OCCT).

Each toothed section is ONE closed wire of exact edges (one edge per segment of
:mod:`~strainwave.cad.outline`: circles and lines, no B-splines), made into a planar face
with its holes and extruded once; fusing hundreds of tooth solids is what this avoids
(issue 4 measured 4 to 6 s for such a fuse; the one wire takes 0.1 s here). The cup or
hat body of the flexspline is a solid of revolution of an (r, z) polygon, fused once with
the toothed ring.

Frames: gear axis = +Z, the section in the XY plane at z = 0, tooth/space 0 on +Y. The FS
toothed ring spans 0 <= z <= face width (the open end at z = 0) and its body continues to
z = cup length; the CS spans 0 <= z <= its face width.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from build123d import Axis, Edge, Face, Plane, Solid, Vector, Wire
from OCP.BOPAlgo import BOPAlgo_GlueShift
from OCP.BRepAlgoAPI import BRepAlgoAPI_Fuse
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.GC import GC_MakeArcOfCircle
from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Pnt
from OCP.TopAbs import TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS
from OCP.collections import List_TopoDS_Shape

from strainwave.profiles import DesignError, GearParams

from .layout import DriveLayout
from .outline import Arc, Segment, ToothedOutline, flexspline_outline
from .params import CircularSplineDimensions, FlexsplineDimensions

__all__ = ["PartSolid", "DriveParts", "build_flexspline", "build_circular_spline", "build_parts",
           "section_wire", "segment_edge", "flexspline_body_profile", "revolved_volume",
           "bolt_hole_centres"]


@dataclass(frozen=True)
class PartSolid:
    """One part: the build123d solid and the figures it is checked against.

    Attributes
    ----------
    name : str
        ``"flexspline"`` or ``"circular_spline"``; also the solid's label (the STEP name).
    solid : build123d.Solid
    outline : ToothedOutline
        The exact toothed section loop.
    section_area : float
        Area of the toothed section (teeth, rim and holes accounted), mm^2.
    face_width : float
        Axial length of the toothed section (mm).
    body_volume : float
        Volume of the FS cup/hat body beyond the toothed ring (0 for a ring or the CS), mm^3.
    expected_volume : float
        section_area * face_width + body_volume, in closed form (mm^3).
    """

    name: str
    solid: Solid
    outline: ToothedOutline
    section_area: float
    face_width: float
    body_volume: float

    @property
    def expected_volume(self) -> float:
        return self.section_area * self.face_width + self.body_volume


def segment_edge(segment: Segment) -> Edge:
    """The exact B-rep edge of one outline segment, running from its start to its end."""
    start = gp_Pnt(float(segment.start[0]), float(segment.start[1]), 0.0)
    end = gp_Pnt(float(segment.end[0]), float(segment.end[1]), 0.0)
    if isinstance(segment, Arc):
        circle = gp_Circ(gp_Ax2(gp_Pnt(float(segment.center[0]), float(segment.center[1]), 0.0),
                                gp_Dir(0.0, 0.0, 1.0)), segment.radius)
        # Always make the counter-clockwise arc (GC_MakeArcOfCircle with sense False does
        # not give the clockwise arc from start to end) and reverse the edge for a clockwise
        # one.
        if segment.ccw:
            return Edge(BRepBuilderAPI_MakeEdge(GC_MakeArcOfCircle(circle, start, end, True)
                                                .Value()).Edge())
        edge = BRepBuilderAPI_MakeEdge(GC_MakeArcOfCircle(circle, end, start, True).Value()).Edge()
        return Edge(TopoDS.Edge(edge.Reversed()))
    return Edge.make_line(Vector(start.X(), start.Y(), 0.0), Vector(end.X(), end.Y(), 0.0))


def section_wire(outline: ToothedOutline) -> Wire:
    """The outline as one closed wire of exact edges (one per segment)."""
    wire = Wire([segment_edge(seg) for seg in outline.segments])
    if not wire.is_closed:
        raise DesignError("the toothed section does not close into one wire")
    return wire


def _one_valid_solid(shape, what: str) -> Solid:
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    solids = []
    while explorer.More():
        solids.append(explorer.Current())
        explorer.Next()
    if len(solids) != 1 or not BRepCheck_Analyzer(solids[0]).IsValid():
        raise DesignError(f"the {what} solid came out as {len(solids)} solid(s)"
                          + ("" if len(solids) != 1 else " that OCCT finds invalid"))
    return Solid(solids[0])


def flexspline_body_profile(dims: FlexsplineDimensions) -> list[tuple[float, float]]:
    """(r, z) polygon of the cup or hat body behind the toothed ring (empty for a ring).

    The wall continues the rim under the teeth at the same thickness (bore radius to root
    radius) from z = face_width to the bottom; the cup closes with the diaphragm and an
    inward boss (hub) with its bore, the hat turns outward into a flange web and rim.
    """
    r_in, r_out = dims.bore_radius, dims.root_radius
    b, length, t = dims.face_width, dims.cup_length, dims.diaphragm_thickness
    if dims.shape == "ring":
        return []
    if dims.shape == "cup":
        hub, bore, hub_len = dims.hub_diameter / 2, dims.hub_bore_diameter / 2, dims.hub_length
        return [(r_in, b), (r_out, b), (r_out, length), (bore, length), (bore, length - hub_len),
                (hub, length - hub_len), (hub, length - t), (r_in, length - t)]
    rim_out = dims.flange_diameter / 2
    rim_in = rim_out - dims.flange_width
    rim_len = dims.flange_thickness
    return [(r_in, b), (r_out, b), (r_out, length - t), (rim_in, length - t),
            (rim_in, length - rim_len), (rim_out, length - rim_len), (rim_out, length),
            (r_in, length)]


def revolved_volume(profile: list[tuple[float, float]]) -> float:
    """Volume (mm^3) of the solid of revolution of a closed (r, z) polygon about the z axis:
    2 pi times the first moment of its area about the axis (Pappus), in closed form."""
    if not profile:
        return 0.0
    moment = 0.0
    for (r0, z0), (r1, z1) in zip(profile, profile[1:] + profile[:1]):
        moment += (r0 + r1) * (r0 * z1 - r1 * z0)
    return abs(2 * math.pi * moment / 6)


def _fuse(first, second):
    fuse = BRepAlgoAPI_Fuse()
    arguments, tools = List_TopoDS_Shape(), List_TopoDS_Shape()
    arguments.Append(first)
    tools.Append(second)
    fuse.SetArguments(arguments)
    fuse.SetTools(tools)
    # The body only touches the ring on the plane z = face width: the glue option skips the
    # face-face intersection work a general fuse would do (0.7 s instead of 1.3 s here).
    fuse.SetGlue(BOPAlgo_GlueShift)
    fuse.SetRunParallel(True)
    fuse.Build()
    if not fuse.IsDone():
        raise DesignError("the flexspline body could not be fused with its toothed ring")
    return fuse.Shape()


def build_flexspline(gear: GearParams, dims: FlexsplineDimensions) -> PartSolid:
    """The undeformed (as machined) flexspline with all z1 teeth.

    Raises
    ------
    DesignError
        When the flank is not monotone in radius on the ring or OCCT cannot make one valid
        solid.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> from strainwave.cad.params import FlexsplineParams
    >>> dims = FlexsplineParams(shape="ring").resolve(REFERENCE_GEAR)
    >>> part = build_flexspline(REFERENCE_GEAR, dims)
    >>> print(abs(part.solid.volume / part.expected_volume - 1) < 1e-9)
    True
    """
    outline = flexspline_outline(gear)
    bore = Wire.make_circle(dims.bore_radius, Plane.XY)
    face = Face(section_wire(outline), [bore])
    ring = Solid.extrude(face, Vector(0.0, 0.0, dims.face_width))
    profile = flexspline_body_profile(dims)
    shape = ring.wrapped
    if profile:
        polygon = Wire.make_polygon([Vector(r, 0.0, z) for r, z in profile], close=True)
        body = Solid.revolve(Face(polygon), 360.0, Axis.Z)
        shape = _fuse(ring.wrapped, body.wrapped)
    solid = _one_valid_solid(shape, "flexspline")
    solid.label = "flexspline"
    area = outline.area - math.pi * dims.bore_radius**2
    return PartSolid(name="flexspline", solid=solid, outline=outline, section_area=area,
                     face_width=dims.face_width, body_volume=revolved_volume(profile))


def build_circular_spline(layout: DriveLayout) -> PartSolid:
    """The circular spline of ``layout``: z2 internal teeth from its CS flank (fitted arcs and
    their common tangent, extended to the CS radii), the outer diameter and the optional
    axial bolt holes."""
    dims = layout.circular_spline
    outline = layout.flank.outline
    outer_r = dims.outer_diameter / 2
    holes = bolt_hole_centres(dims)
    hole_r = dims.bolt_hole_diameter / 2
    inner = [section_wire(outline)]
    inner.extend(Wire.make_circle(hole_r, Plane(origin=(x, y, 0.0))) for x, y in holes)
    face = Face(Wire.make_circle(outer_r, Plane.XY), inner)
    solid = _one_valid_solid(Solid.extrude(face, Vector(0.0, 0.0, dims.face_width)).wrapped,
                             "circular spline")
    solid.label = "circular_spline"
    area = math.pi * outer_r**2 - outline.area - len(holes) * math.pi * hole_r**2
    return PartSolid(name="circular_spline", solid=solid, outline=outline, section_area=area,
                     face_width=dims.face_width, body_volume=0.0)


@dataclass(frozen=True)
class DriveParts:
    """Both parts of a drive and the layout they were made from."""

    layout: DriveLayout
    flexspline: PartSolid
    circular_spline: PartSolid

    def __iter__(self):
        """(flexspline, circular spline), in that order."""
        return iter((self.flexspline, self.circular_spline))


def build_parts(layout: DriveLayout) -> DriveParts:
    """The flexspline and the circular spline of ``layout``."""
    return DriveParts(layout=layout, flexspline=build_flexspline(layout.gear, layout.flexspline),
                      circular_spline=build_circular_spline(layout))


def bolt_hole_centres(dims: CircularSplineDimensions) -> np.ndarray:
    """(n, 2) centres of the CS bolt holes (mm), the first half a hole pitch counter-clockwise
    from +Y."""
    n = dims.bolt_holes
    angle = 2 * math.pi * (np.arange(n) + 0.5) / n
    r = dims.bolt_circle_diameter / 2
    return np.c_[-r * np.sin(angle), r * np.cos(angle)]
