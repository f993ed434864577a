"""``cs_flank_points.csv``: nominal points and unit normals on one flank of each part, for
inspection (a CMM programme, a profile projector overlay).

Points are on the flanks *as built*, in the gear frame (CS frame, mm): the right flank of
CS tooth space 0 (on +Y) and the right flank of FS tooth 0 of the undeformed ring (on +Y),
each from its root end to its tip end, ``step`` mm apart along the arc length on every
segment (both ends of a segment included). The normal is the unit normal out of the part's
material (into the CS tooth space; out of the FS tooth). Every row says where its geometry
came from and how far that source may lie from the theory it stands for:

* CS concave and convex arc: circles fitted to the active conjugate (CTP) points, the
  tolerance is the fit's largest residual (um) before any ``circular_spline.flank_offset``
  (the offset is a design choice, given in its own column);
* CS common tangent: the line tangent to both fitted arcs; its tolerance is the larger of the
  two fits' residuals (it is not fitted to CTP points itself);
* FS: the double-circular-arc design tooth itself, exact (0 um).

Columns: ``part, segment, s_mm, x_mm, y_mm, normal_x, normal_y, source, tolerance_um,
flank_offset_um``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from strainwave.cad.outline import Arc, Segment

from .tables import write_csv

__all__ = ["FLANK_POINT_COLUMNS", "flank_points", "write_flank_points_csv"]

FLANK_POINT_COLUMNS = ("part", "segment", "s_mm", "x_mm", "y_mm", "normal_x", "normal_y",
                       "source", "tolerance_um", "flank_offset_um")
_NAMES = ("concave_arc", "common_tangent", "convex_arc")


def _samples(segment: Segment, step: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Points, unit tangents (in the segment's direction) and the length of one segment."""
    if isinstance(segment, Arc):
        start = math.atan2(*(segment.start - segment.center)[::-1])
        sweep = segment.sweep
        length = abs(sweep) * segment.radius
        t = start + sweep * np.linspace(0.0, 1.0, max(int(math.ceil(length / step)), 1) + 1)
        radial = np.c_[np.cos(t), np.sin(t)]
        points = segment.center + segment.radius * radial
        tangents = np.sign(sweep) * np.c_[-radial[:, 1], radial[:, 0]]
        return points, tangents, length
    chord = segment.end - segment.start
    length = float(np.hypot(*chord))
    u = np.linspace(0.0, 1.0, max(int(math.ceil(length / step)), 1) + 1)
    return segment.start + u[:, None] * chord, np.tile(chord / length, (len(u), 1)), length


def flank_points(part: str, flank: tuple[Segment, ...], sources: tuple[str, str, str],
                 tolerances_um: tuple[float, float, float], flank_offset: float = 0.0,
                 step: float = 0.01) -> list[list]:
    """Rows of :data:`FLANK_POINT_COLUMNS` for one flank: its three segments (concave arc,
    common tangent, convex arc) from the root end to the tip end; ``s_mm`` is the arc length
    from the root end. The normal is the tangent turned clockwise: out of the material for
    a right flank run from root to tip (the FS tooth and the CS tooth space alike)."""
    rows, travelled = [], 0.0
    for name, segment, source, tolerance in zip(_NAMES, flank, sources, tolerances_um):
        points, tangents, length = _samples(segment, step)
        s = travelled + np.linspace(0.0, length, len(points))
        for k in range(len(points)):
            rows.append([part, name, float(s[k]), float(points[k, 0]), float(points[k, 1]),
                         float(tangents[k, 1]), float(-tangents[k, 0]), source,
                         float(tolerance), flank_offset * 1e3])
        travelled += length
    return rows


def write_flank_points_csv(path: str | Path, cs_flank: tuple[Segment, ...], fit,
                           fs_flank: tuple[Segment, ...], flank_offset: float,
                           step: float = 0.01) -> Path:
    """Write ``cs_flank_points.csv``: the CS flank as built (root to tip, the ``flank`` of
    :class:`~strainwave.cad.outline.CircularSplineOutline`), whose arcs come from ``fit``
    (the :class:`~strainwave.profiles.fitting.CSFlank` before the offset), and the FS right
    flank (root to tip); ``flank_offset`` in mm. Returns ``path``."""
    concave, convex = fit.concave.max_um, fit.convex.max_um
    cs = flank_points("circular_spline", cs_flank,
                      ("circle fitted to the active CED-1 CTP of the FS convex arc",
                       "common tangent of the two fitted circles",
                       "circle fitted to the active CED-2 CTP of the FS convex arc"),
                      (concave, max(concave, convex), convex), flank_offset, step)
    fs = flank_points("flexspline", fs_flank, ("design tooth (exact)",) * 3, (0.0, 0.0, 0.0),
                      0.0, step)
    return write_csv(path, list(FLANK_POINT_COLUMNS), cs + fs)
