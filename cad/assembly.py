"""The assembled drive for a visual check: the CS and the FS deformed at one WG angle.

The deformed FS keeps the exact tooth geometry: every tooth is the built tooth (the 8 exact
segments of :func:`strainwave.cad.outline.flexspline_outline`) moved rigidly by the placement
the solver and the interference check use; consecutive teeth are joined by a short line where
the rigid placements leave their root arcs a fraction of a micron apart. The deformed bore is
a B-spline through the bore's material points carried by the same deformation.
"""

from __future__ import annotations

import math

import manifold3d
import numpy as np
from build123d import Edge, Face, Solid, Vector, Wire, extrude

from strainwave.profiles import DeformationModel, DesignError
from strainwave.profiles.planar import rotation_matrix, signed_area

from .outline import Arc, Line, flexspline_outline
from .placement import ring_points, tooth_frames
from .solids import segment_edge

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
    # Where each tooth frame goes: its origin and the direction of its +x axis.
    origin, axis = tooth_frames(model, theta, np.arange(z1)).axes()
    segments = []
    for j in range(z1):
        rotation = rotation_matrix(math.atan2(axis[j, 1], axis[j, 0]))
        # Tooth 0 of the ring sits at its neutral point (0, r_m): into its tooth frame first.
        shift = origin[j] - rotation @ lift
        segments.extend(_moved(seg, rotation, shift) for seg in tooth)
    edges = []
    for k, seg in enumerate(segments):
        edges.append(segment_edge(seg))
        following = segments[(k + 1) % len(segments)]
        gap = float(np.hypot(*(following.start - seg.end)))
        if gap > 1e-9:
            edges.append(Edge.make_line(Vector(*seg.end, 0.0), Vector(*following.start, 0.0)))
    outer = Wire(edges)
    if not outer.is_closed:
        raise DesignError("the deformed FS section does not close into one wire")
    n = 4 * z1
    bore = ring_points(model, theta, 2 * math.pi * np.arange(n) / n,
                       np.array([0.0, bore_radius - gear.neutral_radius]))
    inner = Wire([Edge.make_spline([Vector(x, y, 0.0) for x, y in bore], periodic=True)])
    face = Face(outer, [inner])
    return Solid(extrude(face, face_width).wrapped)


def _clean_polygon(points: np.ndarray, spacing: float = 1e-6) -> np.ndarray:
    """Drop vertices closer than ``spacing`` (mm) to the previous one: OCCT refuses edges
    shorter than its confusion tolerance (1e-7 mm), and booleans leave such near-duplicates."""
    points = np.asarray(points, dtype=float)
    keep = [0]
    for i in range(1, len(points)):
        if np.hypot(*(points[i] - points[keep[-1]])) > spacing:
            keep.append(i)
    if len(keep) > 1 and np.hypot(*(points[keep[-1]] - points[keep[0]])) <= spacing:
        keep.pop()
    return points[keep]


def overlap_solids(regions, face_width: float, simplify: float = 5e-5) -> list[Solid]:
    """Extrude overlap regions into solids from z = 0 to ``face_width`` (mm) for the assembly.

    ``regions``: one sequence of closed contours (n, 2) per region, the outside first, any
    others holes (as :class:`~strainwave.cad.clearance.OverlapRegion` holds them). Each is
    first simplified to within ``simplify`` mm (default 0.05 um, a tenth of the default
    interference tolerance): the 5 um samples of a flank sliver would otherwise give some
    80 side faces per region and tens of MB of STEP for a visual check; the area moves by
    about 0.2 % on the reference gear's 5 um overlaps. Regions that collapse to fewer than
    3 distinct points are left out. A region whose simplified outline OCCT will not make a
    valid solid of is extruded unsimplified; each connected piece becomes its own solid.

    Raises
    ------
    DesignError
        When a region gives no valid solid, simplified or not.
    """
    solids = []
    for contours in regions:
        exact = manifold3d.CrossSection([np.asarray(c, dtype=float) for c in contours])
        made = _extruded(exact.simplify(simplify), face_width) if simplify > 0 else None
        if not made:
            # Simplifying a sliver a micron thin can leave loops OCCT will not make a face
            # of, or none: the unsimplified outline then (more faces, but a valid solid).
            made = _extruded(exact, face_width)
        if made is None:
            raise DesignError("an overlap region does not extrude into a valid solid")
        solids.extend(made)
    return solids


def _extruded(section: manifold3d.CrossSection, face_width: float) -> list[Solid] | None:
    """One solid per connected piece of ``section`` (its outside and holes), or None when
    OCCT does not make a valid solid of one of them. Pieces under 3 points are left out."""
    solids = []
    for piece in section.decompose():
        # Outside first: the contour of the largest area.
        loops = sorted((_clean_polygon(c) for c in piece.to_polygons()),
                       key=lambda c: -abs(signed_area(c)))
        loops = [loop for loop in loops if len(loop) >= 3]
        if not loops:
            continue
        try:
            wires = [Wire.make_polygon([Vector(x, y, 0.0) for x, y in loop], close=True)
                     for loop in loops]
            solid = Solid(extrude(Face(wires[0], wires[1:]), face_width).wrapped)
        except Exception:           # OCCT refuses the face: treated as not valid
            return None
        if not solid.is_valid:
            return None
        solids.append(solid)
    return solids
