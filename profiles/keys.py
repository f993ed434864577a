"""The one registry of design keys: each key of a design file written once, in :data:`KEYS`.

A :class:`~strainwave.profiles.key_spec.Key` says where the key lives (section and TOML
name), which field of which ``*Params`` dataclass holds its value, its kind and unit, what is
allowed (a range, the choices, and in words the rules that relate it to other keys), its
default (a fixed value, a rule by which it follows the gear, or none: the preset's value),
whether it decides conjugation, and a one-line note. Every reader takes it from here:

* the ``*Params`` dataclasses validate their fields with :func:`check_fields` (one generic
  check: the type, finite, within the range) and name keys in their own messages with
  :func:`refuse` and :func:`key_name`; their fixed defaults are :func:`default`;
* the design-file loader (:mod:`strainwave.export.design`) checks, converts (degrees in the
  file, radians inside) and writes back values with ``Key.to_inside`` and ``Key.to_toml``,
  and words errors in the file's terms with :func:`toml_message`;
* the template of ``strainwave init`` writes ``Key.comment()`` above each key, the report
  shows ``Key.unit`` beside each value; the commands take their option choices from here.

Why here: the math layer validates (its dataclasses must refuse a bad value wherever they
are made), and ``strainwave.profiles`` may import neither ``strainwave.cad`` nor
``strainwave.export``, while both of those may import this package. So the registry lives in
the lowest layer, as plain Python (no numpy), and holds the part, check and export keys of
the upper layers as data only. The choices of the keys (``PRINCIPLES``,
``WAVE_GENERATOR_LAWS``, ``FLEXSPLINE_SHAPES``) are defined here for the same reason.

Adding a key: one :class:`Key` line in :data:`KEYS` and a field of that name in the owning
dataclass (with ``default(...)`` when the key has a fixed default), plus the code that uses
the value. The loader, the template, the report and the messages need nothing.

Examples
--------
>>> KEYS["tooth.pressure_angle_deg"].parameter, KEYS["tooth.pressure_angle_deg"].unit
('tooth.pressure_angle', 'deg')
>>> KEYS["check.angles"].comment()
'WG angles over one turn (whole number, 1 to 100000; default 720)'
"""

from __future__ import annotations

from typing import Any, Literal, get_args

from .errors import ParameterError, format_value
from .key_spec import POSITIVE, Bounds, Key, Kind
from .tolerances import DEFAULT_TOLERANCES

__all__ = [
    "Bounds", "Key", "Kind", "KEYS", "POSITIVE", "SECTIONS", "check_fields", "default",
    "key_for_parameter", "key_name", "keys_of", "refuse", "toml_message",
    "Principle", "PRINCIPLES", "WaveGeneratorLaw", "WAVE_GENERATOR_LAWS", "FlexsplineShape",
    "FLEXSPLINE_SHAPES", "ToothUnit", "TOOTH_UNITS", "WHOLE_DEPTH_MODULES", "SOLVER_GRID_LIMIT",
    "MAX_DEFORMATION_SHARE",
    "MIN_RIM", "ROOT_CLEARANCE_MODULES",
]

Principle = Literal["exact", "approximate"]
PRINCIPLES: tuple[str, ...] = get_args(Principle)
WaveGeneratorLaw = Literal["ellipse", "cosine"]
WAVE_GENERATOR_LAWS: tuple[str, ...] = get_args(WaveGeneratorLaw)
FlexsplineShape = Literal["cup", "hat", "ring"]
FLEXSPLINE_SHAPES: tuple[str, ...] = get_args(FlexsplineShape)
ToothUnit = Literal["mm", "module"]
TOOTH_UNITS: tuple[str, ...] = get_args(ToothUnit)

