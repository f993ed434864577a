"""Design files (TOML) -> validated parameters.

One file describes one gear. Every length is in mm and every angle in degrees (keys ending in
``_deg``); the math layer gets mm and radians. Unknown keys, wrong types and values out of
range are refused with a :class:`DesignFileError` that names the key, the value and what is
allowed. ``--set key=value`` overrides use the same dotted keys.

The sections and keys, their units, ranges, defaults and notes are those of the registry,
:data:`strainwave.profiles.keys.KEYS`; the one key rule spelled here is that a concave centre
given in the file replaces the preset's tangent length. A key left out keeps the
base design's value (the reference preset's); the part keys that follow the gear (``None``
in the dataclasses) are checked against it when the file is loaded, before anything is
solved. ``strainwave init NAME.toml`` writes a file with every key, its unit and what is
allowed (:mod:`strainwave.export.design_template`).

``name`` (default: the file name without ``.toml``) names the output folder ``out/<name>/``,
so it must be a plain folder name.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, ClassVar

from strainwave.cad.params import (CheckParams, CircularSplineParams, ExportParams,
                                   FlexsplineParams, VerifyParams)
from strainwave.profiles import (PRESETS, DCAParams, DesignError, GearParams,
                                 ParameterError, SolverParams, WaveGeneratorParams)
from strainwave.profiles.keys import KEYS, SECTIONS, check_fields, keys_of, toml_message

__all__ = ["Design", "DesignFileError", "load_design", "design_from_mapping", "design_to_mapping",
           "design_units", "check_value", "parse_override", "read_toml", "check_name",
           "preset_design", "PRESET_NAMES", "SCHEMA", "SCHEMA_KEYS", "TOOTH_LENGTHS",
           "tooth_in_both_units"]

PRESET_NAMES = tuple(PRESETS)


class DesignFileError(ValueError):
    """A design file or override that cannot be used; the message says what and why."""


@dataclass(frozen=True)
class Design:
    """A named gear design as the command line uses it.

    The part and export sections have defaults, so ``Design(name, gear, solver)`` is a
    complete design. ``tooth_unit`` (the key ``tooth.unit``) is how its file gives the
    [tooth] lengths: ``"mm"`` or ``"module"`` (multiples of gear.module); the tooth inside is
    in mm either way.
    """

    KEY_OWNER: ClassVar[str] = "design"

    name: str
    gear: GearParams
    solver: SolverParams
    flexspline: FlexsplineParams = FlexsplineParams()
    circular_spline: CircularSplineParams = CircularSplineParams()
    check: CheckParams = CheckParams()
    export: ExportParams = ExportParams()
    verify: VerifyParams = VerifyParams()
    tooth_unit: str = "mm"

    def __post_init__(self) -> None:
        check_fields(self)


#: The sections that are one ``*Params`` of :class:`Design` each, by attribute.
_PARTS: dict[str, type] = {"solver": SolverParams, "flexspline": FlexsplineParams,
                           "circular_spline": CircularSplineParams, "check": CheckParams,
                           "export": ExportParams, "verify": VerifyParams}
#: Where each key owner (``KEY_OWNER``) sits in a Design.
_OWNERS: dict[str, Callable[[Design], Any]] = {
    "design": lambda d: d, "gear": lambda d: d.gear, "tooth": lambda d: d.gear.tooth,
    "wave_generator": lambda d: d.gear.wave_generator,
    **{name: (lambda d, name=name: getattr(d, name)) for name in _PARTS}}

#: Every key of a design file, section -> key -> (kind, unit): a view of the registry.
SCHEMA: dict[str, dict[str, tuple[str, str]]] = {
    section: {k.name: (k.kind, k.unit) for k in KEYS.values() if k.section == section}
    for section in SECTIONS}
#: Every dotted key a design file may hold, e.g. "tooth.convex_radius".
SCHEMA_KEYS: tuple[str, ...] = tuple(KEYS)


#: The [tooth] keys that are lengths: in mm or in modules, as ``tooth.unit`` says.
TOOTH_LENGTHS: tuple[str, ...] = tuple(k.name for k in KEYS.values()
                                       if k.section == "tooth" and k.kind == "length")


def _per_module(length: float, module: float) -> float:
    """``length`` (mm) in modules, the double whose product with ``module`` is ``length``
    again when one lies within two ulps of the quotient (so a file in modules loads back as
    the design it was written from, bit for bit)."""
    value = length / module
    for candidate in (value, *(math.nextafter(value, d) for d in (math.inf, -math.inf)),
                      *(math.nextafter(math.nextafter(value, d), d) for d in (math.inf,
                                                                               -math.inf))):
        if candidate * module == length:
            return candidate
    return value


def _convert_tooth(tooth: dict[str, Any], module: float, to: str) -> None:
    """The [tooth] lengths of a mapping from one unit to the other (``to``), in place."""
    for name in TOOTH_LENGTHS:
        if name in tooth:
            tooth[name] = (tooth[name] * module if to == "mm"
                           else _per_module(tooth[name], module))
    tooth["unit"] = to


def design_to_mapping(design: Design) -> dict[str, Any]:
    """The TOML-shaped mapping of a design (degrees, mm; the [tooth] lengths in the design's
    ``tooth_unit``). Keys left open (``None``: they follow the gear or are derived) stay
    out."""
    mapping: dict[str, Any] = {"name": design.name, **{section: {} for section in SECTIONS}}
    for key in KEYS.values():
        value = getattr(_OWNERS[key.owner](design), key.field)
        if value is not None:
            mapping[key.section][key.name] = key.to_toml(value)
    if design.tooth_unit == "module":
        _convert_tooth(mapping["tooth"], design.gear.module, "module")
    return mapping


def design_units(mapping: dict[str, Any]) -> dict[str, Any]:
    """The unit of every value of a :func:`design_to_mapping` result, in its shape ("" for
    counts, ratios and choices; "module" for the [tooth] lengths of a tooth in modules)."""
    in_modules = mapping.get("tooth", {}).get("unit") == "module"
    return {section: {name: "module" if in_modules and section == "tooth"
                      and name in TOOTH_LENGTHS else KEYS[f"{section}.{name}"].unit
                      for name in values}
            for section, values in mapping.items() if isinstance(values, dict)}


def tooth_in_both_units(gear: GearParams) -> dict[str, dict[str, float]]:
    """The [tooth] lengths of ``gear`` in mm and in modules: ``{"mm": {...}, "modules":
    {...}}`` (the derived concave centre and tangent length included)."""
    tooth, module = gear.tooth, gear.module
    mm = {name: getattr(tooth, name) for name in TOOTH_LENGTHS if getattr(tooth, name) is not None}
    for name in ("tangent_length", "concave_shift", "concave_offset"):
        mm[name] = getattr(tooth, "derived_" + name)
    return {"mm": mm, "modules": {name: value / module for name, value in mm.items()}}


def preset_design(name: str) -> Design:
    """The built-in design ``name`` (a key of PRESETS) with the default solver and parts; its
    tooth is in modules (``tooth.unit = "module"``), so it follows ``gear.module``."""
    return Design(name=name, gear=PRESETS[name], solver=SolverParams(), tooth_unit="module")


def _shown(value: Any) -> str:
    """repr of a value for a one-line message, shortened when it is a big table."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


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

    Keys missing from ``data`` keep the base's values. The [tooth] lengths of ``data`` are in
    its ``tooth.unit``: given, or mm when it gives tooth lengths, else the base's; the base's
    tooth is turned into that unit first (with the base's module), so that a tooth in mm
    stays in mm and a tooth in modules follows ``gear.module``. Raises
    :class:`DesignFileError`.
    """
    base = base or preset_design("reference")
    merged = design_to_mapping(base)
    # The base's tooth in mm as it is, for the lengths that come through unchanged in
    # modules: v * m need not give the mm value bit for bit, the base's own value does.
    kept_mm = {name: getattr(base.gear.tooth, name) for name in TOOTH_LENGTHS}
    given = data.get("tooth")
    if isinstance(given, dict):
        unit = (check_value("tooth.unit", given["unit"]) if "unit" in given
                else "mm" if any(name in given for name in TOOTH_LENGTHS)
                else merged["tooth"]["unit"])
        if unit != merged["tooth"]["unit"]:
            _convert_tooth(merged["tooth"], base.gear.module, unit)
            if unit == "mm":    # the base's own lengths, not its module values times m
                merged["tooth"].update({name: value for name, value in kept_mm.items()
                                        if name in merged["tooth"]})
    for key, value in data.items():
        if key == "name":
            merged["name"] = check_name(value)
            continue
        if key not in SECTIONS:
            raise DesignFileError(f"{key} = {_shown(value)}: unknown section or key; allowed "
                                  f"are 'name' and the sections {sorted(SECTIONS)}")
        if not isinstance(value, dict):
            raise DesignFileError(f"{key} = {_shown(value)}: must be a table of keys, the "
                                  f"section [{key}]")
        for sub, sub_value in value.items():
            merged[key][sub] = check_value(f"{key}.{sub}", sub_value)
    # A given concave centre replaces the derived one unless the file also sets the length.
    tooth_given = data.get("tooth", {})
    if ("concave_shift" in tooth_given or "concave_offset" in tooth_given) \
            and "tangent_length" not in tooth_given:
        merged["tooth"].pop("tangent_length", None)
    exact = {}
    if merged["tooth"].get("unit") == "module" and merged["gear"]["module"] == base.gear.module:
        base_modules = {name: _per_module(value, base.gear.module)
                        for name, value in kept_mm.items() if value is not None}
        exact = {name: kept_mm[name] for name, value in base_modules.items()
                 if merged["tooth"].get(name) == value}
    return _build(merged, exact)


def check_value(dotted: str, value: Any) -> Any:
    """A design-file value of the key ``dotted`` ("tooth.addendum") after the one check of a
    single value (known key, type, finite, range), as the file holds it: whole numbers of a
    length, angle or ratio become floats. Relations to other keys are checked when the
    design is built. Raises :class:`DesignFileError` in the file's terms.

    Examples
    --------
    >>> check_value("tooth.pressure_angle_deg", 12)
    12.0
    """
    key = KEYS.get(dotted)
    if key is None:
        section = dotted.partition(".")[0]
        allowed = (f"allowed in [{section}] are {sorted(SCHEMA[section])}" if section in SCHEMA
                   else f"the sections are {sorted(SECTIONS)}")
        raise DesignFileError(f"{dotted} = {_shown(value)}: unknown key; {allowed}")
    inside = key.to_inside(value)
    try:
        key.check(inside)
    except ParameterError as err:
        raise DesignFileError(toml_message(err)) from None
    return float(value) if key.kind == "angle" else inside


def _fields(m: dict[str, Any], owner: str) -> dict[str, Any]:
    """The keyword arguments of the ``*Params`` that holds ``owner``'s keys, in its units."""
    return {k.field: k.to_inside(m[k.section][k.name]) for k in keys_of(owner)
            if k.name in m[k.section]}


def _build(m: dict[str, Any], exact_mm: dict[str, float] | None = None) -> Design:
    """The design of a merged mapping; ``exact_mm``: [tooth] lengths (mm) to take as they
    are instead of multiplying their module value again (see design_from_mapping)."""
    unit = m["tooth"].get("unit", "mm")
    tooth = _fields(m, "tooth")
    if unit == "module":
        for key in keys_of("tooth"):
            if key.section == "tooth" and key.kind == "length" and key.field in tooth:
                tooth[key.field] = (exact_mm or {}).get(key.name,
                                                        tooth[key.field] * m["gear"]["module"])
    try:
        gear = GearParams(tooth=DCAParams(**tooth),
                          wave_generator=WaveGeneratorParams(**_fields(m, "wave_generator")),
                          **_fields(m, "gear"))
        parts = {name: params(**_fields(m, name)) for name, params in _PARTS.items()}
        # The part dimensions must fit this gear: check them now, before anything is solved
        # or written (the CS tip radius needs the solved flank and is checked at build time).
        parts["circular_spline"].resolve(gear, parts["flexspline"].resolve(gear))
    except ParameterError as err:
        message = toml_message(err)
        if unit == "module" and err.parameter.startswith("tooth.") and err.unit == "mm":
            message += (f" (the [tooth] lengths are in modules of gear.module = "
                        f"{m['gear']['module']:g} mm)")
        raise DesignFileError(message) from err
    except DesignError as err:
        raise DesignFileError(str(err)) from err
    return Design(name=m["name"], gear=gear, tooth_unit=unit, **parts)


def parse_override(text: str) -> tuple[str, str, Any]:
    """``"section.key=value"`` -> (section, key, value); the value is read as TOML
    (``0.5``, ``160``, ``"ellipse"``), or as a bare string when it is not TOML."""
    if "=" not in text:
        raise DesignFileError(f"--set {text!r}: must be KEY=VALUE, e.g. --set tooth.addendum=0.2")
    key, raw = (part.strip() for part in text.split("=", 1))
    section, _, sub = key.partition(".")
    if key == "name":
        return "name", "", raw.strip('"')
    if section in SECTIONS and key not in KEYS:
        raise DesignFileError(f"--set {key}={raw}: unknown key; allowed in [{section}] are "
                              f"{sorted(SCHEMA[section])}")
    if section not in SECTIONS:
        raise DesignFileError(f"--set {key}={raw}: unknown key; allowed are name and "
                              f"SECTION.KEY with SECTION one of {sorted(SECTIONS)}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return section, sub, value


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """The TOML file ``path`` as a mapping; :class:`DesignFileError` in one line naming
    ``what`` it is ("design file") when it is missing, unreadable or not TOML."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DesignFileError(f"{what} {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as err:
        raise DesignFileError(f"{what} {str(path)!r} cannot be read: {err}") from None
    except tomllib.TOMLDecodeError as err:
        raise DesignFileError(f"{what} {str(path)!r} is not valid TOML: {err}") from None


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
        data = read_toml(path, "design file")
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

