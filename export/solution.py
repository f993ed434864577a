"""The conjugate solution as JSON-ready data and as a readable table.

Angles leave the program in degrees, lengths in mm, fit residuals in microns (the keys say
which). ``strainwave solve`` shows both CS flank fits of the solution: to all CTP points of
CED-1 convex and CED-2 convex (the paper's recipe) and to the active ones only (on the swept
boundary), the fit the analysis uses and the parts are made from (exact principle).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from strainwave.cad.flank import BUILT_PRINCIPLE
from strainwave.profiles import ConjugateResult, DesignError
from strainwave.profiles.fitting import CSFlank
from strainwave.profiles.flank import FitPoints, FlankFit, fit_active_flank, fit_all_points

__all__ = ["solution_to_dict", "solution_table", "fit_flanks", "fits_to_dict", "arc_dict"]

#: What each fit of :func:`fit_flanks` was fitted to, in the order they are shown.
FIT_NOTES: dict[str, str] = {
    "all": "all CTP points of CED-1 convex and CED-2 convex (the paper's recipe)",
    "active": "the active CTP points only, those on the swept boundary (errata 6), as the "
              "meshing analysis fits them",
}


def fit_flanks(result: ConjugateResult) -> dict[FitPoints, tuple[FlankFit | None, str]]:
    """Both CS flank fits of ``result``, "all" and "active": each the fit, or None and the
    reason when it cannot be made."""
    fits: dict[FitPoints, tuple[FlankFit | None, str]] = {}
    for points, fit in (("all", fit_all_points), ("active", fit_active_flank)):
        try:
            fits[points] = (fit(result), "")
        except DesignError as err:
            fits[points] = (None, str(err))
    return fits


def parts_fit(result: ConjugateResult) -> dict[str, Any]:
    """The fit the parts are made from, and whether it is a fit of ``result``."""
    return {"principle": BUILT_PRINCIPLE, "method": "kinematic", "points": "active",
            "this_solution": (result.principle, result.method) == (BUILT_PRINCIPLE,
                                                                    "kinematic")}


def _range(values: np.ndarray, scale: float = 1.0) -> list[float] | None:
    return [float(values.min() * scale), float(values.max() * scale)] if values.size else None


def _pairs(points: np.ndarray) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in points]


def arc_dict(fit) -> dict[str, Any]:
    """One fitted circle (:class:`~strainwave.profiles.fitting.CircleFit`): centre and radius
    (mm), residuals (um) and how many points it was fitted to."""
    return {"center_mm": [float(v) for v in fit.center], "radius_mm": fit.radius,
            "rms_um": fit.rms_um, "max_um": fit.max_um, "points": int(fit.residual_um.size)}


def fits_to_dict(result: ConjugateResult,
                 fits: dict[FitPoints, tuple[FlankFit | None, str]]) -> dict[str, Any]:
    """Both fits of :func:`fit_flanks` as JSON: per fit what it was fitted to, the arcs with
    the points fitted and the CTP points of their piece, the tangent, or why it failed; and
    which fit the parts are made from."""
    out: dict[str, Any] = {}
    for points, (fit, message) in fits.items():
        entry: dict[str, Any] = {"fitted_to": FIT_NOTES[points], "message": message}
        if fit is not None:
            concave_ctp, convex_ctp = fit.ctp_points
            entry |= {"concave": arc_dict(fit.flank.concave) | {"ctp_points": concave_ctp},
                      "convex": arc_dict(fit.flank.convex) | {"ctp_points": convex_ctp},
                      "tangent_length_mm": fit.flank.tangent_length}
        out[points] = entry
    return out | {"parts": parts_fit(result)}


def solution_to_dict(result: ConjugateResult, flank: CSFlank | None, flank_message: str = "",
                     seconds: float | None = None) -> dict[str, Any]:
    """One JSON object: principle, method, root histogram, CEDs with CTPs, CS arcs, time."""
    deg = math.degrees(1.0)
    domains = []
    for domain in result.domains:
        segments = []
        for piece in domain.pieces:
            segments.append({
                "segment": piece.segment,
                "points": piece.size,
                "s_mm": _range(piece.s),
                "phi1_deg": _range(piece.phi1, deg),
                "wave_generator_deg": _range(piece.wave_generator_angle, deg),
                "max_residual_mm_per_rad": float(piece.residual.max()) if piece.size else None,
                "ctp_mm": _pairs(piece.points),
            })
        domains.append({"name": domain.name, "segments": segments})
    cs_arcs: dict[str, Any] | None = None
    if flank is not None:
        cs_arcs = {
            "concave": arc_dict(flank.concave) | {"fitted_to": "CED-1 convex"},
            "convex": arc_dict(flank.convex) | {"fitted_to": "CED-2 convex"},
            "tangent": {"start_mm": [float(v) for v in flank.tangent_start],
                        "end_mm": [float(v) for v in flank.tangent_end],
                        "length_mm": flank.tangent_length},
        }
    gear = result.gear
    return {
        "principle": result.principle,
        "method": result.method,
        "units": {"length": "mm", "angle": "deg", "residual": "um"},
        "frame": "CS frame (errata 4): origin at the gear centre, Y2 along the axis of the CS "
                 "tooth space that receives FS tooth #1 at WG angle 0; right flank of the FS "
                 "tooth; phi1 from the WG major axis, counter-clockwise positive",
        "gear": {"module_mm": gear.module, "flexspline_teeth": gear.flexspline_teeth,
                 "circular_spline_teeth": gear.circular_spline_teeth,
                 "neutral_radius_mm": gear.neutral_radius,
                 "radial_deformation_mm": gear.radial_deformation,
                 "wave_generator_law": gear.wave_generator.law,
                 "reduction_ratio": gear.reduction_ratio},
        "success": result.success,
        "status": result.status,
        "message": result.message,
        "s_samples": int(result.s.size),
        "roots_per_s": {str(k): v for k, v in result.root_count_histogram.items()},
        "max_residual_mm_per_rad": result.max_residual,
        "domains": domains,
        "cs_arcs": cs_arcs,
        "cs_arcs_message": flank_message,
        "seconds": result.seconds if seconds is None else seconds,
    }


def solution_table(result: ConjugateResult,
                   fits: dict[FitPoints, tuple[FlankFit | None, str]]) -> str:
    """A plain-text report of the solution and both CS flank fits for a terminal."""
    deg = math.degrees(1.0)
    lines = [
        f"strainwave solve: {result.principle} principle, {result.method} method "
        f"({result.s.size} profile samples, {result.seconds * 1e3:.0f} ms)",
        f"status: {result.status} - {result.message}",
        "conjugate angles per s: " + ", ".join(f"{n} s with {k}"
                                               for k, n in result.root_count_histogram.items()),
        f"largest meshing residual: {result.max_residual:.2e} mm/rad",
        "",
        f"{'domain':<7} {'segment':<8} {'s from':>8} {'s to':>8} {'phi1 from':>10} {'phi1 to':>9}"
        f" {'points':>6}",
        f"{'':<7} {'':<8} {'(mm)':>8} {'(mm)':>8} {'(deg)':>10} {'(deg)':>9}",
    ]
    for domain in result.domains:
        for p in domain.pieces:
            if p.size == 0:
                lines.append(f"{domain.name:<7} {p.segment:<8} {'(no conjugate points)':>36}")
                continue
            lines.append(f"{domain.name:<7} {p.segment:<8} {p.s.min():8.4f} {p.s.max():8.4f} "
                         f"{p.phi1.min() * deg:10.3f} {p.phi1.max() * deg:9.3f} {p.size:6d}")
    lines += ["", "CS flank (fitted arcs and their common tangent, CS frame), two fits:"]
    for points, (fit, message) in fits.items():
        lines.append(f"  fitted to {FIT_NOTES[points]}:")
        if fit is None:
            lines.append(f"    not fitted - {message}")
            continue
        for name, circle, src, total in (("concave", fit.flank.concave, "CED-1 convex",
                                          fit.ctp_points[0]),
                                         ("convex", fit.flank.convex, "CED-2 convex",
                                          fit.ctp_points[1])):
            lines.append(f"    {name:<8} centre ({circle.center[0]:.6f}, {circle.center[1]:.6f})"
                         f" mm  radius {circle.radius:.6f} mm  rms {circle.rms_um:.3f} um  "
                         f"max {circle.max_um:.3f} um  ({circle.residual_um.size} of {total} "
                         f"{src} points)")
        lines.append(f"    tangent  length {fit.flank.tangent_length:.6f} mm")
    made = parts_fit(result)
    lines.append(f"the parts are made from the active-point fit of the {made['principle']} "
                 f"principle ({made['method']} method)"
                 + (": the second fit above" if made["this_solution"] else
                    f", not from a fit of this solution ({result.principle}, {result.method})"))
    return "\n".join(lines)
