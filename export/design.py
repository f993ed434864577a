"""Design files (TOML) -> validated parameters.

One file describes one gear. Every length is in mm and every angle in degrees (keys ending in
``_deg``); the math layer gets mm and radians. Unknown keys, wrong types and values out of
range are refused with a :class:`DesignFileError` that names the key, the value and what is
allowed. ``--set key=value`` overrides use the same dotted keys.

Sections and keys (defaults from the paper's reference gear, the ``reference`` preset)::

    name = "reference"
    [gear]            module, flexspline_teeth, circular_spline_teeth
    [tooth]           addendum, whole_depth, root_distance, convex_radius, convex_shift,
                      convex_offset, concave_radius, pressure_angle_deg, tangent_length,
                      concave_shift, concave_offset (the last two optional, instead of
                      tangent_length)
    [wave_generator]  deformation_coefficient, law ("ellipse" | "cosine")
    [solver]          profile_samples, min_segment_samples, angle_grid_points
    [flexspline]      shape ("cup" | "hat" | "ring"), face_width, wall_thickness, cup_length,
                      diaphragm_thickness, hub_diameter, hub_bore_diameter, hub_length,
                      flange_diameter, flange_width, flange_thickness
    [circular_spline] face_width, outer_diameter, root_radius, tip_radius, bolt_holes,
                      bolt_circle_diameter, bolt_hole_diameter, flank_offset (mm, > 0 thins
                      the CS teeth, < 0 thickens them)
    [check]           angles (over one WG turn), tolerance (mm, interference depth),
                      principle ("exact" | "approximate")
    [export]          stl_tolerance (mm), stl_angular_tolerance_deg

The part sections are optional key by key: a key left out takes the default proportioned to
the gear that :mod:`strainwave.cad.params` documents (so changing the gear rescales them).
They are checked against the gear when the file is loaded, before anything is solved.

``name`` (default: the file name without ``.toml``) names the output folder ``out/<name>/``,
so it must be a plain folder name. ``strainwave init NAME.toml`` writes a file with every key
above, its unit and what is allowed (:mod:`strainwave.export.design_template`).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from strainwave.cad.params import (CheckParams, CircularSplineParams, ExportParams,
                                   FlexsplineParams)
from strainwave.profiles import (PRESETS, DCAParams, DesignError, GearParams,
                                 ParameterError, SolverParams, WaveGeneratorParams)

__all__ = ["Design", "DesignFileError", "load_design", "design_from_mapping", "design_to_mapping",
           "parse_override", "check_name", "preset_design", "PRESET_NAMES", "SCHEMA"]

PRESET_NAMES = tuple(PRESETS)


class DesignFileError(ValueError):
    """A design file or override that cannot be used; the message says what and why."""


@dataclass(frozen=True)
class Design:
    """A named gear design as the command line uses it.

    The part and export sections have defaults, so ``Design(name, gear, solver)`` is a
    complete design.
    """

    name: str
    gear: GearParams
    solver: SolverParams
    flexspline: FlexsplineParams = FlexsplineParams()
    circular_spline: CircularSplineParams = CircularSplineParams()
    check: CheckParams = CheckParams()
    export: ExportParams = ExportParams()


#: Every key of a design file: section -> key -> (kind, unit), where kind is "length",
#: "angle", "count", "ratio" or "choice" (what _check_value accepts before the dataclasses
#: check the range).
SCHEMA: dict[str, dict[str, tuple[str, str]]] = {
    "gear": {
        "module": ("length", "mm"),
        "flexspline_teeth": ("count", ""),
        "circular_spline_teeth": ("count", ""),
    },
    "tooth": {
        "addendum": ("length", "mm"), "whole_depth": ("length", "mm"),
        "root_distance": ("length", "mm"), "convex_radius": ("length", "mm"),
        "convex_shift": ("length", "mm"), "convex_offset": ("length", "mm"),
        "concave_radius": ("length", "mm"), "pressure_angle_deg": ("angle", "deg"),
        "tangent_length": ("length", "mm"), "concave_shift": ("length", "mm"),
        "concave_offset": ("length", "mm"),
    },
    "wave_generator": {
        "deformation_coefficient": ("ratio", ""),
        "law": ("choice", ""),
    },
    "solver": {
        "profile_samples": ("count", ""),
        "min_segment_samples": ("count", ""),
        "angle_grid_points": ("count", ""),
    },
    "flexspline": {
        "shape": ("choice", ""), "face_width": ("length", "mm"),
        "wall_thickness": ("length", "mm"), "cup_length": ("length", "mm"),
        "diaphragm_thickness": ("length", "mm"), "hub_diameter": ("length", "mm"),
        "hub_bore_diameter": ("length", "mm"), "hub_length": ("length", "mm"),
        "flange_diameter": ("length", "mm"), "flange_width": ("length", "mm"),
        "flange_thickness": ("length", "mm"),
    },
    "circular_spline": {
        "face_width": ("length", "mm"), "outer_diameter": ("length", "mm"),
        "root_radius": ("length", "mm"), "tip_radius": ("length", "mm"),
        "bolt_holes": ("count", ""), "bolt_circle_diameter": ("length", "mm"),
        "bolt_hole_diameter": ("length", "mm"), "flank_offset": ("length", "mm"),
    },
    "check": {
        "angles": ("count", ""), "tolerance": ("length", "mm"), "principle": ("choice", ""),
    },
    "export": {
        "stl_tolerance": ("length", "mm"),
        "stl_angular_tolerance_deg": ("angle", "deg"),
    },
}
_OPTIONAL = {"tooth.tangent_length", "tooth.concave_shift", "tooth.concave_offset"}
#: Every dotted key a design file may hold, e.g. "tooth.convex_radius".
SCHEMA_KEYS: tuple[str, ...] = tuple(f"{section}.{key}" for section, keys in SCHEMA.items()
                                     for key in keys)


def design_to_mapping(design: Design) -> dict[str, Any]:
    """The TOML-shaped mapping of a design (degrees, mm)."""
    g, t, w, s = design.gear, design.gear.tooth, design.gear.wave_generator, design.solver
    tooth = {
        "addendum": t.addendum, "whole_depth": t.whole_depth, "root_distance": t.root_distance,
        "convex_radius": t.convex_radius, "convex_shift": t.convex_shift,
        "convex_offset": t.convex_offset, "concave_radius": t.concave_radius,
        # Rounded so that a preset given in whole degrees round-trips bit for bit.
        "pressure_angle_deg": round(math.degrees(t.pressure_angle), 12),
    }
    for key in ("tangent_length", "concave_shift", "concave_offset"):
        if getattr(t, key) is not None:
            tooth[key] = getattr(t, key)
    return {
        "name": design.name,
        "gear": {"module": t.module, "flexspline_teeth": g.flexspline_teeth,
                 "circular_spline_teeth": g.circular_spline_teeth},
        "tooth": tooth,
        "wave_generator": {"deformation_coefficient": w.deformation_coefficient, "law": w.law},
        "solver": dataclasses.asdict(s),
        # Part keys left to their defaults stay out, so that they follow the gear.
        "flexspline": {k: v for k, v in dataclasses.asdict(design.flexspline).items()
                       if v is not None},
        "circular_spline": {k: v for k, v in dataclasses.asdict(design.circular_spline).items()
                            if v is not None},
        "check": dataclasses.asdict(design.check),
        "export": {"stl_tolerance": design.export.stl_tolerance,
                   # Rounded as the pressure angle is, so 5 deg round-trips bit for bit.
                   "stl_angular_tolerance_deg":
                       round(math.degrees(design.export.stl_angular_tolerance), 12)},
    }


def preset_design(name: str) -> Design:
    """The built-in design ``name`` (a key of PRESETS) with the default solver and parts."""
    return Design(name=name, gear=PRESETS[name], solver=SolverParams())


def _shown(value: Any) -> str:
    """repr of a value for a one-line message, shortened when it is a big table."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _check_value(key: str, kind: str, value: Any) -> Any:
    if kind in ("length", "angle", "ratio"):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise DesignFileError(f"{key} = {value!r}: must be a number"
                                  + (" (mm)" if kind == "length" else " (deg)" if kind == "angle"
                                     else ""))
        if not math.isfinite(value):
            raise DesignFileError(f"{key} = {value!r}: must be a finite number")
        return float(value)
    if kind == "count":
        if isinstance(value, bool) or not isinstance(value, int):
            raise DesignFileError(f"{key} = {value!r}: must be a whole number")
        return value
    if not isinstance(value, str):
        raise DesignFileError(f"{key} = {value!r}: must be a string")
    return value


