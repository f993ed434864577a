"""The assembled drive for a visual check: the CS and the FS deformed at one WG angle.

The deformed FS keeps the exact tooth geometry: every tooth is the built tooth (the 8 exact
segments of :func:`strainwave.cad.outline.flexspline_outline`) moved rigidly by the placement
the solver and the interference check use; consecutive teeth are joined by a short line where
the rigid placements leave their root arcs a fraction of a micron apart. The deformed bore is
a B-spline through the bore's material points carried by the same deformation.
"""

from __future__ import annotations

import math

import numpy as np
from build123d import Edge, Face, Solid, Vector, Wire, extrude

from strainwave.profiles import DeformationModel, DesignError

from .interference import place_fs_teeth_points
from .outline import Arc, Line, _rotation, flexspline_outline
from .solids import _edge

__all__ = ["deformed_flexspline_solid", "overlap_solids"]


def _moved(segment, rotation: np.ndarray, shift: np.ndarray):
    if isinstance(segment, Arc):
        return Arc(rotation @ segment.center + shift, segment.radius,
                   rotation @ segment.start + shift, rotation @ segment.end + shift, segment.ccw)
    return Line(rotation @ segment.start + shift, rotation @ segment.end + shift)


def deformed_flexspline_solid(model: DeformationModel, theta: float, bore_radius: float,
                              face_width: float) -> Solid:
    """The FS tooth ring deformed at WG angle ``theta`` (rad), extruded to ``face_width``."""
    gear = model.gear
    z1 = gear.flexspline_teeth
    tooth = flexspline_outline(gear).segments[:8]
    lift = np.array([0.0, gear.neutral_radius])
    # Where each tooth frame goes: the origin and the +x axis of the tooth frame, placed.
    origin = place_fs_teeth_points(model, theta, 2 * math.pi * np.arange(z1) / z1, np.zeros(2))
    axis = place_fs_teeth_points(model, theta, 2 * math.pi * np.arange(z1) / z1,
                                 np.array([1.0, 0.0]))
    segments = []
    for j in range(z1):
        turn = math.atan2(*(axis[j] - origin[j])[::-1])
        rotation = _rotation(turn)
        # Tooth 0 of the ring sits at its neutral point (0, r_m): into its tooth frame first.
        shift = origin[j] - rotation @ lift
        segments.extend(_moved(seg, rotation, shift) for seg in tooth)
    edges = []
    for k, seg in enumerate(segments):
        edges.append(_edge(seg))
        following = segments[(k + 1) % len(segments)]
        gap = float(np.hypot(*(following.start - seg.end)))
        if gap > 1e-9:
            edges.append(Edge.make_line(Vector(*seg.end, 0.0), Vector(*following.start, 0.0)))
    outer = Wire(edges)
    if not outer.is_closed:
        raise DesignError("the deformed FS section does not close into one wire")
    n = 4 * z1
    bore = place_fs_teeth_points(model, theta, 2 * math.pi * np.arange(n) / n,
                                 np.array([0.0, bore_radius - gear.neutral_radius]))
    inner = Wire([Edge.make_spline([Vector(x, y, 0.0) for x, y in bore], periodic=True)])
    face = Face(outer, [inner])
    return Solid(extrude(face, face_width).wrapped)


def overlap_solids(polygons: list[np.ndarray], face_width: float) -> list[Solid]:
    """Extrude overlap regions (closed polygons, mm) into solids for the assembly."""
    solids = []
    for poly in polygons:
        if len(poly) < 3:
            continue
        wire = Wire.make_polygon([Vector(x, y, 0.0) for x, y in poly], close=True)
        solids.append(Solid(extrude(Face(wire), face_width).wrapped))
    return solids