#: Allowed tooth whole depth h in modules. ISO 53 full depth is 2.25 m and strain wave
#: gear teeth are shorter (the reference: 1.53 m); outside this band the numbers are a typo
#: (a depth in the wrong unit, a module of another gear), and the arc checks further down
#: would blame an innocent key.
WHOLE_DEPTH_MODULES: tuple[float, float] = (0.5, 2.5)
#: Largest profile_samples * angle_grid_points: the solver evaluates the meshing function on
#: that grid at once (about 25 bytes a point, so 0.5 GiB here).
SOLVER_GRID_LIMIT = 20_000_000
#: Largest w0 as a share of the neutral radius r_m (beyond it the ring is not thin-walled).
MAX_DEFORMATION_SHARE = 0.1
#: Thinnest material (mm) accepted between the CS root circle, the bolt holes and the outside.
MIN_RIM = 0.1
#: Bottom clearance as a fraction of the module (ISO 53 basic rack: c = 0.25 m).
ROOT_CLEARANCE_MODULES = 0.25

#: One comment line per section, in the order of the design file.
SECTIONS: dict[str, str] = {
    "gear": "tooth counts and module",
    "tooth": "FS double-circular-arc tooth, right flank (the left mirrors it); paper symbols",
    "wave_generator": "shape of the deformed FS neutral layer",
    "solver": "sampling of the conjugate solver",
    "flexspline": "FS part; d = module x flexspline_teeth is the pitch diameter",
    "circular_spline": "CS part",
    "check": "strainwave check: interference of the deformed FS with the CS",
    "export": "STL tessellation",
    "verify": "strainwave verify: how close the part files on disk must be to the design",
}

_H_LOW, _H_HIGH = WHOLE_DEPTH_MODULES
_BODY = "diaphragm_thickness to cup_length - face_width"


def _tooth(name: str, kind: str, note: str, bounds: Bounds | None = None, **more: Any) -> Key:
    """A key of the FS tooth: every one of them decides conjugation."""
    return Key("tooth", name, kind, note, bounds, conjugation=True, **more)


