"""The one place that says how close is equal in the math layer.

Pass a :class:`Tolerances` explicitly where a function needs one; ``DEFAULT_TOLERANCES`` is
what the presets and the command line use.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tolerances", "DEFAULT_TOLERANCES"]


@dataclass(frozen=True)
class Tolerances:
    """Numerical tolerances (mm and rad).

    Attributes
    ----------
    tangency_mm : float
        How far an arc may miss the common tangent line and still count as tangent (G1).
    root_angle_rad : float
        Width of the bracket at which a conjugate-angle root is accepted.
    residual_mm : float
        Largest meshing residual |n . v| (mm per rad of the solver parameter) of a root.
    map_rad : float
        Accuracy of the deformation map phi1 <-> phi.
    """

    tangency_mm: float = 1e-9
    root_angle_rad: float = 1e-14
    residual_mm: float = 1e-10
    map_rad: float = 1e-13


DEFAULT_TOLERANCES = Tolerances()
