"""The interference check's files: ``interference.csv`` and ``assembly.step``.

* ``interference.csv``: one row per sampled WG angle, units in the column names.
  ``fs_tooth``, ``cs_tooth`` are the pair that has the smallest clearance at that angle (the
  deepest overlap when there is one), the pair ``min_clearance_um`` belongs to;
  ``overlap_volume_mm3`` is the 3D overlap on the part meshes, empty where it was not
  computed. Floats at ``repr`` precision (read back bit for bit), as the other CSV tables.
* ``assembly.step``: the CS (``circular_spline``, grey), the FS deformed at the worst angle
  or a chosen one (``flexspline_deformed``, blue) and every overlap region at that angle as
  its own red solid (``overlap_1``, ...; none when nothing overlaps), for a visual check in
  FreeCAD. The overlap solids are the 2D check's overlap regions (deeper than its 0.25 um
  area depth, outlines sampled every 5 um) extruded over the axial band both parts share.

Both write to the path given; the caller makes the set atomic (a temporary folder first).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .report import Check

__all__ = ["CSV_COLUMNS", "interference_verdict", "check_to_dict", "write_interference_csv",
           "AssemblyFile", "write_interference_assembly", "CS_COLOUR", "FS_COLOUR",
           "OVERLAP_COLOUR"]

CSV_COLUMNS = ("wg_angle_deg", "overlap_area_mm2", "overlap_volume_mm3", "min_clearance_um",
               "fs_tooth", "cs_tooth")
#: sRGB colours of the assembly's products.
CS_COLOUR = (0.6, 0.6, 0.65)
FS_COLOUR = (0.2, 0.5, 0.9)
OVERLAP_COLOUR = (1.0, 0.0, 0.0)


def write_interference_csv(report, path: str | Path) -> Path:
    """Write the sweep of ``report`` (an :class:`~strainwave.cad.check.InterferenceReport`)
    as CSV: a header row (:data:`CSV_COLUMNS`), then one row per WG angle; returns
    ``path``."""
    from .tables import write_csv

    sweep = report.sweep
    volume = {row.index: row.overlap_volume for row in report.volume_check
              if row.index is not None}
    rows = ([math.degrees(float(angle)), float(sweep.overlap_area[a]), volume.get(a),
             float(sweep.min_clearance[a]) * 1e3, *sweep.clearance_pair[a]]
            for a, angle in enumerate(sweep.angles))
    return write_csv(path, list(CSV_COLUMNS), rows)


@dataclass(frozen=True)
class AssemblyFile:
    """What :func:`write_interference_assembly` wrote: the file, the WG angle (rad) and the
    number of red overlap solids."""

    path: Path
    angle: float
    overlaps: int


def write_interference_assembly(parts, settings, sweep, path: str | Path,
                                angle: float | None = None) -> AssemblyFile:
    """Write ``assembly.step`` of the built ``parts`` (a :class:`~strainwave.cad.solids.
    DriveParts`) checked with ``settings`` at WG ``angle`` (rad; default the worst angle of
    the 2D ``sweep``). The FS is deformed by the settings' model (:func:`~strainwave.cad.
    assembly.deformed_flexspline_solid`, its toothed ring).

    Raises
    ------
    OSError
        When OCCT cannot write the file.
    DesignError
        When a solid cannot be made.
    """
    from strainwave.cad.assembly import deformed_flexspline_solid, overlap_solids
    from strainwave.cad.check import overlap_regions
    from strainwave.profiles import deformation_model

    from .cad_files import write_assembly_step

    layout = parts.layout
    theta = float(sweep.angles[sweep.worst_index]) if angle is None else float(angle)
    fs_dims = layout.flexspline
    flexspline = deformed_flexspline_solid(deformation_model(layout.gear, settings.principle),
                                           theta, fs_dims.bore_radius, fs_dims.face_width)
    regions = overlap_regions(layout, settings, theta)
    solids = overlap_solids([region.contours for region in regions], layout.band_width)
    products = [(parts.circular_spline.solid, "circular_spline", CS_COLOUR),
                (flexspline, "flexspline_deformed", FS_COLOUR)]
    products += [(solid, f"overlap_{i}", OVERLAP_COLOUR) for i, solid in enumerate(solids, 1)]
    write_assembly_step(products, path, "assembly")
    return AssemblyFile(path=Path(path), angle=theta, overlaps=len(solids))


def interference_verdict(report) -> Check:
    """The check's verdict as a :class:`~strainwave.export.report.Check` (um): the deepest
    overlap over the sweep against the tolerance, naming the tooth pair and the WG angle."""
    sweep = report.sweep
    k = int(np.argmin(sweep.min_clearance))
    fs_tooth, cs_tooth = sweep.clearance_pair[k]
    depth_um = max(0.0, -float(sweep.min_clearance[k]) * 1e3)
    return Check(f"interference: deepest FS/CS overlap over one WG turn ({report.principle} "
                 f"deformation, {len(sweep.angles)} angles)", depth_um, report.tolerance * 1e3,
                 "um", detail=f"smallest signed clearance of all tooth pairs "
                              f"{sweep.min_clearance[k] * 1e3:+.3f} um, FS tooth {fs_tooth} "
                              f"against CS tooth {cs_tooth} at WG "
                              f"{math.degrees(sweep.angles[k]):.2f} deg; deeper than the "
                              "tolerance is interference")


def check_to_dict(report) -> dict:
    """The JSON object of a check (degrees, um, mm^2, mm^3)."""
    sweep = report.sweep
    worst = report.worst
    return {
        "principle": report.principle,
        "tolerance_um": report.tolerance * 1e3,
        "interference": report.interference,
        "angles_deg": [math.degrees(a) for a in sweep.angles],
        "overlap_area_mm2": [float(v) for v in sweep.overlap_area],
        "min_clearance_um": [float(v * 1e3) for v in sweep.min_clearance],
        "worst_pair": [list(p) for p in sweep.clearance_pair],
        "worst": {"angle_deg": math.degrees(worst["angle"]), "fs_tooth": worst["fs_tooth"],
                  "cs_tooth": worst["cs_tooth"], "overlap_area_mm2": worst["overlap_area"],
                  "overlap_volume_mm3": worst["overlap_volume"],
                  "min_clearance_um": worst["min_clearance"] * 1e3},
        "volume_check": [_volume_row(row) for row in report.volume_check],
        "mesh_check": {"triangles": dict(report.mesh.triangles),
                       "stl_tolerance_um": report.mesh.tolerance * 1e3,
                       "stl_angular_tolerance_deg": math.degrees(report.mesh.angular_tolerance),
                       "band_mm": list(report.mesh.band), "seconds": report.mesh.seconds},
        "face_width_mm": report.face_width,
        "definitions": {
            "min_clearance_um": "smallest signed distance between the FS teeth (flanks, tip) "
                                "and the CS outline at that angle; < 0 is the overlap depth",
            "interference": "true when some overlap is deeper than tolerance_um",
            "worst_pair": "(FS tooth, CS tooth) where min_clearance_um is reached",
            "volume_check": "overlap_volume_mm3: the FS band deformed at angle_deg against the "
                            "CS, on the triangulations the STL files hold (mesh_check); "
                            "area_times_width_mm3: the 2D overlap area times the band width; "
                            "section_*: the extruded 10 um sections, intersected in 3D and 2D",
            "wg": "WG angle counter-clockwise from its position with tooth #1 on the major "
                  "axis; the FS turns by -angle/ratio (CS fixed)",
        },
    }


def _volume_row(row) -> dict:
    return {"angle_deg": math.degrees(row.angle), "overlap_volume_mm3": row.overlap_volume,
            "area_times_width_mm3": row.area_times_width,
            "relative_difference": row.relative_difference,
            "section_volume_mm3": row.section_volume,
            "section_area_times_width_mm3": row.section_area_times_width,
            "pairs": [{"fs_tooth": i, "cs_tooth": k, "overlap_volume_mm3": v}
                      for (i, k), v in sorted(row.pair_volume.items())],
            "seconds": row.seconds}
