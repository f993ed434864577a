"""The overlap solids of the assembled drive: the 2D overlap regions of the interference
check, extruded (the deformed FS is :mod:`strainwave.cad.deformed_flexspline`)."""

from __future__ import annotations

import manifold3d
import numpy as np
from build123d import Face, Solid, Vector, Wire, extrude

from strainwave.profiles import DesignError
from strainwave.profiles.planar import signed_area

__all__ = ["overlap_solids"]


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
