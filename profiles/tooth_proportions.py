"""The DCA tooth in modules, and the tooth proportions a designed gear keeps.

A strain wave gear scales with its module: with every tooth length a multiple of m, the
neutral radius r_m = m z1/2 - (h - h_a + d_s) and the deformation w0 = kappa m (z2 - z1)/2
scale too, so the conjugate solution of a tooth in modules depends on z1, z2, the wave
generator and the coefficient only (the absolute tolerances, such as the 0.5 um interference
depth, do not scale). :class:`ToothProportions` is that tooth; ``tooth(module)`` gives the
:class:`~strainwave.profiles.params.DCAParams` in mm.

==================  ==========  =============================================================
field               paper       meaning (all lengths in modules)
==================  ==========  =============================================================
addendum            h_a / m     pitch line to tip
whole_depth         h / m       root to tip
root_distance       d_s / m     neutral layer to root (half the FS rim)
convex_radius       rho_a / m   tip-side arc
convex_shift        X_a / m     convex centre below the pitch line
convex_offset       l_a / m     convex centre at x = -l_a
concave_radius      rho_f / m   root-side arc
pressure_angle      delta_L     common tangent's inclination (rad)
tangent_length      h_l / m     common tangent (the concave centre is derived, errata 1)
==================  ==========  =============================================================

:class:`ProportionLimits` states what a gear engineer accepts for a DCA strain wave tooth
(the paper's tooth is well inside every limit); :func:`tooth_figures` measures a tooth and
:func:`proportion_violations` says which limit it breaks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import DCAParams
from .tooth import DCAProfile

__all__ = ["ToothProportions", "ProportionLimits", "ToothFigures", "tooth_figures",
           "proportion_violations", "DEFAULT_PROPORTION_LIMITS"]


@dataclass(frozen=True)
class ToothProportions:
    """A DCA tooth with every length in modules (see the module docstring).

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> reference = ToothProportions.of_tooth(REFERENCE_GEAR.tooth)
    >>> round(reference.whole_depth, 4), round(reference.tooth(0.5).whole_depth, 6)
    (1.5276, 0.76378)
    """

    addendum: float
    whole_depth: float
    root_distance: float
    convex_radius: float
    convex_shift: float
    convex_offset: float
    concave_radius: float
    pressure_angle: float
    tangent_length: float

    @classmethod
    def of_tooth(cls, tooth: DCAParams) -> "ToothProportions":
        """The proportions of a tooth in mm (its tangent length as derived, errata 1)."""
        m = tooth.module
        return cls(addendum=tooth.addendum / m, whole_depth=tooth.whole_depth / m,
                   root_distance=tooth.root_distance / m, convex_radius=tooth.convex_radius / m,
                   convex_shift=tooth.convex_shift / m, convex_offset=tooth.convex_offset / m,
                   concave_radius=tooth.concave_radius / m, pressure_angle=tooth.pressure_angle,
                   tangent_length=tooth.derived_tangent_length / m)

    def tooth(self, module: float) -> DCAParams:
        """The tooth in mm for ``module`` (mm); raises ParameterError when it is not a valid
        DCA tooth."""
        m = module
        return DCAParams(module=m, addendum=self.addendum * m, whole_depth=self.whole_depth * m,
                         root_distance=self.root_distance * m,
                         convex_radius=self.convex_radius * m,
                         convex_shift=self.convex_shift * m, convex_offset=self.convex_offset * m,
                         concave_radius=self.concave_radius * m,
                         pressure_angle=self.pressure_angle,
                         tangent_length=self.tangent_length * m)


@dataclass(frozen=True)
class ProportionLimits:
    """Accepted proportions of a designed DCA tooth, (low, high) in modules unless named.

    Attributes
    ----------
    whole_depth : h / m. Strain wave teeth are short (ISO 53 full depth is 2.25 m; the
        paper's DCA tooth is 1.53 m, short-tooth practice about 1.0-1.6 m).
    addendum : h_a / m (the paper: 0.60).
    addendum_share : h_a / h, the depth split (the paper: 0.39).
    thickness_ratio : space / tooth width on the FS pitch line (the paper's k: 1.785 here,
        errata 3); thinner FS teeth than spaces, as the flexspline's rim carries the load.
    convex_radius, concave_radius : rho_a / m, rho_f / m (the paper: 1.89, 2.05).
    pressure_angle_deg : delta_L in degrees (the paper: 12).
    tangent_length : h_l / m (the paper: 0.157).
    tip_width : smallest width of the tip flat, 2 x_A / m (the paper: 0.70): no pointed tip.
    root_gap : smallest gap between two FS teeth at the root line / m (the paper: 1.18):
        room for the tool and for a root fillet.
    """

    whole_depth: tuple[float, float] = (1.0, 2.0)
    addendum: tuple[float, float] = (0.35, 0.95)
    addendum_share: tuple[float, float] = (0.25, 0.6)
    thickness_ratio: tuple[float, float] = (1.0, 2.4)
    convex_radius: tuple[float, float] = (0.8, 3.5)
    concave_radius: tuple[float, float] = (0.8, 3.5)
    pressure_angle_deg: tuple[float, float] = (5.0, 20.0)
    tangent_length: tuple[float, float] = (0.02, 1.0)
    tip_width: float = 0.2
    root_gap: float = 0.2


DEFAULT_PROPORTION_LIMITS = ProportionLimits()


@dataclass(frozen=True)
class ToothFigures:
    """The proportions of one tooth as :class:`ProportionLimits` states them (modules,
    degrees, ratios)."""

    whole_depth: float
    addendum: float
    addendum_share: float
    thickness_ratio: float
    convex_radius: float
    concave_radius: float
    pressure_angle_deg: float
    tangent_length: float
    tip_width: float
    root_gap: float

    def as_dict(self) -> dict[str, float]:
        return {name: float(getattr(self, name)) for name in self.__dataclass_fields__}


def _half_width_at(profile: DCAProfile, height: float) -> float:
    """x of the right flank at tooth-frame height ``height`` (mm): the flank falls
    monotonically from A to D, sampled every 0.1 um or so and interpolated (the chord
    sagitta is below 1e-8 mm)."""
    points = profile.point(np.linspace(0.0, profile.length, 4001))
    return float(np.interp(height, points[::-1, 1], points[::-1, 0]))


def tooth_figures(tooth: DCAParams) -> ToothFigures:
    """Measure the proportions of ``tooth``.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> figures = tooth_figures(REFERENCE_GEAR.tooth)
    >>> round(figures.thickness_ratio, 3), round(figures.tip_width, 3)
    (1.785, 0.705)
    """
    m = tooth.module
    profile = DCAProfile(tooth)
    width = 2 * _half_width_at(profile, tooth.pitch_height)
    pitch = math.pi * m
    root_x = float(profile.point(profile.length)[0])
    return ToothFigures(
        whole_depth=tooth.whole_depth / m, addendum=tooth.addendum / m,
        addendum_share=tooth.addendum / tooth.whole_depth,
        thickness_ratio=(pitch - width) / width,
        convex_radius=tooth.convex_radius / m, concave_radius=tooth.concave_radius / m,
        pressure_angle_deg=math.degrees(tooth.pressure_angle),
        tangent_length=tooth.derived_tangent_length / m,
        tip_width=2 * float(profile.point(0.0)[0]) / m,
        root_gap=(pitch - 2 * root_x) / m)


def proportion_violations(figures: ToothFigures,
                          limits: ProportionLimits = DEFAULT_PROPORTION_LIMITS
                          ) -> list[tuple[str, float, str]]:
    """The limits that ``figures`` break: (figure name, value, what is allowed), empty when
    the tooth is accepted."""
    broken = []
    for name in ("whole_depth", "addendum", "addendum_share", "thickness_ratio",
                 "convex_radius", "concave_radius", "pressure_angle_deg", "tangent_length"):
        low, high = getattr(limits, name)
        value = getattr(figures, name)
        if not low <= value <= high:
            broken.append((name, value, f"{low:g} to {high:g}"))
    for name in ("tip_width", "root_gap"):
        value = getattr(figures, name)
        if value < getattr(limits, name):
            broken.append((name, value, f">= {getattr(limits, name):g}"))
    return broken
