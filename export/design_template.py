"""The commented design file that ``strainwave init`` writes.

Every key of :data:`strainwave.export.design.SCHEMA` appears once, under a comment line that
says what it is, its unit and what is allowed. Keys the design sets are written as they are;
keys left to a default that follows the gear (``None`` in the ``*Params`` dataclasses) are
written commented out with the value they resolve to now, so that uncommenting one fixes
that dimension and the file still loads.
"""

from __future__ import annotations

import json
import math
from typing import Any

from strainwave.cad.params import FLEXSPLINE_SHAPES, MIN_RIM
from strainwave.profiles.params import (FLEXSPLINE_TEETH_RANGE, SOLVER_GRID_LIMIT,
                                        WAVE_GENERATOR_LAWS, WHOLE_DEPTH_MODULES)

from .design import SCHEMA, Design, design_to_mapping

__all__ = ["SECTION_NOTES", "KEY_NOTES", "resolved_defaults", "render_template"]


def _options(values: tuple[str, ...]) -> str:
    return " | ".join(f'"{v}"' for v in values)


#: One comment line above each section header.
SECTION_NOTES: dict[str, str] = {
    "gear": "tooth counts and module",
    "tooth": "FS double-circular-arc tooth, right flank (the left mirrors it); paper symbols",
    "wave_generator": "shape of the deformed FS neutral layer",
    "solver": "sampling of the conjugate solver",
    "flexspline": "FS part; d = module x flexspline_teeth is the pitch diameter",
    "circular_spline": "CS part",
    "check": "strainwave check: interference of the deformed FS with the CS",
    "export": "STL tessellation",
}

_Z_LOW, _Z_HIGH = FLEXSPLINE_TEETH_RANGE
_H_LOW, _H_HIGH = WHOLE_DEPTH_MODULES

#: One comment line per key: what it is (unit; what is allowed; the default if it follows
#: the gear). Kept next to SCHEMA's keys by a test.
KEY_NOTES: dict[str, str] = {
    "gear.module": "module m (mm, > 0)",
    "gear.flexspline_teeth": f"z1, FS teeth (whole number, {_Z_LOW} to {_Z_HIGH})",
    "gear.circular_spline_teeth": "z2, CS teeth (whole number; z2 - z1 > 0 and even: two-lobe WG)",
    "tooth.addendum": "h_a, pitch line to tip (mm, > 0, below whole_depth)",
    "tooth.whole_depth": f"h, root to tip (mm, above addendum, {_H_LOW:g} to {_H_HIGH:g} x module)",
    "tooth.root_distance": "d_s, neutral layer to tooth root (mm, > 0)",
    "tooth.convex_radius": "rho_a, tip-side arc (mm, > 0; must reach the tip above the tangent)",
    "tooth.convex_shift": "X_a, convex centre below the pitch line (mm; asin((h_a+X_a)/rho_a) > "
                          "pressure angle)",
    "tooth.convex_offset": "l_a, convex centre at x = -l_a (mm; the tip must keep a width > 0)",
    "tooth.concave_radius": "rho_f, root-side arc (mm, > 0; must reach the root, root must fit "
                            "the pitch)",
    "tooth.pressure_angle_deg": "delta_L, inclination of the common tangent (deg, 0 < it < 90)",
    "tooth.tangent_length": "h_l, common tangent length (mm, > 0); the concave centre is derived",
    "tooth.concave_shift": "X_f, concave centre above the pitch line (mm); give X_f and l_f "
                           "instead of h_l",
    "tooth.concave_offset": "l_f, concave centre at x = pi m/2 + l_f (mm); arcs tangent to 1e-9 mm",
    "wave_generator.deformation_coefficient": "kappa, w0 = kappa m (z2 - z1)/2 (> 0; w0 < 10 % "
                                              "of r_m)",
    "wave_generator.law": f"{_options(WAVE_GENERATOR_LAWS)} (equal-perimeter ellipse or "
                          "w0 cos 2 phi)",
    "solver.profile_samples": "s samples on the flank (whole number >= 30 and >= 3 x "
                              "min_segment_samples)",
    "solver.min_segment_samples": "fewest samples of one segment (whole number >= 10)",
    "solver.angle_grid_points": f"grid over [-90, 90] deg bracketing the roots (whole number >= "
                                f"181; x profile_samples <= {SOLVER_GRID_LIMIT:,})",
    "flexspline.shape": f"{_options(FLEXSPLINE_SHAPES)}: diaphragm and hub, outward flange, "
                        "bare ring",
    "flexspline.face_width": "tooth face width (mm, > 0; default 0.16 d)",
    "flexspline.wall_thickness": "root circle to bore (mm, below the FS root radius; default "
                                 "2 d_s)",
    "flexspline.cup_length": "open end to outside of the bottom (mm, > face_width + diaphragm; "
                             "default 0.8 d)",
    "flexspline.diaphragm_thickness": "bottom (cup) or flange web (hat) (mm, > 0; default "
                                      "wall_thickness)",
    "flexspline.hub_diameter": "cup: boss on the bottom (mm, below the cup's inside diameter; "
                               "default 0.4 d)",
    "flexspline.hub_bore_diameter": "cup: bore through the boss (mm, below hub_diameter; "
                                    "default 0.2 d)",
    "flexspline.hub_length": "cup: boss length (mm, diaphragm to cup_length - face_width; "
                             "default 0.1 d + diaphragm)",
    "flexspline.flange_diameter": "hat: flange outside (mm, - 2 flange_width > FS root diameter; "
                                  "default root + 0.4 d)",
    "flexspline.flange_width": "hat: radial width of the flange rim (mm, > 0; default 0.1 d)",
    "flexspline.flange_thickness": "hat: flange rim (mm, diaphragm to cup_length - face_width; "
                                   "default 0.1 d + diaphragm)",
    "circular_spline.face_width": "CS face width (mm, > 0; default the FS face width)",
    "circular_spline.outer_diameter": f"rim outside (mm, > CS root diameter + {2 * MIN_RIM:g}; "
                                      "default root diameter + 0.3 d)",
    "circular_spline.root_radius": "space bottom (mm, beyond FS tip + w0; default FS tip "
                                   "radius + w0 + 0.25 m)",
    "circular_spline.tip_radius": "tooth tip (mm, beyond FS root + w0, on the convex arc; "
                                  "default the fitted flank's end)",
    "circular_spline.bolt_holes": "axial holes on the bolt circle (whole number >= 0; must not "
                                  "overlap)",
    "circular_spline.bolt_circle_diameter": f"hole centres (mm; holes >= {MIN_RIM:g} mm inside the "
                                            "rim; default mid-rim)",
    "circular_spline.bolt_hole_diameter": "bolt hole (mm, > 0; default 0.3 x the rim width)",
    "circular_spline.flank_offset": "flank normal offset (mm, -0.05 to 0.05; > 0 thins the CS "
                                    "teeth)",
    "check.angles": "WG angles over one turn (whole number, 1 to 100000)",
    "check.tolerance": "overlap depth that counts as interference (mm, > 0 and <= 0.1)",
    "check.principle": '"exact" | "approximate": the deformation model that places the FS',
    "export.stl_tolerance": "chordal deviation of the STL facets (mm, 1e-5 to 0.1)",
    "export.stl_angular_tolerance_deg": "angle between neighbouring facets (deg, 0.5 to 45)",
}

