"""The assembled drive for a visual check: the solids of ``assembly.step`` and
``assembly.FCStd``, made once for both files.

* ``circular_spline`` (grey): the CS as built;
* ``flexspline_deformed`` (blue): the FS tooth ring deformed at the worst WG angle of the
  check (or a chosen one), one shell with annular end faces
  (:func:`~strainwave.cad.deformed_flexspline.deformed_flexspline_solid`);
* ``overlap_1``, ``overlap_2``, ... (red): each 2D overlap region of the check at that angle
  (of 1e-6 mm^2 or more), extruded over the band both parts share;
* in ``assembly.FCStd`` only, a hidden group ``flexspline_steps`` with the FS at 12 more WG
  angles over one lobe, a whole number of CS pitches apart (k 360/z2 deg after the worst
  angle): there the deformed ring is the same solid turned by the WG angle difference, so
  each step is an ``App::Link`` to ``flexspline_deformed`` with its own placement (a step
  where the check's model does not repeat so gets its own solid). Showing one step at a time
  (space bar in the tree) steps the FS through the mesh.

In FreeCAD 0.20 ``assembly.FCStd`` opens with the names and colours under the default
preferences; ``assembly.step`` keeps them only with "Enable STEP compound merge" off
(Edit > Preferences > Import-Export > STEP), otherwise FreeCAD merges every STEP file into one
grey compound. Overlap solids also get red edges: their faces lie on the faces of the parts,
and the edges FreeCAD draws over coplanar faces keep them visible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from strainwave.cad.assembly import overlap_solids
from strainwave.cad.deformed_flexspline import deformed_flexspline_solid, repeats_by_turning
from strainwave.cad.topology import MIN_FACE_AREA

from .freecad_document import FreeCADGroup, FreeCADObject, write_fcstd

__all__ = ["CS_COLOUR", "FS_COLOUR", "OVERLAP_COLOUR", "AssemblySolids", "assembly_solids",
           "step_products", "write_assembly_document"]

#: sRGB colours of the assembly's parts.
CS_COLOUR = (0.6, 0.6, 0.65)
FS_COLOUR = (0.2, 0.5, 0.9)
OVERLAP_COLOUR = (1.0, 0.0, 0.0)
#: How many more WG angles the FCStd shows the FS at.
STEPS = 12


@dataclass(frozen=True)
class AssemblySolids:
    """The solids of the assembly files, mm; angles in rad.

    ``steps``: the extra WG angles of the FS (the document's hidden group), each with
    whether the FS there is ``flexspline`` turned by ``step - angle`` (else the document
    builds its own solid, by ``model`` with ``bore_radius`` and ``face_width``).
    """

    angle: float
    circular_spline: object
    flexspline: object
    overlaps: tuple[object, ...]
    steps: tuple[tuple[float, bool], ...]
    model: object = field(repr=False, compare=False)
    bore_radius: float = 0.0
    face_width: float = 0.0


def step_angles(angle: float, circular_spline_teeth: int, count: int = STEPS) -> np.ndarray:
    """``count`` WG angles after ``angle`` (rad) over one lobe (half a turn), evenly spaced
    by a whole number of CS pitches (6 pitches, 13.33 deg, for z2 = 162)."""
    pitches = max(1, (circular_spline_teeth // 2) // (count + 1))
    return angle + 2 * math.pi * pitches * np.arange(1, count + 1) / circular_spline_teeth


def assembly_solids(model, regions, circular_spline, angle: float, bore_radius: float,
                    face_width: float, band_width: float, count: int = STEPS) -> AssemblySolids:
    """Build the assembly at WG ``angle`` (rad): ``model`` the check's deformation model,
    ``regions`` its overlap regions at that angle (:class:`~strainwave.cad.interference.
    OverlapRegion`), ``circular_spline`` the CS solid; the FS ring's bore radius and face
    width, and the axial ``band_width`` of the overlaps (mm).

    Raises
    ------
    DesignError
        When a solid cannot be made.
    """
    flexspline = deformed_flexspline_solid(model, angle, bore_radius, face_width)
    # A region smaller than the smallest face a written solid may have (1 um x 1 um) is left
    # out: it could not be seen, and its end faces would break that rule.
    kept = [region.contours for region in regions if region.area >= MIN_FACE_AREA]
    overlaps = overlap_solids(kept, band_width)
    angles = step_angles(angle, model.gear.circular_spline_teeth, count)
    repeats = repeats_by_turning(model, angle, angles)
    return AssemblySolids(angle=float(angle), circular_spline=circular_spline,
                          flexspline=flexspline, overlaps=tuple(overlaps),
                          steps=tuple((float(t), bool(r)) for t, r in zip(angles, repeats)),
                          model=model, bore_radius=bore_radius, face_width=face_width)


def step_products(solids: AssemblySolids) -> list[tuple[object, str, tuple[float, float, float]]]:
    """(shape, name, colour) of every product of ``assembly.step``."""
    products = [(solids.circular_spline, "circular_spline", CS_COLOUR),
                (solids.flexspline, "flexspline_deformed", FS_COLOUR)]
    products += [(solid, f"overlap_{i}", OVERLAP_COLOUR)
                 for i, solid in enumerate(solids.overlaps, 1)]
    return products


def write_assembly_document(solids: AssemblySolids, path: str | Path, design_name: str) -> Path:
    """Write ``assembly.FCStd`` (:mod:`strainwave.export.freecad_document`): the products of
    :func:`step_products` as named, coloured objects and the hidden group of FS steps."""
    objects = [FreeCADObject(name, name, shape=shape, colour=colour,
                             line_colour=colour if colour == OVERLAP_COLOUR else (0.1, 0.1, 0.1))
               for shape, name, colour in step_products(solids)]
    members = []
    for k, (theta, repeats) in enumerate(solids.steps, 1):
        name, label = f"flexspline_step_{k}", f"flexspline at WG {math.degrees(theta):.2f} deg"
        if repeats:
            objects.append(FreeCADObject(name, label, link="flexspline_deformed",
                                         turn=theta - solids.angle, visible=False))
        else:
            own = deformed_flexspline_solid(solids.model, theta, solids.bore_radius,
                                            solids.face_width)
            objects.append(FreeCADObject(name, label, shape=own, colour=FS_COLOUR,
                                         visible=False))
        members.append(name)
    group = FreeCADGroup("flexspline_steps",
                         f"flexspline at {len(members)} more WG angles (hidden)", tuple(members),
                         visible=False)
    comment = (f"strainwave {design_name}: the CS, the FS deformed at WG "
               f"{math.degrees(solids.angle):.2f} deg, {len(solids.overlaps)} overlap solids "
               "(red); mm")
    return write_fcstd(path, objects, [group], label=f"{design_name} assembly", comment=comment)