#: Every design key by its dotted name, in the order of the design file.
KEYS: dict[str, Key] = {k.dotted: k for k in (
    Key("gear", "module", "length", "module m", POSITIVE, owner="tooth", conjugation=True),
    Key("gear", "flexspline_teeth", "count", "z1, FS teeth", Bounds(20, 1000),
        conjugation=True),
    Key("gear", "circular_spline_teeth", "count", "z2, CS teeth",
        rule="z2 - z1 > 0 and even: two-lobe WG", conjugation=True),
    # Held by the design (export.design.Design), not by the tooth: the math is in mm always.
    Key("tooth", "unit", "choice", "unit of the [tooth] lengths: mm, or multiples of "
        "gear.module (the tooth then scales with the module)", choices=TOOTH_UNITS,
        owner="design", field="tooth_unit",
        rule="left out: mm when the file gives tooth lengths, else the preset's, module"),
    _tooth("addendum", "length", "h_a, pitch line to tip", POSITIVE, rule="below whole_depth"),
    _tooth("whole_depth", "length", "h, root to tip", POSITIVE,
           rule=f"above addendum, {_H_LOW:g} to {_H_HIGH:g} x module"),
    _tooth("root_distance", "length", "d_s, neutral layer to tooth root", POSITIVE),
    _tooth("convex_radius", "length", "rho_a, tip-side arc", POSITIVE,
           rule="must reach the tip above the tangent"),
    _tooth("convex_shift", "length", "X_a, convex centre below the pitch line",
           rule="asin((h_a + X_a) / rho_a) > pressure angle"),
    _tooth("convex_offset", "length", "l_a, convex centre at x = -l_a",
           rule="the tip must keep a width > 0"),
    _tooth("concave_radius", "length", "rho_f, root-side arc", POSITIVE,
           rule="must reach the root; the root must fit the pitch"),
    _tooth("pressure_angle_deg", "angle", "delta_L, inclination of the common tangent",
           Bounds(0.0, 90.0, low_open=True, high_open=True)),
    _tooth("tangent_length", "length", "h_l, common tangent length", POSITIVE,
           rule="the concave centre is derived from it",
           follows="derived when concave_shift and concave_offset are given"),
    _tooth("concave_shift", "length", "X_f, concave centre above the pitch line",
           rule="give X_f and l_f instead of h_l", follows="derived from tangent_length"),
    _tooth("concave_offset", "length", "l_f, concave centre at x = pi m/2 + l_f",
           rule=f"the arcs must be tangent to one line to {DEFAULT_TOLERANCES.tangency_mm:g} mm",
           follows="derived from tangent_length"),
    Key("wave_generator", "deformation_coefficient", "ratio", "kappa, w0 = kappa m (z2 - z1)/2",
        POSITIVE, rule=f"w0 < {MAX_DEFORMATION_SHARE:.0%} of r_m", default=1.0,
        reason="(zero deformation is a rigid ring: no strain wave gearing, no conjugate "
               "action)", conjugation=True),
    Key("wave_generator", "law", "choice", "equal-perimeter ellipse or w0 cos 2 phi",
        choices=WAVE_GENERATOR_LAWS, default="ellipse", conjugation=True),
    Key("solver", "profile_samples", "count", "s samples on the flank", Bounds(30),
        rule=">= 3 x min_segment_samples", default=1200),
    Key("solver", "min_segment_samples", "count", "fewest samples of one segment", Bounds(10),
        default=100),
    Key("solver", "angle_grid_points", "count", "grid over [-90, 90] deg bracketing the roots",
        Bounds(181), rule=f"x profile_samples <= {SOLVER_GRID_LIMIT:,}", default=1441),
    Key("flexspline", "shape", "choice", "cup: diaphragm and hub, hat: outward flange, ring: "
        "bare ring", choices=FLEXSPLINE_SHAPES, default="cup"),
    Key("flexspline", "face_width", "length", "tooth face width", POSITIVE, follows="0.16 d"),
    Key("flexspline", "wall_thickness", "length", "root circle to bore", POSITIVE,
        rule="below the FS root radius", follows="2 d_s"),
    Key("flexspline", "cup_length", "length", "open end to outside of the bottom", POSITIVE,
        rule="> face_width + diaphragm_thickness", follows="0.8 d"),
    Key("flexspline", "diaphragm_thickness", "length", "bottom (cup) or flange web (hat)",
        POSITIVE, follows="wall_thickness"),
    Key("flexspline", "hub_diameter", "length", "cup: boss on the bottom", POSITIVE,
        rule="below the cup's inside diameter", follows="0.4 d"),
    Key("flexspline", "hub_bore_diameter", "length", "cup: bore through the boss", POSITIVE,
        rule="below hub_diameter", follows="0.2 d"),
    Key("flexspline", "hub_length", "length", "cup: boss length", POSITIVE, rule=_BODY,
        follows="0.1 d + diaphragm_thickness"),
    Key("flexspline", "flange_diameter", "length", "hat: flange outside", POSITIVE,
        rule="minus 2 flange_width above the FS root diameter",
        follows="FS root diameter + 0.4 d"),
    Key("flexspline", "flange_width", "length", "hat: radial width of the flange rim",
        POSITIVE, follows="0.1 d"),
    Key("flexspline", "flange_thickness", "length", "hat: axial thickness of the flange rim",
        POSITIVE, rule=_BODY, follows="0.1 d + diaphragm_thickness"),
    Key("circular_spline", "face_width", "length", "CS face width", POSITIVE,
        follows="the FS face width"),
    Key("circular_spline", "outer_diameter", "length", "rim outside", POSITIVE,
        rule=f"> CS root diameter + {2 * MIN_RIM:g}", follows="CS root diameter + 0.3 d"),
    Key("circular_spline", "root_radius", "length", "tooth-space bottom", POSITIVE,
        rule="beyond the FS tip + w0 and the CS concave arc's start",
        follows=f"FS tip radius + w0 + {ROOT_CLEARANCE_MODULES:g} m"),
    Key("circular_spline", "tip_radius", "length", "tooth tip", POSITIVE,
        rule="beyond the FS root + w0, on the CS convex arc", follows="the fitted flank's end"),
    Key("circular_spline", "bolt_holes", "count", "axial holes on the bolt circle", Bounds(0),
        rule="must not overlap", default=0),
    Key("circular_spline", "bolt_circle_diameter", "length", "bolt hole centres", POSITIVE,
        rule=f"holes >= {MIN_RIM:g} mm inside the rim", follows="mid-rim"),
    Key("circular_spline", "bolt_hole_diameter", "length", "bolt hole", POSITIVE,
        follows="0.3 x the rim width"),
    Key("circular_spline", "flank_offset", "length", "normal offset of the CS flank; > 0 "
        "thins the CS teeth", Bounds(-0.05, 0.05), reason="(a margin, not a redesign)",
        default=0.0),
    Key("check", "angles", "count", "WG angles over one turn", Bounds(1, 100_000), default=720),
    Key("check", "volume_angles", "count", "WG angles of the 3D check on the part meshes",
        Bounds(0, 100), rule="spread over the turn, plus the worst 2D angle", default=3),
    Key("check", "tolerance", "length", "overlap depth that counts as interference",
        Bounds(0.0, 0.1, low_open=True), default=5e-4),
    Key("check", "principle", "choice", "the deformation model that places the FS",
        choices=PRINCIPLES, default="exact"),
    Key("export", "stl_tolerance", "length", "chordal deviation of the STL facets",
        Bounds(1e-5, 0.1), default=1e-3),
    Key("export", "stl_angular_tolerance_deg", "angle", "angle between neighbouring facets",
        Bounds(0.5, 45.0), default=5.0),
    Key("verify", "radius_tolerance", "length", "tip and root radius of every tooth in the "
        "STEP files", Bounds(0.0, 0.1, low_open=True), default=1e-3),
    Key("verify", "face_width_tolerance", "length", "axial length of every tooth in the STEP "
        "files", Bounds(0.0, 0.1, low_open=True), default=1e-3),
    Key("verify", "flank_tolerance", "length", "normal deviation of the STEP files' flanks "
        "from the design", Bounds(0.0, 0.1, low_open=True), default=1e-3),
)}
_BY_PARAMETER = {k.parameter: k for k in KEYS.values()}


