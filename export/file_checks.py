"""The checks of the part files against their design, file by file (for ``strainwave
verify``, :mod:`strainwave.export.verify`).

Every figure is measured on the files (:mod:`strainwave.cad.part_files` reads them and cuts
their sections, :mod:`strainwave.cad.file_geometry` measures the sections tooth by tooth) and
compared with what the design says (:func:`design_figures`: the DCA flank, and from the
design's layout the resolved part dimensions and the one CS flank object, the exact
principle's active CTP points); nothing is rebuilt. The tolerances are the design's
``[verify]`` keys (:class:`~strainwave.cad.params.VerifyParams`), the STL's the design's
``export.stl_tolerance``. A failing check's detail names the tooth and the figure.

Per part (flexspline, circular spline):

* ``<part>.step``: exactly one solid; valid (OCCT BRepCheck); lengths declared in mm; the
  teeth counted on the mid-face section (crossings of the mid-depth circle); the tip and root
  radius of every tooth; the face width of every tooth (a line along the axis through each
  tooth); the flank of every tooth against the design as normal deviations: the FS against
  the DCA profile, the CS against the conjugate profile (the active CTP points of the exact
  principle, moved by the design's ``circular_spline.flank_offset``);
* ``<part>.stl``: watertight, consistently wound and facing outwards; its mid-face section
  within the design's chordal tolerance (``export.stl_tolerance``) of the STEP section; its
  volume within chordal tolerance x area of the STEP solid's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from strainwave.cad.file_geometry import (STL_ROUNDING, UM, count_teeth, distance_to_loops,
                                          flank_deviation, nearest_tooth, tooth_radii)
from strainwave.cad.params import VerifyParams, flexspline_root_radius, flexspline_tip_radius
from strainwave.cad.part_files import (SectionError, axial_extents, section_loops,
                                       stl_section_points)
from strainwave.profiles import DCAProfile

from .report import Check

__all__ = ["DesignFigures", "design_figures", "PartSection", "step_checks", "stl_checks",
           "tooth_name"]


def _um(value: float) -> str:
    return f"{value * 1e3:+.3f} um"


@dataclass(frozen=True)
class DesignFigures:
    """What the design says about the part files, per part name (mm): tooth counts, tip
    and root radii, face widths, the right flank of tooth (space) 0 in the gear frame
    (the FS: the DCA profile on the ring; the CS: the active CTP points), the CS flank offset
    and the STL chordal tolerance."""

    teeth: dict[str, int]
    tip: dict[str, float]
    root: dict[str, float]
    face_width: dict[str, float]
    right_flank: dict[str, np.ndarray]
    flank_offset: float
    stl_tolerance: float


def design_figures(design, layout) -> DesignFigures:
    """The design's figures for the files, from the design and its ``layout``
    (:class:`~strainwave.cad.layout.DriveLayout`: the resolved dimensions and the CS flank
    as the circular spline is made, the exact principle's active-point fit)."""
    gear, flank = layout.gear, layout.flank
    profile = DCAProfile(gear.tooth)
    fs_flank = profile.evaluate(np.linspace(0.0, profile.length, 400)).point \
        + np.array([0.0, gear.neutral_radius])
    return DesignFigures(
        teeth={"flexspline": gear.flexspline_teeth, "circular_spline": gear.circular_spline_teeth},
        tip={"flexspline": flexspline_tip_radius(gear), "circular_spline": flank.tip_radius},
        root={"flexspline": flexspline_root_radius(gear), "circular_spline": flank.root_radius},
        face_width={"flexspline": layout.flexspline.face_width,
                    "circular_spline": layout.circular_spline.face_width},
        right_flank={"flexspline": fs_flank,
                     "circular_spline": np.vstack([flank.fit.concave_points,
                                                   flank.fit.convex_points])},
        flank_offset=flank.offset, stl_tolerance=design.export.stl_tolerance)


def tooth_name(part: str, tooth: int, side: int | None = None, z: int = 0) -> str:
    """FS tooth j (right/left flank); for the CS the flank of space k belongs to CS tooth k
    (the space's right flank) or k + 1 (its left flank)."""
    if part == "flexspline":
        return f"FS tooth {tooth}" + ("" if side is None else
                                      f", {('right', 'left')[side]} flank")
    if side is None:
        return f"CS tooth {tooth}"
    return f"CS tooth {(tooth + side) % z}, its flank on tooth space {tooth}"


def _probe_points(part: str, teeth: int, radius: float) -> np.ndarray:
    """One point per tooth at ``radius`` on the tooth's centre line (CS teeth lie half a
    pitch clockwise of their spaces)."""
    shift = 0.0 if part == "flexspline" else -0.5
    angle = 2 * math.pi * (np.arange(teeth) + shift) / teeth
    return radius * np.c_[-np.sin(angle), np.cos(angle)]


def _worst(values: np.ndarray, design: float) -> tuple[int, float]:
    """Index and size (mm) of the largest deviation from ``design``; a NaN (nothing there to
    measure) deviates by the whole design value."""
    error = np.where(np.isnan(values), abs(design), np.abs(values - design))
    k = int(np.argmax(error))
    return k, float(error[k])


def _found(value: float, design: float, missing: str) -> str:
    """A measured value (mm) and its deviation from ``design``, or ``missing`` for a NaN."""
    return missing if np.isnan(value) else f"{value:.6f} mm ({_um(value - design)})"


def _span(values: np.ndarray) -> list[float] | None:
    """[smallest, largest] of the measured values (mm), None when none was measured."""
    measured = values[~np.isnan(values)]
    return [float(measured.min()), float(measured.max())] if measured.size else None


@dataclass(frozen=True)
class PartSection:
    """A STEP part's mid-face section as the later checks need it: the section, its toothed
    loop and the flank deviations of every tooth."""

    section: Any
    loop: np.ndarray
    deviation: Any


def step_checks(part: str, step, expected: DesignFigures, tol: VerifyParams,
                 checks: list[Check], figures: dict[str, Any]) -> PartSection | None:
    """The checks of one STEP file (appended to ``checks``); its section for the STL and
    interference checks, None when it has no solid or no section could be cut."""
    name, z = f"{part}.step", expected.teeth[part]
    many = f"; the checks below use the largest, solid {step.main + 1}" \
        if len(step.solids) > 1 else ""
    checks.append(Check(f"{name}: solids in the file", len(step.solids), 1, "solids",
                        exact=True, detail=f"volumes {[round(v, 4) for v in step.volumes]} "
                                           f"mm^3{many}"))
    if not step.solids:
        return None
    solid = step.solids[step.main]
    checks.append(Check(f"{name}: the solid is valid (OCCT BRepCheck)",
                        int(step.valid[step.main]), 1, "solids", at_least=True))
    checks.append(Check(f"{name}: lengths in mm", int(step.in_mm),
                        1, "files", at_least=True, detail="the file declares "
                        + (", ".join(step.length_units) or "no length unit")))
    tip, root, width = expected.tip[part], expected.root[part], expected.face_width[part]
    mid_depth = 0.5 * (tip + root)
    extents = axial_extents(solid, _probe_points(part, z, mid_depth))
    widths = np.array([np.nan if e is None else e[1] - e[0] for e in extents])
    k, error = _worst(widths, width)
    found = _found(widths[k], width, "no material on its centre line")
    checks.append(Check(f"{name}: face width of every tooth", error / UM,
                        tol.face_width_tolerance / UM, "um",
                        detail=f"largest deviation at {tooth_name(part, k)}: {found}, design "
                               f"{width:.6f} mm (probed at r = {mid_depth:.4f} mm)"))
    hit = [e for e in extents if e is not None]
    figures["face_width_mm"] = _span(widths)
    # The section in the middle of the teeth as the file has them.
    z_mid = float(np.median([0.5 * (a + b) for a, b in hit])) if hit else 0.5 * width
    try:
        section = section_loops(solid, z_mid)
    except SectionError as err:
        checks.append(Check(f"{name}: a section at mid-face", 0, 1, "sections", at_least=True,
                            detail=str(err)))
        return None
    ring = section.toothed()
    loop = section.loops[ring]
    counted = count_teeth(loop, mid_depth)
    checks.append(Check(f"{name}: teeth counted on the section at z = {z_mid:.4f} mm",
                        counted, z, "teeth", exact=True,
                        detail=f"{counted} teeth ({2 * counted} crossings of the circle r = "
                               f"{mid_depth:.4f} mm); the design has {z}"))
    radii = tooth_radii(loop, z, internal=part == "circular_spline")
    for what, values, design_value in (("tip", radii.tip, tip), ("root", radii.root, root)):
        k, error = _worst(values, design_value)
        where = f"tooth space {k}" if what == "root" and part == "circular_spline" \
            else tooth_name(part, k)
        found = _found(values[k], design_value, "no point of the section in its sector")
        checks.append(Check(f"{name}: {what} radius of every tooth", error / UM,
                            tol.radius_tolerance / UM, "um",
                            detail=f"largest deviation at {where}: {found}, design "
                                   f"{design_value:.6f} mm"))
        figures[f"{what}_radius_mm"] = _span(values)
    # The CS is made with the design's flank offset (> 0 into its material): expected there.
    shift = expected.flank_offset if part == "circular_spline" else 0.0
    deviation = flank_deviation(loop, not section.holes[ring], expected.right_flank[part],
                                z).shifted(shift)
    k, side, worst = deviation.largest()
    profile = "the DCA profile" if part == "flexspline" else \
        "the conjugate profile (the exact principle's active CTP)"
    moved = f", moved by circular_spline.flank_offset = {shift / UM:g} um" if shift else ""
    checks.append(Check(f"{name}: flank of every tooth against {profile}", abs(worst) / UM,
                        tol.flank_tolerance / UM, "um",
                        detail=f"largest normal deviation at {tooth_name(part, k, side, z)}: "
                               f"{_um(worst)}, "
                               f"{'material added' if worst > 0 else 'material missing'}"
                               f"{moved}; {deviation.points} design points per flank"))
    figures.update(teeth=counted, section_z_mm=z_mid, section_edges=section.edge_types,
                   flank_deviation_um=[float(deviation.worst.min() / UM),
                                       float(deviation.worst.max() / UM)])
    return PartSection(section=section, loop=loop, deviation=deviation)


def stl_checks(part: str, mesh, step, cut: PartSection | None, expected: DesignFigures,
               checks: list[Check], figures: dict[str, Any]) -> None:
    """The checks of one STL file against the STEP file of the same part (appended to
    ``checks``)."""
    name = f"{part}.stl"
    chordal = expected.stl_tolerance
    closed = bool(mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0)
    checks.append(Check(f"{name}: watertight, consistently wound, facing outwards",
                        int(closed), 1, "meshes", at_least=True,
                        detail=f"{len(mesh.faces)} triangles; watertight {mesh.is_watertight}, "
                               f"winding consistent {mesh.is_winding_consistent}, volume "
                               f"{mesh.volume:.4f} mm^3"))
    figures.update(triangles=int(len(mesh.faces)), volume_mm3=float(mesh.volume),
                   area_mm2=float(mesh.area))
    if cut is not None:
        points = stl_section_points(mesh, cut.section.z)
        if len(points):
            gap = distance_to_loops(cut.section.loops, points)
            k = int(np.argmax(gap))
            tooth = int(nearest_tooth(points[k], expected.teeth[part],
                                      0.0 if part == "flexspline" else -0.5)[0])
            where = (f"at ({points[k, 0]:.4f}, {points[k, 1]:.4f}) mm, "
                     f"{tooth_name(part, tooth)}")
            value = float(gap[k])
        else:
            # Nothing of the part at that height: as far off as the part is large.
            value = max(float(np.hypot(*loop.T).max()) for loop in cut.section.loops)
            where = "nowhere: the STL has no facet at that height"
        checks.append(Check(f"{name}: section at z = {cut.section.z:.4f} mm within the chordal "
                            "tolerance of the STEP section", value / UM,
                            (chordal + STL_ROUNDING) / UM, "um",
                            detail=f"largest distance {where}; {len(points)} points; "
                                   f"export.stl_tolerance = {chordal / UM:g} um + float32 "
                                   f"rounding {STL_ROUNDING / UM:g} um"))
        figures["section_deviation_um"] = value / UM
    if step.solids:
        exact = step.volumes[step.main]
        bound = chordal * float(mesh.area)
        checks.append(Check(f"{name}: volume against the STEP solid",
                            abs(float(mesh.volume) - exact), bound, "mm^3",
                            detail=f"{float(mesh.volume):.4f} mm^3 against {exact:.4f} mm^3 "
                                   f"({float(mesh.volume) / exact - 1:+.2e}); bound: chordal "
                                   f"tolerance x area {mesh.area:.1f} mm^2"))


