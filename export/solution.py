"""The conjugate solution as JSON-ready data and as a readable table.

Angles leave the program in degrees, lengths in mm, fit residuals in microns (the keys say
which).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from strainwave.profiles import ConjugateResult, DesignError
from strainwave.profiles.fitting import CSFlank, synthesize_cs_flank

__all__ = ["solution_to_dict", "solution_table", "fit_flank"]


def fit_flank(result: ConjugateResult) -> tuple[CSFlank | None, str]:
    """The synthesised CS flank, or None and the reason when it cannot be made."""
    try:
        return synthesize_cs_flank(result), ""
    except DesignError as err:
        return None, str(err)


def _range(values: np.ndarray, scale: float = 1.0) -> list[float] | None:
    return [float(values.min() * scale), float(values.max() * scale)] if values.size else None


def _pairs(points: np.ndarray) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in points]


def _arc(fit) -> dict[str, Any]:
    return {"center_mm": [float(v) for v in fit.center], "radius_mm": fit.radius,
            "rms_um": fit.rms_um, "max_um": fit.max_um, "points": int(fit.residual_um.size)}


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
            "concave": _arc(flank.concave) | {"fitted_to": "CED-1 convex"},
            "convex": _arc(flank.convex) | {"fitted_to": "CED-2 convex"},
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


def solution_table(result: ConjugateResult, flank: CSFlank | None, flank_message: str = "") -> str:
    """A plain-text report of the solution for a terminal."""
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
    lines.append("")
    if flank is None:
        lines.append(f"CS arcs: not fitted - {flank_message}")
    else:
        lines.append("CS flank (fitted arcs, CS frame):")
        for name, fit, src in (("concave", flank.concave, "CED-1 convex"),
                               ("convex", flank.convex, "CED-2 convex")):
            lines.append(f"  {name:<8} centre ({fit.center[0]:.6f}, {fit.center[1]:.6f}) mm  "
                         f"radius {fit.radius:.6f} mm  rms {fit.rms_um:.3f} um  "
                         f"max {fit.max_um:.3f} um  (fitted to {src})")
        lines.append(f"  tangent  length {flank.tangent_length:.6f} mm")
    return "\n".join(lines)
