"""Errors raised by the math layer.

Every error names what was wrong and what is allowed, so that the command line can show it
to a designer as it is (no traceback needed to understand it).
"""

from __future__ import annotations

import math

__all__ = ["ParameterError", "DesignError"]


class DesignError(ValueError):
    """A design that is valid parameter by parameter but cannot work as a whole."""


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
        shown = f"{self.value!r}"
        if self.unit == "rad" and isinstance(self.value, (int, float)):
            shown = f"{self.value:.9g} rad ({math.degrees(self.value):.9g} deg)"
        elif self.unit and isinstance(self.value, (int, float)):
            shown = f"{self.value:.9g} {self.unit}"
        return f"{self.parameter} = {shown}: {self.requirement}"
