"""Validated, frozen inputs of the math layer (millimetres and radians).

Symbols of the paper (``../shared/docs/paper.md``) and the names used here:

==========  =======================  ==================================================
paper       field                    meaning
==========  =======================  ==================================================
m           ``module``               module (mm)
h_a         ``addendum``             addendum above the FS pitch line (mm)
h           ``whole_depth``          tooth depth, root to tip (mm)
d_s         ``root_distance``        neutral layer to tooth root (mm)
rho_a       ``convex_radius``        radius of the convex (tip-side) arc (mm)
X_a         ``convex_shift``         radial shift of the convex-arc centre (mm)
l_a         ``convex_offset``        lateral offset of the convex-arc centre (mm)
rho_f       ``concave_radius``       radius of the concave (root-side) arc (mm)
delta_L     ``pressure_angle``       inclination of the common tangent (rad)
h_l         ``tangent_length``       length of the common tangent (mm)
X_f         ``concave_shift``        radial shift of the concave-arc centre (mm)
l_f         ``concave_offset``       lateral offset of the concave-arc centre (mm)
z1, z2      ``*_teeth``              FS and CS tooth counts
w0          ``radial_deformation``   deformation at the major axis, kappa*m*(z2-z1)/2
r_m         ``neutral_radius``       FS neutral-layer radius, m*z1/2 - (h - h_a + d_s)
==========  =======================  ==================================================

The concave-arc centre is *derived* by default: given ``tangent_length`` the centre is placed
so that both arcs are exactly tangent to the common line (errata 1). Giving ``concave_shift``
and ``concave_offset`` instead (the paper's way) is allowed, but then the arcs must be tangent
to one line within the tangency tolerance, or the profile is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .keys import (KEYS, MAX_DEFORMATION_SHARE, SOLVER_GRID_LIMIT, WAVE_GENERATOR_LAWS,
                   WHOLE_DEPTH_MODULES, WaveGeneratorLaw, check_fields, default, key_name,
                   refuse)
from .tolerances import DEFAULT_TOLERANCES

__all__ = [
    "DCAParams",
    "WaveGeneratorParams",
    "GearParams",
    "SolverParams",
    "WaveGeneratorLaw",
    "WAVE_GENERATOR_LAWS",
    "WHOLE_DEPTH_MODULES",
    "FLEXSPLINE_TEETH_RANGE",
    "SOLVER_GRID_LIMIT",
]

#: Allowed FS tooth counts z1 (the range of the key ``gear.flexspline_teeth``). Near 20 the
#: two-lobe wave is out of proportion to the ring (w0 = m is over 10 % of r_m); above 1000
#: (ratio 500 at z2 - z1 = 2) nobody makes such a gear, and the solids (8 edges a tooth)
#: only get slow.
FLEXSPLINE_TEETH_RANGE: tuple[int, int] = (KEYS["gear.flexspline_teeth"].bounds.low,
                                           KEYS["gear.flexspline_teeth"].bounds.high)


@dataclass(frozen=True)
class DCAParams:
    """Double-circular-arc flexspline tooth (right flank; the left flank is its mirror).

    Lengths in mm, angles in rad. See the module docstring for the symbol table.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> round(REFERENCE_GEAR.tooth.concave_center[0], 6)
    0.82018
    """

    KEY_OWNER: ClassVar[str] = "tooth"

    module: float
    addendum: float
    whole_depth: float
    root_distance: float
    convex_radius: float
    convex_shift: float
    convex_offset: float
    concave_radius: float
    pressure_angle: float
    tangent_length: float | None = None
    concave_shift: float | None = None
    concave_offset: float | None = None
    tangency_tolerance: float = field(default=DEFAULT_TOLERANCES.tangency_mm, repr=False)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.whole_depth <= self.addendum:
            raise refuse(self, "whole_depth", f"must be larger than {key_name(self, 'addendum')}"
                                              f" = {self.addendum:.9g} mm")
        low, high = WHOLE_DEPTH_MODULES
        if not low * self.module <= self.whole_depth <= high * self.module:
            raise refuse(self, "whole_depth",
                         f"must lie between {low:g} and {high:g} modules ({low * self.module:.6g}"
                         f" to {high * self.module:.6g} mm for the module {self.module:.6g} mm)")
        sin_a = (self.addendum + self.convex_shift) / self.convex_radius
        if not -1.0 < sin_a <= 1.0:
            raise refuse(self, "convex_shift",
                         "(addendum + convex_shift) / convex_radius must lie in (-1, 1] "
                         f"(it is {sin_a:.9g}): the convex arc does not reach the tooth tip")
        if math.asin(sin_a) <= self.pressure_angle:
            raise refuse(self, "convex_shift",
                         "the convex arc must start above the common tangent: "
                         "asin((addendum + convex_shift) / convex_radius) must exceed the "
                         f"pressure angle ({math.degrees(math.asin(sin_a)):.6g} deg <= "
                         f"{math.degrees(self.pressure_angle):.6g} deg)")
        given = (self.concave_shift is not None, self.concave_offset is not None)
        if given[0] != given[1]:
            # Name the half that was given, with its value: that is what the user typed.
            have, missing = (("concave_shift", "concave_offset") if given[0]
                             else ("concave_offset", "concave_shift"))
            raise refuse(self, have, f"give {key_name(self, missing)} too: the concave centre "
                                     f"needs both (or neither, with "
                                     f"{key_name(self, 'tangent_length')})")
        if self.tangent_length is None and not given[0]:
            raise refuse(self, "tangent_length",
                         f"give {key_name(self, 'tangent_length')} (the concave centre is then "
                         f"derived) or both {key_name(self, 'concave_shift')} and "
                         f"{key_name(self, 'concave_offset')}")
        if given[0]:
            self._check_given_concave_centre()
        sin_f = (self.concave_center[1] - self.root_distance) / self.concave_radius
        if not -1.0 < sin_f <= 1.0:
            raise refuse(self, "concave_radius",
                         "the concave arc must reach the root line: (concave-centre height - "
                         f"root_distance) / concave_radius must lie in (-1, 1] (it is "
                         f"{sin_f:.9g})")
        if math.asin(sin_f) <= self.pressure_angle:
            raise refuse(self, "concave_radius",
                         f"the common tangent ends below the tooth root; shorten "
                         f"{key_name(self, 'tangent_length')} or raise the concave centre")
        tip_half_width = self.convex_center[0] + self.convex_radius * math.sqrt(1 - sin_a**2)
        if tip_half_width <= 0:
            raise refuse(self, "convex_offset",
                         f"the tooth tip is pointed (half width {tip_half_width:.6g} mm <= 0); "
                         f"reduce {key_name(self, 'convex_offset')}")
        root_half_width = self.concave_center[0] - self.concave_radius * math.sqrt(1 - sin_f**2)
        if root_half_width >= math.pi * self.module / 2:
            raise refuse(self, "concave_radius",
                         f"the tooth does not fit the pitch: its root half width "
                         f"{root_half_width:.6g} mm must be below half the pitch, pi*module/2 = "
                         f"{math.pi * self.module / 2:.6g} mm")

    def _check_given_concave_centre(self) -> None:
        centre_gap = np.subtract(self.concave_center, self.convex_center)
        normal_gap = float(centre_gap @ self.line_normal)
        miss = normal_gap - (self.convex_radius + self.concave_radius)
        if abs(miss) > self.tangency_tolerance:
            raise refuse(self, "concave_offset",
                         f"the arcs are not tangent to one common line: the concave arc misses "
                         f"it by {miss * 1e3:.6g} um (allowed {self.tangency_tolerance * 1e3:.3g}"
                         f" um). Give {key_name(self, 'tangent_length')} instead and the "
                         "concave centre is derived")
        length = float(centre_gap @ self.line_direction)
        if length <= 0:
            raise refuse(self, "concave_shift",
                         f"the common tangent has length {length:.6g} mm; it must be > 0")
        if self.tangent_length is not None \
                and abs(length - self.tangent_length) > self.tangency_tolerance:
            raise refuse(self, "tangent_length",
                         f"disagrees with the given concave centre, which makes it "
                         f"{length:.9g} mm; give one or the other")

    # Derived geometry (tooth frame: origin on the neutral layer, Y along the tooth axis).
    @property
    def line_direction(self) -> np.ndarray:
        """Unit direction of the common tangent, from B (convex end) to C (concave end)."""
        return np.array([math.sin(self.pressure_angle), -math.cos(self.pressure_angle)])

    @property
    def line_normal(self) -> np.ndarray:
        """Unit normal of the common tangent, outward from the tooth material."""
        return np.array([math.cos(self.pressure_angle), math.sin(self.pressure_angle)])

    @property
    def pitch_height(self) -> float:
        """Height of the FS pitch line above the neutral layer, h - h_a + d_s (mm)."""
        return self.whole_depth - self.addendum + self.root_distance

    @property
    def tip_height(self) -> float:
        """Height of the tooth tip above the neutral layer, h + d_s (mm)."""
        return self.whole_depth + self.root_distance

    @property
    def convex_center(self) -> tuple[float, float]:
        """Centre of the convex arc, (-l_a, h - h_a + d_s - X_a) (mm)."""
        return (-self.convex_offset, self.pitch_height - self.convex_shift)

    @property
    def concave_center(self) -> tuple[float, float]:
        """Centre of the concave arc (mm): given, or derived from the tangent length."""
        if self.concave_offset is not None and self.concave_shift is not None:
            return (math.pi * self.module / 2 + self.concave_offset,
                    self.pitch_height + self.concave_shift)
        centre = (np.asarray(self.convex_center)
                  + (self.convex_radius + self.concave_radius) * self.line_normal
                  + self.tangent_length * self.line_direction)
        return (float(centre[0]), float(centre[1]))

    @property
    def derived_concave_offset(self) -> float:
        """l_f = x_of - pi*m/2 of the (given or derived) concave centre (mm)."""
        return self.concave_center[0] - math.pi * self.module / 2

    @property
    def derived_concave_shift(self) -> float:
        """X_f = y_of - (h - h_a + d_s) of the (given or derived) concave centre (mm)."""
        return self.concave_center[1] - self.pitch_height

    @property
    def derived_tangent_length(self) -> float:
        """Length of the common tangent between the two arcs (mm)."""
        gap = np.subtract(self.concave_center, self.convex_center)
        return float(gap @ self.line_direction)


@dataclass(frozen=True)
class WaveGeneratorParams:
    """Wave generator: the shape of the deformed FS neutral layer.

    ``law="ellipse"``: the neutral layer is an ellipse with semi-major axis r_m + w0 and the
    semi-minor axis that keeps its perimeter 2*pi*r_m (inextensible). ``law="cosine"``: radial
    displacement w0*cos(2*phi1), which stretches the neutral layer slightly.
    """

    KEY_OWNER: ClassVar[str] = "wave_generator"

    deformation_coefficient: float = default("wave_generator.deformation_coefficient")
    law: WaveGeneratorLaw = default("wave_generator.law")

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class GearParams:
    """A strain wave gear: FS tooth, tooth counts and wave generator (CS fixed, FS output).

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> REFERENCE_GEAR.reduction_ratio, round(REFERENCE_GEAR.neutral_radius, 4)
    (80.0, 24.69)
    """

    KEY_OWNER: ClassVar[str] = "gear"

    tooth: DCAParams
    flexspline_teeth: int
    circular_spline_teeth: int
    wave_generator: WaveGeneratorParams = field(default_factory=WaveGeneratorParams)

    def __post_init__(self) -> None:
        check_fields(self)
        z1, z2 = self.flexspline_teeth, self.circular_spline_teeth
        z1_key = key_name(self, "flexspline_teeth")
        if z2 <= z1:
            raise refuse(self, "circular_spline_teeth",
                         f"must exceed {z1_key} = {z1} (CS fixed, FS output: the CS has more "
                         "teeth)")
        if (z2 - z1) % 2:
            raise refuse(self, "circular_spline_teeth",
                         f"z2 - z1 = {z2 - z1} must be a positive even number for a two-lobe "
                         "wave generator")
        if self.neutral_radius <= 0:
            raise refuse(self, "flexspline_teeth",
                         f"the neutral-layer radius m*z1/2 - (h - h_a + d_s) = "
                         f"{self.neutral_radius:.6g} mm must be > 0")
        if self.radial_deformation >= MAX_DEFORMATION_SHARE * self.neutral_radius:
            raise refuse(self.wave_generator, "deformation_coefficient",
                         f"gives w0 = {self.radial_deformation:.6g} mm; it must stay below "
                         f"{MAX_DEFORMATION_SHARE:.0%} of the neutral radius "
                         f"({self.neutral_radius:.6g} mm)")
        t = self.tooth
        sin_f = (t.concave_center[1] - t.root_distance) / t.concave_radius
        root_half_width = t.concave_center[0] - t.concave_radius * math.sqrt(1 - sin_f**2)
        root_radius = self.neutral_radius + t.root_distance
        if math.atan2(root_half_width, root_radius) >= math.pi / z1:
            raise refuse(self, "flexspline_teeth",
                         f"the teeth overlap their neighbours at the root: half width "
                         f"{root_half_width:.6g} mm at the root radius {root_radius:.6g} mm "
                         "exceeds half the tooth pitch")

    @property
    def module(self) -> float:
        return self.tooth.module

    @property
    def neutral_radius(self) -> float:
        """r_m = m*z1/2 - (h - h_a + d_s) (mm): the FS pitch line meets the CS pitch circle at
        the major axis (errata 4)."""
        return self.module * self.flexspline_teeth / 2 - self.tooth.pitch_height

    @property
    def radial_deformation(self) -> float:
        """w0 = kappa*m*(z2 - z1)/2 (mm)."""
        return (self.wave_generator.deformation_coefficient * self.module
                * (self.circular_spline_teeth - self.flexspline_teeth) / 2)

    @property
    def reduction_ratio(self) -> float:
        """z1/(z2 - z1): WG turns per FS turn with the CS fixed."""
        return self.flexspline_teeth / (self.circular_spline_teeth - self.flexspline_teeth)

    @property
    def teeth_ratio(self) -> float:
        """z1/z2."""
        return self.flexspline_teeth / self.circular_spline_teeth


@dataclass(frozen=True)
class SolverParams:
    """Sampling of the conjugate solver.

    Attributes
    ----------
    profile_samples : int
        Number of sampled arc lengths s over the whole right flank (split over the three
        segments by length, at least ``min_segment_samples`` each).
    min_segment_samples : int
        Fewest samples of one segment (the common tangent is short).
    angle_grid_points : int
        Grid points over the solver parameter in [-90, 90] deg used to bracket the roots
        (1441: every 0.125 deg; the reference gear's closest two roots are 6 deg apart).
    """

    KEY_OWNER: ClassVar[str] = "solver"

    profile_samples: int = default("solver.profile_samples")
    min_segment_samples: int = default("solver.min_segment_samples")
    angle_grid_points: int = default("solver.angle_grid_points")

    def __post_init__(self) -> None:
        check_fields(self)
        if 3 * self.min_segment_samples > self.profile_samples:
            raise refuse(self, "profile_samples",
                         f"must be at least 3 * {key_name(self, 'min_segment_samples')}")
        if self.profile_samples * self.angle_grid_points > SOLVER_GRID_LIMIT:
            raise refuse(self, "profile_samples",
                         f"times {key_name(self, 'angle_grid_points')} = "
                         f"{self.angle_grid_points} must not exceed {SOLVER_GRID_LIMIT:,} (the "
                         "solver holds that grid in memory at once)")
