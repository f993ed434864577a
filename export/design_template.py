"""The commented design file that ``strainwave init`` writes.

Every key of the registry (:data:`strainwave.profiles.keys.KEYS`) appears once, under its
comment line (:meth:`~strainwave.profiles.keys.Key.comment`: what it is, its unit, what is
allowed, its default). Keys the design sets are written as they are; keys left to a default
that follows the gear (``None`` in the ``*Params`` dataclasses) are written commented out
with the value they resolve to now, so that uncommenting one fixes that dimension and the
file still loads.
"""

from __future__ import annotations

import json
import math
from typing import Any

from strainwave.profiles.keys import KEYS, SECTIONS, key_name

from .design import Design, design_to_mapping

__all__ = ["resolved_defaults", "render_template"]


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
    from strainwave.cad.flank import active_cs_flank
    from strainwave.cad.layout import drive_layout

    tooth = design.gear.tooth
    scale = 1.0 / design.gear.module if design.tooth_unit == "module" else 1.0
    values = {key_name(tooth, field): getattr(tooth, "derived_" + field) * scale
              for field in ("tangent_length", "concave_shift", "concave_offset")}
    layout = drive_layout(design.gear, active_cs_flank(design.gear, design.solver),
                          design.flexspline, design.circular_spline)
    # The CS tip radius is left to the flank by the resolved dimensions too (None there).
    for key in KEYS.values():
        if key.optional and key.owner in ("flexspline", "circular_spline"):
            dims = layout.flexspline if key.owner == "flexspline" else layout.circular_spline
            resolved = getattr(dims, key.field)
            values[key.dotted] = layout.flank.tip_radius if resolved is None else resolved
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


def _comment(design: Design, key, given: dict[str, Any], defaults: dict[str, float]) -> str:
    """The comment line of a key; a [tooth] length says its unit and the value in the other
    unit too (a tooth in modules: "(x gear.module = 0.19 mm, ..."; in mm: "(mm = 0.598 m,")."""
    text = key.comment()
    if key.section != "tooth" or key.kind != "length":
        return text
    value = given["tooth"].get(key.name, defaults.get(key.dotted))
    module = design.gear.module
    if design.tooth_unit == "module":
        other = f"x gear.module = {value * module:.6g} mm" if value is not None else \
            "x gear.module"
    else:
        other = f"mm = {value / module:.6g} m" if value is not None else "mm"
    return text.replace("(mm", f"({other}", 1)


def render_template(design: Design, preset: str, defaults: dict[str, float],
                    header: str | None = None) -> str:
    """The commented TOML text of ``design``.

    ``defaults`` gives the values of the keys that ``design`` leaves open (see
    :func:`resolved_defaults`); a key that is neither set nor in ``defaults`` is a
    KeyError, so a new key cannot be left out of the template silently. ``header``: comment
    lines that replace the ``strainwave init`` header (``strainwave design`` says there what
    it optimised).
    """
    given = design_to_mapping(design)
    lines = [_HEADER.format(preset=preset) if header is None else header,
             "# design name: strainwave build writes into out/<name>/ (a folder name)",
             f"name = {_literal(given['name'], exact=True)}"]
    for section, note in SECTIONS.items():
        lines += ["", f"# {note}", f"[{section}]"]
        for key in (k for k in KEYS.values() if k.section == section):
            lines.append(f"# {_comment(design, key, given, defaults)}")
            if key.name in given[section]:
                lines.append(f"{key.name} = {_literal(given[section][key.name], exact=True)}")
            else:
                lines.append(f"# {key.name} = {_literal(defaults[key.dotted], exact=False)}")
    return "\n".join(lines) + "\n"