def check_name(value: Any) -> str:
    """``value`` if it can name a design: it becomes the output folder ``out/<name>/``.

    "." and ".." would put the files into ``out/`` or its parent, a leading dot would hide
    the folder (and mimic the build's staging folders), blanks at the ends and control
    characters make names that cannot be typed back. Raises :class:`DesignFileError`.

    Examples
    --------
    >>> check_name("my-gear")
    'my-gear'
    """
    if not isinstance(value, str) or not value or value in (".", "..") \
            or value[0] == "." or value != value.strip() \
            or any(c in "/\\" or not c.isprintable() for c in value):
        raise DesignFileError(f"name = {value!r}: must be a folder name: not empty, no path "
                              "separators, no leading dot, blanks or control characters")
    return value


def design_from_mapping(data: dict[str, Any], base: Design | None = None) -> Design:
    """Validate a TOML-shaped mapping on top of ``base`` (default: the reference preset).

    Keys missing from ``data`` keep the base's values. Raises :class:`DesignFileError`.
    """
    base = base or preset_design("reference")
    merged = design_to_mapping(base)
    for key, value in data.items():
        if key == "name":
            merged["name"] = check_name(value)
            continue
        if key not in SCHEMA:
            raise DesignFileError(f"{key} = {_shown(value)}: unknown section or key; allowed "
                                  f"are 'name' and the sections {sorted(SCHEMA)}")
        if not isinstance(value, dict):
            raise DesignFileError(f"{key} = {_shown(value)}: must be a table of keys, the "
                                  f"section [{key}]")
        for sub, sub_value in value.items():
            full = f"{key}.{sub}"
            if sub not in SCHEMA[key]:
                raise DesignFileError(f"{full} = {_shown(sub_value)}: unknown key; allowed in "
                                      f"[{key}] are {sorted(SCHEMA[key])}")
            merged[key][sub] = _check_value(full, SCHEMA[key][sub][0], sub_value)
    # A given concave centre replaces the derived one unless the file also sets the length.
    tooth_given = data.get("tooth", {})
    if ("concave_shift" in tooth_given or "concave_offset" in tooth_given) \
            and "tangent_length" not in tooth_given:
        merged["tooth"].pop("tangent_length", None)
    return _build(merged)