def keys_of(owner: str) -> tuple[Key, ...]:
    """The keys whose values a dataclass with ``KEY_OWNER = owner`` holds, in file order."""
    return tuple(k for k in KEYS.values() if k.owner == owner)


def key_for_parameter(parameter: str) -> Key | None:
    """The key of a math-layer name (``"tooth.pressure_angle"``), None when it has none."""
    return _BY_PARAMETER.get(parameter)


def _key(params: Any, field: str) -> Key:
    return _BY_PARAMETER[f"{params.KEY_OWNER}.{field}"]


def default(dotted: str) -> Any:
    """The fixed default of a key in the dataclass's unit, for the field's declaration."""
    return KEYS[dotted].inside_default


def check_fields(params: Any) -> None:
    """Check every field of a ``*Params`` instance that holds a key (:meth:`Key.check`)."""
    for key in keys_of(params.KEY_OWNER):
        key.check(getattr(params, key.field))


def refuse(params: Any, field: str, requirement: str, value: Any = None) -> ParameterError:
    """The ParameterError for ``field`` of a ``*Params`` (instance or class): its key's name
    and unit, ``value`` (default: the instance's field) and what is required."""
    return _key(params, field).error(getattr(params, field) if value is None else value,
                                     requirement)


def key_name(params: Any, field: str) -> str:
    """The dotted design-file name of ``field``, to name it in a message about another key."""
    return _key(params, field).dotted


def toml_message(err: ParameterError) -> str:
    """``err`` in the terms of a design file: the key's file name, its value in the file's
    unit (degrees for angles). Errors about no key keep their own text.

    Examples
    --------
    >>> angle = KEYS["tooth.pressure_angle_deg"]
    >>> err = angle.error(angle.to_inside(95.0), "must be < 90 deg")
    >>> toml_message(err)
    'tooth.pressure_angle_deg = 95 deg: must be < 90 deg'
    """
    key = key_for_parameter(err.parameter)
    if key is None:
        return str(err)
    return f"{key.dotted} = {format_value(key.to_toml(err.value), key.unit)}: {err.requirement}"
