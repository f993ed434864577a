"""One verified figure against its limit: the checks of report.json and the criteria of a
design search are the same kind of thing.

Examples
--------
>>> Check("interference depth", 0.12, 0.5, "um").passed
True
>>> Check("smallest backlash", float("nan"), 0.0, "um", at_least=True).passed
False
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Check"]


@dataclass(frozen=True)
class Check:
    """One verified figure: ``value`` against ``limit`` (``value <= limit`` unless
    ``at_least`` (>=) or ``exact`` (==)), in ``unit``; a figure that could not be measured
    (NaN) fails."""

    name: str
    value: float
    limit: float
    unit: str
    at_least: bool = False
    detail: str = ""
    exact: bool = False

    @property
    def rule(self) -> str:
        return "==" if self.exact else ">=" if self.at_least else "<="

    @property
    def passed(self) -> bool:
        if self.exact:
            return self.value == self.limit
        return self.value >= self.limit if self.at_least else self.value <= self.limit

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "value": float(self.value),
                "tolerance": float(self.limit), "unit": self.unit,
                "rule": self.rule, "passed": bool(self.passed), "detail": self.detail}