def _build(m: dict[str, Any]) -> Design:
    t = m["tooth"]
    try:
        tooth = DCAParams(
            module=m["gear"]["module"], addendum=t["addendum"], whole_depth=t["whole_depth"],
            root_distance=t["root_distance"], convex_radius=t["convex_radius"],
            convex_shift=t["convex_shift"], convex_offset=t["convex_offset"],
            concave_radius=t["concave_radius"],
            pressure_angle=math.radians(t["pressure_angle_deg"]),
            tangent_length=t.get("tangent_length"), concave_shift=t.get("concave_shift"),
            concave_offset=t.get("concave_offset"))
        gear = GearParams(
            tooth=tooth, flexspline_teeth=m["gear"]["flexspline_teeth"],
            circular_spline_teeth=m["gear"]["circular_spline_teeth"],
            wave_generator=WaveGeneratorParams(**m["wave_generator"]))
        solver = SolverParams(**m["solver"])
        flexspline = FlexsplineParams(**m["flexspline"])
        circular_spline = CircularSplineParams(**m["circular_spline"])
        check = CheckParams(**m["check"])
        export = ExportParams(
            stl_tolerance=m["export"]["stl_tolerance"],
            stl_angular_tolerance=math.radians(m["export"]["stl_angular_tolerance_deg"]))
        # The part dimensions must fit this gear: check them now, before anything is solved
        # or written (the CS tip radius needs the solved flank and is checked at build time).
        circular_spline.resolve(gear, flexspline.resolve(gear))
    except ParameterError as err:
        raise DesignFileError(_toml_message(err)) from err
    except DesignError as err:
        raise DesignFileError(str(err)) from err
    return Design(name=m["name"], gear=gear, solver=solver, flexspline=flexspline,
                  circular_spline=circular_spline, check=check, export=export)


