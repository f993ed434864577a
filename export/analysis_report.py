"""The meshing analysis as JSON-ready data and as a readable table (um for clearances)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from strainwave.profiles import ParameterError
from strainwave.profiles.analysis import MeshingAnalysis, analyze, analyze_fits
from strainwave.profiles.swept import UNDERCUT_TOLERANCE_MM

from .solution import arc_dict

if TYPE_CHECKING:
    from .design import Design

__all__ = ["cs_tooth_span", "analyze_design", "analysis_to_dict", "analysis_table",
           "COMBINATIONS"]

#: (CS principle, kinematics) in the order of the report columns.
COMBINATIONS: tuple[tuple[str, str], ...] = (("exact", "exact"), ("approximate", "approximate"),
                                             ("approximate", "exact"), ("exact", "approximate"))


def cs_tooth_span(design: "Design") -> tuple[float | None, float]:
    """The radial span of the CS tooth as ``design`` builds it (mm): its tip radius when the
    design gives one (None: the end of each principle's fitted flank) and its root radius.

    Raises
    ------
    ParameterError
        When the tip radius is not below the root radius (the parts refuse it too, but only
        once a flank is fitted: this is before any solve).
    """
    cs = design.circular_spline
    root = cs.root_radius if cs.root_radius is not None else cs.default_root_radius(design.gear)
    if cs.tip_radius is not None and cs.tip_radius >= root:
        raise ParameterError("circular_spline.root_radius", root,
                             f"must exceed circular_spline.tip_radius = {cs.tip_radius:.6f} mm",
                             "mm")
    return cs.tip_radius, root


def analyze_design(design: "Design", fits: dict | None = None,
                   progress=None) -> MeshingAnalysis:
    """The meshing analysis of ``design``, its CTP pieces judged within the radial span of
    the CS tooth as the design builds it (:func:`cs_tooth_span`). ``fits``: both principles'
    fits of this design (:func:`~strainwave.profiles.flank.fit_principles`) when the caller
    has them (a build solves once), else solved here."""
    tip, root = cs_tooth_span(design)
    if fits is None:
        return analyze(design.gear, design.solver, progress=progress, cs_tip_radius=tip,
                       cs_root_radius=root)
    return analyze_fits(fits, progress=progress, cs_tip_radius=tip, cs_root_radius=root)


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def _um(value: float) -> float | None:
    return None if not np.isfinite(value) else float(value * 1e3)


def analysis_to_dict(analysis: MeshingAnalysis) -> dict[str, Any]:
    """One JSON object: backlash table, CTP piece classes, trajectories, CS flanks."""
    deg = math.degrees(1.0)
    exact_table = analysis.backlash["exact", "exact"]
    rows = []
    for i in range(analysis.teeth):
        row: dict[str, Any] = {"tooth": int(exact_table.tooth[i]),
                               "phi_deg": float(exact_table.phi[i] * deg),
                               "phi1_exact_deg": float(exact_table.phi1[i] * deg)}
        for cs, kin in COMBINATIONS:
            table = analysis.backlash[cs, kin]
            row[f"{cs}_on_{kin}_um"] = _um(table.normal[i])
        for cs, kin in COMBINATIONS:
            table = analysis.backlash[cs, kin]
            row[f"{cs}_on_{kin}_circumferential_um"] = _um(table.circumferential[i])
        rows.append(row)
    pieces = []
    for principle, classes in analysis.classes.items():
        for c in classes:
            pieces.append({"principle": principle, "domain": c.domain, "segment": c.segment,
                           "status": c.status, "max_depth_um": _finite(c.max_depth_um),
                           "min_depth_um": _finite(c.min_depth_um),
                           "undercut_fraction": _finite(c.undercut_fraction),
                           "undercut_radius_mm": list(c.undercut_radius_mm)
                           if c.undercut_radius_mm else None,
                           "points": c.points, "points_in_span": c.points_in_span})
    spans = {p: {"tip_radius_mm": span.tip_radius, "root_radius_mm": _finite(span.root_radius)}
             for p, span in analysis.spans.items()}
    trajectories = {}
    for principle, tr in analysis.trajectories.items():
        trajectories[principle] = {
            "wg_deg": [float(v * deg) for v in tr.wave_generator_angle],
            "phi1_deg": [float(v * deg) for v in tr.phi1],
            "tip_mm": [[float(x), float(y)] for x, y in tr.tip_center],
            "conjugate_s_mm": [[float(v) for v in c] for c in tr.conjugate_s],
            "conjugate_segment": tr.conjugate_segment,
            "nearest_s_mm": [float(v) for v in tr.nearest_s],
            "clearance_um": [_um(v) for v in tr.gap],
        }
    boundary = {}
    for principle, b in analysis.boundaries.items():
        boundary[principle] = {src: [list(r) for r in b.runs(src)]
                               for src in ("tip corner", "tip flat", "convex", "tangent",
                                           "concave", "root corner") if b.runs(src)}
    flanks = {p: {"concave": arc_dict(f.concave) | {"fitted_to": "CED-1 convex (active points)"},
                  "convex": arc_dict(f.convex) | {"fitted_to": "CED-2 convex (active points)"},
                  "tangent_length_mm": f.tangent_length,
                  "tip_radius_mm": analysis.flank_curves[p].tip_radius,
                  "root_radius_mm": analysis.flank_curves[p].root_radius}
              for p, f in analysis.flanks.items()}
    band = exact_table.band
    return {
        "units": {"length": "mm", "angle": "deg", "clearance": "um"},
        "definitions": {
            "backlash": "signed shortest distance between the FS right flank of tooth i at WG "
                        "angle 0 and the CS flank of the tooth space it sits in; > 0 "
                        "clearance, < 0 interference. '<cs>_on_<kinematics>' is the CS made "
                        "with principle <cs> evaluated with the <kinematics> deformation model",
            "circumferential": f"smallest arc length between the flanks on circles of radius "
                               f"{band[0]:.4f} to {band[1]:.4f} mm (CS pitch circle +- 0.05 mm);"
                               " null where the FS flank does not reach the band",
            "cs_flank": "two fitted arcs and their common tangent, fitted to the CTP points on "
                        "the swept boundary only (active)",
            "ctp_pieces": "each CTP piece against the region the FS tooth sweeps over a WG "
                          "turn, judged only at its points within the CS tooth's radial span "
                          "(cs_tooth_span_mm: from the CS tip circle up to its root circle, "
                          "where the CS has material; null root: no limit). depth: the "
                          "Euclidean distance from a point to the swept region's boundary, "
                          "> 0 inside (the FS would cut it away); max/min_depth_um, "
                          "undercut_fraction (share of points_in_span deeper than "
                          "undercut_tolerance_um) and undercut_radius_mm are over the points "
                          "in the span; status 'off span': no point in it",
            "undercut_tolerance_um": UNDERCUT_TOLERANCE_MM * 1e3,
            "wg_deg": "WG angle, negative on the side where the right flank meshes",
        },
        "teeth_in_depth": analysis.teeth,
        "backlash": rows,
        "cs_tooth_span_mm": spans,
        "ctp_pieces": pieces,
        "swept_boundary_sources_mm": boundary,
        "cs_flanks": flanks,
        "trajectory": trajectories,
        "seconds": analysis.seconds,
    }


def analysis_table(analysis: MeshingAnalysis) -> str:
    """Backlash and undercut tables for a terminal."""
    deg = math.degrees(1.0)
    head = " ".join(f"{cs[:5]}/{kin[:5]:<5}" for cs, kin in COMBINATIONS)
    lines = [f"backlash (um) of teeth 1..{analysis.teeth} at WG angle 0; columns CS/kinematics",
             f"{'tooth':>5} {'phi (deg)':>9}  {head}"]
    for i in range(analysis.teeth):
        t = analysis.backlash["exact", "exact"]
        values = " ".join(f"{analysis.backlash[c].normal[i] * 1e3:11.3f}" for c in COMBINATIONS)
        lines.append(f"{int(t.tooth[i]):5d} {t.phi[i] * deg:9.3f}  {values}")
    lines += ["", "CTP pieces against the swept region, within the CS tooth's radial span "
              f"(depth: distance to the swept boundary; undercut: deeper than "
              f"{UNDERCUT_TOLERANCE_MM * 1e3:.1f} um inside)"]
    for principle, classes in analysis.classes.items():
        span = analysis.spans[principle]
        lines.append(f"  {principle}: CS tooth from its tip r = {span.tip_radius:.4f} mm to its "
                     f"root r = {span.root_radius:.4f} mm")
        for c in classes:
            where = (f", undercut from r = {c.undercut_radius_mm[0]:.4f} to "
                     f"{c.undercut_radius_mm[1]:.4f} mm ({c.undercut_fraction:.0%} of its "
                     f"{c.points_in_span} points in the span)" if c.undercut_radius_mm else "")
            depth = (f"max depth {c.max_depth_um:9.3f} um" if c.points_in_span
                     else "no point in the span")
            lines.append(f"  {principle:<11} {c.domain} {c.segment:<8} {c.status:<8} "
                         f"{depth}{where}")
    b = analysis.boundaries["exact"]
    corners = ", ".join(f"{lo:.4f}-{hi:.4f}" for lo, hi in b.runs("tip corner") if hi - lo > 1e-3)
    lines += ["", f"swept boundary (exact) formed by the FS tip corner at r = {corners} mm"]
    return "\n".join(lines)
