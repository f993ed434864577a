"""What a design key is: :class:`Key` (section, name, kind, unit, range, choices, rules,
default, note) and its :class:`Bounds`, with the one check of a single value
(:meth:`Key.check`: the type, finite, within the range). The keys themselves are the table
:data:`strainwave.profiles.keys.KEYS`. Plain Python, like the table.

Examples
--------
>>> key = Key("check", "tolerance", "length", "overlap depth", Bounds(0.0, 0.1, low_open=True))
>>> key.requirement(), key.comment()
('must lie in (0, 0.1] mm', 'overlap depth (mm, > 0 and <= 0.1)')
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Literal

from .errors import ParameterError

__all__ = ["Bounds", "Key", "Kind", "POSITIVE"]

Kind = Literal["length", "angle", "count", "ratio", "choice"]
#: The unit of each kind in a design file; inside, angles are in radians.
_UNITS = {"length": "mm", "angle": "deg", "count": "", "ratio": "", "choice": ""}


@dataclass(frozen=True)
class Bounds:
    """An allowed range in the unit of the design file; an open end refuses the end itself.

    Examples
    --------
    >>> Bounds(0.0, 0.1, low_open=True).holds(0.1), Bounds(0.0, 0.1, low_open=True).short()
    (True, '> 0 and <= 0.1')
    """

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def holds(self, value: float, scale: float = 1.0) -> bool:
        """Whether ``value`` lies in the range, the ends multiplied by ``scale``."""
        low, high = (None if b is None else b * scale for b in (self.low, self.high))
        return ((low is None or (value > low if self.low_open else value >= low))
                and (high is None or (value < high if self.high_open else value <= high)))

    def short(self) -> str:
        """The range in a few characters, for the template: "> 0", "1 to 100000"."""
        if self.low is not None and self.high is not None \
                and not (self.low_open or self.high_open):
            return f"{_num(self.low)} to {_num(self.high)}"
        ends = []
        if self.low is not None:
            ends.append(f"{'>' if self.low_open else '>='} {_num(self.low)}")
        if self.high is not None:
            ends.append(f"{'<' if self.high_open else '<='} {_num(self.high)}")
        return " and ".join(ends)

    def words(self, unit: str, whole: bool) -> str:
        """The range as a requirement, after "must" ("be > 0", "lie in (0, 0.1] mm")."""
        closed = self.low is not None and self.high is not None \
            and not (self.low_open or self.high_open)
        if whole:
            return f"be a whole number {'from ' if closed else ''}{self.short()}"
        if self.low is None or self.high is None:
            return f"be {self.short()}"
        unit = f" {unit}" if unit else ""
        if closed:
            return f"lie between {_num(self.low)} and {_num(self.high)}{unit}"
        return (f"lie in {'(' if self.low_open else '['}{_num(self.low)}, {_num(self.high)}"
                f"{')' if self.high_open else ']'}{unit}")


def _num(value: float) -> str:
    return str(value) if isinstance(value, int) else f"{value:g}"


POSITIVE = Bounds(0.0, low_open=True)


@dataclass(frozen=True)
class Key:
    """One design key; see the module docstring.

    ``owner`` and ``field`` name the ``*Params`` dataclass field that holds the value (by the
    dataclass's ``KEY_OWNER``): by default the section and the TOML name without ``_deg``.
    ``rule`` says in words what else is allowed (relations to other keys, checked by the
    dataclass); ``reason`` is added to a range refusal. ``default`` is a fixed default in
    the file's unit; ``follows`` the rule by which a key left out follows the gear (the value
    is then ``None`` in the dataclass); with neither the key takes the preset's value.
    ``conjugation``: the key decides whether the design is dual conjugate.
    """

    section: str
    name: str
    kind: Kind
    note: str
    bounds: Bounds | None = None
    choices: tuple[str, ...] = ()
    rule: str = ""
    reason: str = ""
    default: Any = None
    follows: str = ""
    owner: str = ""
    field: str = ""
    conjugation: bool = False

    def __post_init__(self) -> None:
        if not self.owner:
            object.__setattr__(self, "owner", self.section)
        if not self.field:
            object.__setattr__(self, "field", self.name.removesuffix("_deg"))

    @property
    def dotted(self) -> str:
        """The key as a design file and ``--set`` spell it, e.g. ``tooth.pressure_angle_deg``."""
        return f"{self.section}.{self.name}"

    @property
    def parameter(self) -> str:
        """The name the math layer gives the value, e.g. ``tooth.pressure_angle``."""
        return f"{self.owner}.{self.field}"

    @property
    def unit(self) -> str:
        """Unit in the design file: "mm", "deg" or "" (counts, ratios, choices)."""
        return _UNITS[self.kind]

    @property
    def inside_unit(self) -> str:
        """Unit of the dataclass field: radians for angles, else :attr:`unit`."""
        return "rad" if self.kind == "angle" else self.unit

    @property
    def optional(self) -> bool:
        """The value may be left open (``None``): it then follows the gear or is derived."""
        return bool(self.follows)

    def _real(self, value: Any) -> bool:
        return self.kind in ("length", "angle", "ratio") and _is_real(value)

    def to_inside(self, value: Any) -> Any:
        """A design-file value in the dataclass's unit (whole numbers become floats, degrees
        radians); anything else unchanged, for :meth:`check` to refuse."""
        if not self._real(value):
            return value
        return math.radians(value) if self.kind == "angle" else float(value)

    def to_toml(self, value: Any) -> Any:
        """A field value in the design file's unit. Angles are rounded to 12 digits of a
        degree, so that a preset given in whole degrees round-trips bit for bit."""
        if self.kind == "angle" and _is_real(value):
            return round(math.degrees(value), 12)
        return value

    @property
    def inside_default(self) -> Any:
        """The fixed default in the dataclass's unit (``None`` when there is none)."""
        return self.to_inside(self.default)

    def error(self, value: Any, requirement: str) -> ParameterError:
        """The ParameterError of this key for ``value`` (in the dataclass's unit)."""
        return ParameterError(self.parameter, value, requirement, self.inside_unit)

    def requirement(self) -> str:
        """What a single value must be, after the key and its value in a message."""
        if self.kind == "choice":
            return f"is not a valid option, must be one of {list(self.choices)}"
        if self.kind == "count":
            return "must " + (self.bounds.words("", whole=True) if self.bounds
                              else "be a whole number")
        if self.bounds is None:
            return "must be a finite number" + (f" in {self.unit}" if self.unit else "")
        return f"must {self.bounds.words(self.unit, whole=False)}" + (
            f" {self.reason}" if self.reason else "")

    def check(self, value: Any) -> None:
        """Refuse ``value`` (in the dataclass's unit) unless it has the key's type, is finite
        and lies in the range: the one check of every single value.

        Raises
        ------
        ParameterError
            Naming :attr:`parameter`, the value and :meth:`requirement`.
        """
        if value is None and self.optional:
            return
        if self.kind == "choice":
            if value not in self.choices:
                raise self.error(value, self.requirement())
            return
        if self.kind == "count":
            whole = isinstance(value, numbers.Integral) and not isinstance(value, bool)
            if not whole or (self.bounds is not None and not self.bounds.holds(value)):
                raise self.error(value, self.requirement())
            return
        if not _is_real(value) or not math.isfinite(value):
            raise self.error(value, "must be a finite number"
                             + (f" in {self.unit}" if self.unit else ""))
        scale = math.pi / 180 if self.kind == "angle" else 1.0
        if self.bounds is not None and not self.bounds.holds(value, scale):
            raise self.error(value, self.requirement())

    def comment(self) -> str:
        """The line that ``strainwave init`` writes above the key: the note, then in brackets
        the unit and what is allowed, the rules, the default."""
        allowed = [self.unit] if self.unit else []
        if self.kind == "count":
            allowed.append("whole number")
        if self.kind == "choice":
            allowed.append(" | ".join(f'"{c}"' for c in self.choices))
        if self.bounds is not None:
            allowed.append(self.bounds.short())
        groups = [", ".join(allowed)] + [t for t in (self.rule, self.default_text()) if t]
        return f"{self.note} ({'; '.join(g for g in groups if g)})"

    def default_text(self) -> str:
        """"default 720", "default 0.16 d", or "" when the preset gives the value."""
        if self.follows:
            return f"default {self.follows}"
        if self.default is None:
            return ""
        return f'default "{self.default}"' if isinstance(self.default, str) \
            else f"default {_num(self.default)}"


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)