def _toml_message(err: ParameterError) -> str:
    """Re-spell a math-layer error with the TOML key (degrees for angles, module in [gear])."""
    name = err.parameter
    if name == "tooth.module":
        name = "gear.module"
    if err.unit == "rad":
        name += "_deg"
        shown = f"{math.degrees(err.value):.9g} deg" if isinstance(err.value, float) else repr(err.value)
    elif err.unit and isinstance(err.value, (int, float)):
        shown = f"{err.value:.9g} {err.unit}"
    else:
        shown = repr(err.value)
    return f"{name} = {shown}: {err.requirement}"


def parse_override(text: str) -> tuple[str, str, Any]:
    """``"section.key=value"`` -> (section, key, value); the value is read as TOML
    (``0.5``, ``160``, ``"ellipse"``), or as a bare string when it is not TOML."""
    if "=" not in text:
        raise DesignFileError(f"--set {text!r}: must be KEY=VALUE, e.g. --set tooth.addendum=0.2")
    key, raw = (part.strip() for part in text.split("=", 1))
    section, _, sub = key.partition(".")
    if key == "name":
        return "name", "", raw.strip('"')
    if section in SCHEMA and sub not in SCHEMA[section]:
        raise DesignFileError(f"--set {key}={raw}: unknown key; allowed in [{section}] are "
                              f"{sorted(SCHEMA[section])}")
    if section not in SCHEMA:
        raise DesignFileError(f"--set {key}={raw}: unknown key; allowed are name and "
                              f"SECTION.KEY with SECTION one of {sorted(SCHEMA)}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return section, sub, value


def load_design(path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = (),
                preset: str | None = None) -> Design:
    """Load a design file (or a preset; the reference gear when both are None) and apply
    ``--set`` overrides. Raises :class:`DesignFileError` for anything invalid."""
    if path is not None and preset is not None:
        raise DesignFileError("give a design file or a preset, not both")
    if preset is not None and preset not in PRESETS:
        raise DesignFileError(f"preset {preset!r} does not exist; presets are {list(PRESETS)}")
    data: dict[str, Any] = {}
    if path is not None:
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise DesignFileError(f"design file {str(path)!r} does not exist") from None
        except (OSError, UnicodeDecodeError) as err:
            raise DesignFileError(f"design file {str(path)!r} cannot be read: {err}") from None
        except tomllib.TOMLDecodeError as err:
            raise DesignFileError(f"design file {str(path)!r} is not valid TOML: {err}") from None
        data.setdefault("name", path.stem)
    for text in overrides:
        section, key, value = parse_override(text)
        if section == "name":
            data["name"] = value
        else:
            data.setdefault(section, {})
            if not isinstance(data[section], dict):
                raise DesignFileError(f"{section} = {_shown(data[section])}: must be a table "
                                      f"of keys, the section [{section}]")
            data[section][key] = value
    base = preset_design(preset or "reference")
    return design_from_mapping(data, base)