_HEADER = """\
# strainwave design file, from the preset "{preset}" (strainwave init).
# Lengths in mm, angles in degrees (keys ending in _deg). A key left out takes the reference
# gear's value. Commented-out keys are open: the part dimensions follow the gear (proportioned
# to it); the value shown is what they resolve to now, uncomment one to fix it.
"""


def resolved_defaults(design: Design) -> dict[str, float]:
    """Values that the keys left to a default resolve to for ``design`` (``section.key`` ->
    number): the tooth's derived (or given) concave centre and tangent length, and the part
    dimensions.

    The CS tip radius is the end of the fitted flank, so this solves the exact principle
    (about half a second for the reference gear). Raises DesignError when it cannot.
    """
    from strainwave.cad.outline import built_cs_flank, circular_spline_outline

    tooth = design.gear.tooth
    values = {"tooth.tangent_length": tooth.derived_tangent_length,
              "tooth.concave_shift": tooth.derived_concave_shift,
              "tooth.concave_offset": tooth.derived_concave_offset}
    fs = design.flexspline.resolve(design.gear)
    cs = design.circular_spline.resolve(design.gear, fs)
    for key in SCHEMA["flexspline"]:
        if key != "shape":
            values[f"flexspline.{key}"] = getattr(fs, key)
    for key in SCHEMA["circular_spline"]:
        if key not in ("bolt_holes", "flank_offset", "tip_radius"):
            values[f"circular_spline.{key}"] = getattr(cs, key)
    flank = built_cs_flank(design.gear, design.solver, design.circular_spline.flank_offset)
    values["circular_spline.tip_radius"] = circular_spline_outline(design.gear, flank,
                                                                   cs).tip_radius
    return values


def _literal(value: Any, exact: bool) -> str:
    """A TOML literal: repr for the design's own numbers (they must load back bit for bit),
    12 significant digits (1e-10 mm here) for resolved defaults, which are for reading."""
    if isinstance(value, str):
        return json.dumps(value)   # a TOML basic string for these plain names
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"no TOML literal for {value!r}")
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f"no TOML literal for {value!r}")
    text = repr(value) if exact else format(value, ".12g")
    return text if any(c in text for c in ".e") else text + ".0"


def render_template(design: Design, preset: str, defaults: dict[str, float]) -> str:
    """The commented TOML text of ``design``.

    ``defaults`` gives the values of the keys that ``design`` leaves open (see
    :func:`resolved_defaults`); a schema key that is neither set nor in ``defaults`` is a
    KeyError, so a new key cannot be left out of the template silently.
    """
    given = design_to_mapping(design)
    lines = [_HEADER.format(preset=preset),
             "# design name: strainwave build writes into out/<name>/ (a folder name)",
             f"name = {_literal(given['name'], exact=True)}"]
    for section, keys in SCHEMA.items():
        lines += ["", f"# {SECTION_NOTES[section]}", f"[{section}]"]
        for key in keys:
            full = f"{section}.{key}"
            lines.append(f"# {KEY_NOTES[full]}")
            if key in given[section]:
                lines.append(f"{key} = {_literal(given[section][key], exact=True)}")
            else:
                lines.append(f"# {key} = {_literal(defaults[full], exact=False)}")
    return "\n".join(lines) + "\n"
