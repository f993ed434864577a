"""Presets shipped with the package.

``REFERENCE_GEAR`` is the paper's example: m = 0.3175 mm, z1 = 160, z2 = 162, radial
deformation coefficient 1.0, elliptical wave generator (equal-perimeter ellipse).

Primary inputs, as printed in the paper: m, h_a, h, X_a, l_a, rho_a, rho_f, delta_L, d_s and
the tangent length h_l = 0.05 mm. Derived (errata 1): the concave-arc centre
O_f = O_a + (rho_a + rho_f)(cos delta_L, sin delta_L) + h_l (sin delta_L, -cos delta_L)
= (0.820180, 0.820082) mm, i.e. l_f = 0.321451 mm and X_f = 0.110082 mm, where the paper prints
the rounded l_f = 0.3214 and X_f = 0.1100 (those miss the common tangent by 0.068 um). The
paper's k = 1.7751 is an output, not an input (errata 3).

``SMALL_REDUCER`` (m = 0.2 mm, z1 = 100) and ``LARGE_REDUCER`` (m = 0.5 mm, z1 = 200) were
made by ``strainwave design`` (:mod:`strainwave.profiles.synthesis`) from the reference preset
with the gear keys set and ``--keep-flank-offset`` (a preset has no CS part keys): the
tooth in modules and the coefficient as the written files hold them. Both meet every
criterion of the search and build with every check passing (tests/test_presets.py).
"""

from __future__ import annotations

import math

from .params import DCAParams, GearParams, WaveGeneratorParams
from .tooth_proportions import ToothProportions

__all__ = ["REFERENCE_GEAR", "SMALL_REDUCER", "LARGE_REDUCER", "PRESETS"]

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

#: The reference tooth's d_s in modules, kept by the search (the FS rim is not searched).
_ROOT_DISTANCE = 0.415 / 0.3175


def _designed(module: float, teeth: int, kappa: float, pressure_deg: float,
              **proportions: float) -> GearParams:
    """A gear whose tooth `strainwave design` chose: the tooth in modules (d_s kept)."""
    tooth = ToothProportions(root_distance=_ROOT_DISTANCE, pressure_angle=math.radians(
        pressure_deg), **proportions).tooth(module)
    return GearParams(tooth=tooth, flexspline_teeth=teeth, circular_spline_teeth=teeth + 2,
                      wave_generator=WaveGeneratorParams(deformation_coefficient=kappa,
                                                         law="ellipse"))


#: `strainwave design --set gear.module=0.2 --set gear.flexspline_teeth=100
#: --set gear.circular_spline_teeth=102 --keep-flank-offset` (384 teeth judged): normal
#: backlash -0.073 to +0.080 um over 14 teeth in mesh, interference depth 0.17 um.
SMALL_REDUCER = _designed(0.2, 100, 1.05767, 11.416, addendum=0.638351,
                          whole_depth=1.505126, convex_radius=1.969038, convex_shift=0.328742,
                          convex_offset=1.386194, concave_radius=2.139731,
                          tangent_length=0.196102)

#: `strainwave design --set gear.module=0.5 --set gear.flexspline_teeth=200
#: --set gear.circular_spline_teeth=202 --keep-flank-offset` (448 teeth judged): normal
#: backlash -0.122 to +0.681 um over 27 teeth in mesh, interference depth 0.24 um.
LARGE_REDUCER = _designed(0.5, 200, 1.00559, 10.077, addendum=0.59604, whole_depth=1.540043,
                          convex_radius=1.981621, convex_shift=0.39088,
                          convex_offset=1.403356, concave_radius=2.223645,
                          tangent_length=0.157714)

#: Presets by name.
PRESETS: dict[str, GearParams] = {"reference": REFERENCE_GEAR, "small-reducer": SMALL_REDUCER,
                                  "large-reducer": LARGE_REDUCER}
