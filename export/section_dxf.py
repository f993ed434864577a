"""The mid-face sections of the parts as DXF drawings, for wire EDM and CAM.

Each section is drawn from the exact outline of :mod:`strainwave.cad.outline` (the loop the
solid was extruded from), not from a mesh or a B-rep section: every arc is a DXF ``ARC``
(centre, radius, start and end angle, counter-clockwise as DXF requires), every straight
segment a ``LINE``, and a full circle (the FS bore, the CS outside, the bolt holes) a
``CIRCLE``; no splines, no polylines. Consecutive entities of a loop share their end points,
so every loop is closed. Units: mm (``$INSUNITS`` = 4, ``$MEASUREMENT`` = 1, metric).

Layers: ``TEETH`` (the toothed loop), ``BORE`` (FS), ``OUTSIDE`` and ``BOLT_HOLES`` (CS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import ezdxf
import numpy as np

from strainwave.cad.outline import Arc, Segment
from strainwave.cad.solids import bolt_hole_centres

__all__ = ["SectionCircle", "write_section_dxf", "write_part_sections"]

#: DXF code of millimetres in ``$INSUNITS``.
_MILLIMETRES = 4


@dataclass(frozen=True)
class SectionCircle:
    """A full circle of a section: centre (mm), radius (mm) and its layer."""

    center: tuple[float, float]
    radius: float
    layer: str


def _degrees(arc: Arc, point: np.ndarray) -> float:
    return math.degrees(math.atan2(*(point - arc.center)[::-1])) % 360.0


def write_section_dxf(path: str | Path, loop: tuple[Segment, ...] | list[Segment],
                      circles: list[SectionCircle], title: str) -> Path:
    """Write one section: the closed ``loop`` of arcs and lines (layer ``TEETH``) and the
    full ``circles``; ``title`` goes into the drawing's header comment. Returns ``path``.

    Raises
    ------
    ValueError
        When ``loop`` does not close (a segment that does not start where the previous one
        ends).
    """
    for previous, segment in zip(loop, [*loop[1:], loop[0]]):
        if not np.array_equal(previous.end, segment.start):
            raise ValueError(f"{title}: the section loop is not closed at {segment.start}")
    document = ezdxf.new("R2010", setup=False)
    document.header["$INSUNITS"] = _MILLIMETRES
    document.header["$MEASUREMENT"] = 1
    document.header["$PROJECTNAME"] = title
    for layer in {"TEETH", *(c.layer for c in circles)}:
        document.layers.add(layer)
    space = document.modelspace()
    for segment in loop:
        if isinstance(segment, Arc):
            # DXF arcs run counter-clockwise from the start angle to the end angle.
            first, last = ((segment.start, segment.end) if segment.ccw
                           else (segment.end, segment.start))
            space.add_arc(tuple(segment.center), segment.radius, _degrees(segment, first),
                          _degrees(segment, last), dxfattribs={"layer": "TEETH"})
        else:
            space.add_line(tuple(segment.start), tuple(segment.end),
                           dxfattribs={"layer": "TEETH"})
    for circle in circles:
        space.add_circle(circle.center, circle.radius, dxfattribs={"layer": circle.layer})
    path = Path(path)
    document.saveas(path)
    return path


def write_part_sections(folder: str | Path, flexspline, circular_spline, fs_dims,
                        cs_dims) -> list[Path]:
    """``flexspline_section.dxf`` and ``circular_spline_section.dxf`` of two
    :class:`~strainwave.cad.solids.PartSolid` (their outlines) with the full circles of
    their dimensions: the FS bore; the CS outside and bolt holes. Returns the two paths."""
    folder = Path(folder)
    bore = [SectionCircle((0.0, 0.0), fs_dims.bore_radius, "BORE")]
    holes = [SectionCircle((float(x), float(y)), cs_dims.bolt_hole_diameter / 2, "BOLT_HOLES")
             for x, y in bolt_hole_centres(cs_dims)]
    outside = [SectionCircle((0.0, 0.0), cs_dims.outer_diameter / 2, "OUTSIDE"), *holes]
    return [write_section_dxf(folder / "flexspline_section.dxf", flexspline.outline.segments,
                              bore, "strainwave flexspline, mid-face section, mm"),
            write_section_dxf(folder / "circular_spline_section.dxf",
                              circular_spline.outline.segments, outside,
                              "strainwave circular spline, mid-face section, mm")]
