"""Errors raised by the math layer.

Every error names what was wrong and what is allowed, so that the command line can show it
to a designer as it is (no traceback needed to understand it).
"""

from __future__ import annotations

import math

__all__ = ["ParameterError", "DesignError", "ConjugationError", "format_value"]


class DesignError(ValueError):
    """A design that is valid parameter by parameter but cannot work as a whole."""


class ConjugationError(DesignError):
    """The conjugate CS flank cannot be made: the design is not dual conjugate (the solver
    finds no conjugate position for some flank points, a CTP piece that a CS arc is fitted to
    is missing) or the two fitted arcs have no common tangent. What decides it are the design
    keys marked ``conjugation`` in :data:`strainwave.profiles.keys.KEYS` (the tooth, the
    tooth counts, the wave generator), so a command that refuses the design names those."""


def format_value(value: object, unit: str) -> str:
    """A value for a message: numbers with their unit (radians also in degrees), anything
    else (a string, a bool, None) as its repr.

    Examples
    --------
    >>> format_value(0.5, "mm"), format_value(True, "mm"), format_value("0.5", "mm")
    ('0.5 mm', 'True', "'0.5'")
    """
    if not unit or isinstance(value, bool) or not isinstance(value, (int, float)):
        return repr(value)
    if unit == "rad":
        return f"{value:.9g} rad ({math.degrees(value):.9g} deg)"
    return f"{value:.9g} {unit}"


class ParameterError(DesignError):
    """One parameter has a value outside its allowed range.

    Attributes
    ----------
    parameter : str
        Dotted name of the parameter, e.g. ``"tooth.convex_radius"``.
    value : object
        The offending value, in the unit of the parameter (``unit``).
    requirement : str
        What is allowed, e.g. ``"must be > 0"``.
    unit : str
        ``"mm"``, ``"rad"``, ``""`` for counts and ratios.
    """

    def __init__(self, parameter: str, value: object, requirement: str, unit: str = "") -> None:
        self.parameter = parameter
        self.value = value
        self.requirement = requirement
        self.unit = unit
        super().__init__(self._render())

    def _render(self) -> str:
        return f"{self.parameter} = {format_value(self.value, self.unit)}: {self.requirement}"
