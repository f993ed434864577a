"""Presets shipped with the package.

``REFERENCE_GEAR`` is the paper's example: m = 0.3175 mm, z1 = 160, z2 = 162, radial
deformation coefficient 1.0, elliptical wave generator (equal-perimeter ellipse).

Primary inputs, as printed in the paper: m, h_a, h, X_a, l_a, rho_a, rho_f, delta_L, d_s and
the tangent length h_l = 0.05 mm. Derived (errata 1): the concave-arc centre
O_f = O_a + (rho_a + rho_f)(cos delta_L, sin delta_L) + h_l (sin delta_L, -cos delta_L)
= (0.820180, 0.820082) mm, i.e. l_f = 0.321451 mm and X_f = 0.110082 mm, where the paper prints
the rounded l_f = 0.3214 and X_f = 0.1100 (those miss the common tangent by 0.068 um). The
paper's k = 1.7751 is an output, not an input (errata 3).
"""

from __future__ import annotations

import math

from .params import DCAParams, GearParams, WaveGeneratorParams

__all__ = ["REFERENCE_GEAR", "PRESETS"]

REFERENCE_GEAR = GearParams(
    tooth=DCAParams(
        module=0.3175,
        addendum=0.19,
        whole_depth=0.485,
        root_distance=0.415,
        convex_radius=0.60,
        convex_shift=0.1009,
        convex_offset=0.4129,
        concave_radius=0.65,
        pressure_angle=math.radians(12.0),
        tangent_length=0.05,
    ),
    flexspline_teeth=160,
    circular_spline_teeth=162,
    wave_generator=WaveGeneratorParams(deformation_coefficient=1.0, law="ellipse"),
)

#: Presets by name.
PRESETS: dict[str, GearParams] = {"reference": REFERENCE_GEAR}
