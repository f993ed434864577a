"""What ``strainwave design`` writes and prints: the designed file, its JSON, its one-line
failure.

The search itself is math (:func:`strainwave.profiles.synthesis.synthesize`); here the result
becomes a design file with every key (the ``strainwave init`` template,
:mod:`strainwave.export.design_template`) under a header that says what was optimised and the
figures reached, and a JSON object with the chosen values, the objective and every criterion.
"""

from __future__ import annotations

import dataclasses
import math
import textwrap
from typing import Any

from strainwave.profiles import GearParams
from strainwave.profiles.conjugation_band import conjugation_band
from strainwave.profiles.design_figures import DesignCriteria
from strainwave.profiles.synthesis import SynthesisOptions, SynthesisResult
from strainwave.profiles.tooth_proportions import DEFAULT_PROPORTION_LIMITS

from .design import Design, design_to_mapping, design_units, tooth_in_both_units

__all__ = ["synthesis_options", "designed", "design_file_header", "synthesis_to_dict",
           "failure_line", "band_hint"]


def synthesis_options(design: Design, max_evaluations: int,
                      allowance: bool = True) -> SynthesisOptions:
    """The search for ``design``: its check's tolerance and model, its CS flank offset (to
    which the search may add a backlash allowance, unless ``allowance`` is False) and its
    solver sampling (for the verification), at most ``max_evaluations`` teeth."""
    return SynthesisOptions(
        max_evaluations=max_evaluations,
        backlash_allowance=SynthesisOptions.backlash_allowance if allowance else 0.0,
        patience=max(20, min(100, max_evaluations // 5)),
        restart_after=max(20, min(150, max_evaluations // 4)),
        criteria=DesignCriteria(interference_tolerance=design.check.tolerance),
        flank_offset=design.circular_spline.flank_offset,
        check_principle=design.check.principle, solver=design.solver)


def designed(design: Design, result: SynthesisResult, name: str) -> Design:
    """``design`` with the searched tooth and coefficient (and the CS flank offset with the
    backlash allowance, when the search added one), named ``name``; its tooth in modules, as
    the search chose it."""
    flank = dataclasses.replace(design.circular_spline, flank_offset=result.flank_offset)
    return dataclasses.replace(design, name=name, gear=result.gear, circular_spline=flank,
                               tooth_unit="module")


def _limits_text() -> str:
    p = DEFAULT_PROPORTION_LIMITS
    return (f"(m = modules) whole depth {p.whole_depth[0]:g}-{p.whole_depth[1]:g} m, addendum "
            f"{p.addendum[0]:g}-{p.addendum[1]:g} m ({p.addendum_share[0]:g}-"
            f"{p.addendum_share[1]:g} of the depth), thickness ratio {p.thickness_ratio[0]:g}-"
            f"{p.thickness_ratio[1]:g}, radii {p.convex_radius[0]:g}-{p.convex_radius[1]:g} m, "
            f"pressure angle {p.pressure_angle_deg[0]:g}-{p.pressure_angle_deg[1]:g} deg, tip "
            f">= {p.tip_width:g} m, root gap >= {p.root_gap:g} m")


def design_file_header(result: SynthesisResult, source: str) -> str:
    """The comment lines at the top of a designed file (no run time: the file depends on
    the design only)."""
    f, p = result.figures, result.proportions
    tooth = f.tooth
    return "\n".join([
        "# strainwave design file, made by `strainwave design` from " + source + ".",
        "# Kept: the gear keys (module, tooth counts, wave-generator law), the part keys, the",
        "# check. Optimised: the [tooth] keys (radii, centre offsets, pressure angle, tangent",
        "# length, depth split; d_s kept in modules) and wave_generator.deformation_coefficient,",
        "# to meet every criterion below and then to make the largest backlash small and the",
        "# teeth in mesh many (Nelder-Mead from the paper's tooth in modules, "
        f"{result.evaluations} teeth judged).",
        *(["# circular_spline.flank_offset: the design's plus a backlash allowance of "
           f"{result.allowance * 1e3:.3f} um (thinner", "# CS teeth), the smallest that meets "
           "the interference criterion; the backlash below is of the", "# fitted flank "
           "(report.json's), the parts have the allowance more."] if result.allowance else []),
        "# Reached (exact principle, build sampling): dual conjugation of both principles; CS "
        "arcs fitted",
        f"# to {f.concave_points} and {f.convex_points} active CTP points, fit residual "
        f"{f.fit_residual_um:.3f} um; interference depth {f.interference_um:.3f} um;",
        f"# normal backlash {f.backlash_min_um:.3f} to {f.backlash_max_um:.3f} um over "
        f"{f.teeth_in_mesh} teeth in mesh; objective {result.objective:.4f}.",
        f"# Tooth in modules: h {p.whole_depth:.4f}, h_a {p.addendum:.4f}, rho_a "
        f"{p.convex_radius:.4f}, rho_f {p.concave_radius:.4f}, h_l {p.tangent_length:.4f}, "
        f"delta_L {math.degrees(p.pressure_angle):.3f} deg,",
        f"# thickness ratio {tooth.thickness_ratio:.3f}, tip {tooth.tip_width:.3f} modules.",
        *textwrap.wrap("Accepted proportions: " + _limits_text() + ".", 88,
                       initial_indent="# ", subsequent_indent="# "),
        "# Lengths in mm, angles in degrees (keys ending in _deg). Commented-out keys are open:",
        "# they follow the gear; the value shown is what they resolve to now.",
        ""])


def synthesis_to_dict(result: SynthesisResult, design: Design | None,
                      output: str | None) -> dict[str, Any]:
    """The JSON of a search: the written design (as its file holds it) and the chosen values
    (the tooth in mm and in modules, the coefficient, the flank offset), the objective, every
    criterion with its value and limit, the figures, the search's effort."""
    f = result.figures
    both = tooth_in_both_units(result.gear)
    return _finite({
        "success": result.success,
        "message": result.message,
        "output": output,
        "design": design_to_mapping(design) if design is not None else None,
        "design_units": (design_units(design_to_mapping(design)) if design is not None
                         else None),
        "chosen": {"tooth_mm": both["mm"], "tooth_modules": both["modules"],
                   "pressure_angle_deg": math.degrees(result.gear.tooth.pressure_angle),
                   "deformation_coefficient": result.gear.wave_generator.deformation_coefficient,
                   "flank_offset_mm": result.flank_offset,
                   "backlash_allowance_mm": result.allowance},
        "units": {"tooth_modules": "module", "proportions": "module (lengths; "
                  "addendum_share and thickness_ratio are ratios)", "objective": "um",
                  "seconds": "s"},
        "objective": result.objective,
        "objective_rule": "largest backlash (um, scaled to m 0.3175) + half the negative "
                          "smallest - 0.05 per tooth in mesh (scaled to z1 160); smaller wins",
        "criteria": [c.as_dict() for c in result.criteria],
        "figures": {"deformation_coefficient": f.deformation_coefficient, "stage": f.stage,
                    "concave_points": f.concave_points, "convex_points": f.convex_points,
                    "fit_residual_um": f.fit_residual_um,
                    "interference_um": f.interference_um,
                    "backlash_min_um": f.backlash_min_um, "backlash_max_um": f.backlash_max_um,
                    "teeth_in_mesh": f.teeth_in_mesh,
                    "proportions": f.tooth.as_dict() if f.tooth else None},
        "accepted_proportions": _limits_text(),
        "evaluations": result.evaluations,
        "restarts": result.restarts,
        "seconds": result.seconds,
    })


def _finite(data: Any) -> Any:
    """``data`` with every non-finite number (a figure that could not be measured) as None,
    so that the JSON is strict."""
    if isinstance(data, dict):
        return {k: _finite(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_finite(v) for v in data]
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def failure_line(result: SynthesisResult) -> str:
    """One line: the criterion the best tooth failed, and its figures."""
    f = result.figures
    figures = [f"deformation_coefficient {f.deformation_coefficient:.4f}"]
    if f.complete:
        figures += [f"backlash {f.backlash_min_um:.3f} to {f.backlash_max_um:.3f} um",
                    f"interference {f.interference_um:.3f} um",
                    f"{f.teeth_in_mesh} teeth in mesh"]
    else:
        figures.append(f"stopped at: {f.stage}")
    return (f"no tooth meets the criteria after {result.evaluations} teeth judged: "
            f"{result.message}; best reached: " + ", ".join(figures))


def band_hint(gear: GearParams) -> str:
    """What a refusal for lack of a conjugate CS flank adds: the band of deformation
    coefficients that do conjugate for this tooth and gear (a scan), or that none does and
    where to turn.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> band_hint(REFERENCE_GEAR)
    'for this tooth and gear the CS flank conjugates at deformation_coefficient 0.995-1.005 (a scan of 0.80-1.20 by 0.0025)'
    """
    band = conjugation_band(gear)
    low, high = band.scanned
    if band.empty:
        return (f"for this tooth and gear {band.text()}: `strainwave design` searches a tooth "
                "that does")
    return (f"for this tooth and gear the CS flank conjugates at {band.text()} (a scan of "
            f"{low:.2f}-{high:.2f} by {band.step:g})")
