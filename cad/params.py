"""Validated, frozen part dimensions and export tolerances (mm and radians; no CAD import).

The solids need more than the tooth: how wide, how thick, what shape. These dataclasses hold
what the design file gives; a field left ``None`` takes a default proportioned to the gear
(the pitch diameter d = m z1 and the tooth's root distance d_s), resolved by
:meth:`FlexsplineParams.resolve` and :meth:`CircularSplineParams.resolve` into plain numbers.
Each key's rule (``follows``), range and note are in :data:`strainwave.profiles.keys.KEYS`
(and in the file that ``strainwave init`` writes). The defaults are common-practice starting
points, not a strength design; why these:

* ``flexspline.face_width`` 0.16 d: the tooth face width b is usually 0.15-0.2 d;
* ``flexspline.wall_thickness`` 2 d_s (root circle to bore): puts the neutral layer, d_s
  below the root, in the middle of the rim; the diaphragm (cup bottom or hat web) as thick;
* the cup's hub and the hat's flange scale with d; ``flexspline.flange_diameter`` is taken
  from the FS root diameter so that the flange rim stays outside the body;
* ``circular_spline.root_radius``: the FS tip at the major axis is at FS tip radius + w0;
  0.25 m beyond it is the ISO 53 bottom clearance;
* ``circular_spline.tip_radius``: the end of the fitted flank (the CTP's end), because the
  conjugate flank is not extended past the CTP, where it would no longer be conjugate;
* ``circular_spline.outer_diameter``: a rim of 0.15 d around the tooth spaces; the bolt
  circle in the middle of the rim, holes 0.3 x the rim width.

Axial layout of the flexspline (z along the gear axis, mm): the toothed ring spans
0 <= z <= face_width from the open end; the cup or hat body continues to z = cup_length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from strainwave.profiles import DCAProfile, GearParams
from strainwave.profiles.keys import (FLEXSPLINE_SHAPES, MIN_RIM, ROOT_CLEARANCE_MODULES,
                                      FlexsplineShape, Principle, check_fields, default,
                                      key_name, refuse)

__all__ = [
    "FlexsplineShape", "FLEXSPLINE_SHAPES", "FlexsplineParams", "FlexsplineDimensions",
    "CircularSplineParams", "CircularSplineDimensions", "CheckParams", "ExportParams",
    "VerifyParams", "flexspline_tip_radius", "flexspline_root_radius", "MIN_RIM",
    "ROOT_CLEARANCE_MODULES",
]


def flexspline_tip_radius(gear: GearParams) -> float:
    """Radius of the FS tip circle (mm): the circle through the tip corners A.

    The tooth is placed rigidly on the ring (tooth frame point (x, y) -> rotation of
    (x, r_m + y)), so the corner A = (x_A, h + d_s) lies at hypot(x_A, r_m + h + d_s); the tip
    is closed by the arc of that circle, which bulges (hypot - (r_m + h + d_s)) above the flat
    tip of the tooth frame (0.24 um for the reference gear).
    """
    corner = DCAProfile(gear.tooth).point(0.0)
    return math.hypot(corner[0], gear.neutral_radius + corner[1])


def flexspline_root_radius(gear: GearParams) -> float:
    """Radius of the FS root circle (mm): the circle through the root ends D of the flanks,
    hypot(x_D, r_m + d_s) (1.94 um above r_m + d_s for the reference gear)."""
    profile = DCAProfile(gear.tooth)
    root = profile.point(profile.length)
    return math.hypot(root[0], gear.neutral_radius + root[1])


@dataclass(frozen=True)
class FlexsplineDimensions:
    """The flexspline's part dimensions, resolved to numbers (mm); see the module docstring."""

    shape: FlexsplineShape
    face_width: float
    wall_thickness: float
    cup_length: float
    diaphragm_thickness: float
    hub_diameter: float
    hub_bore_diameter: float
    hub_length: float
    flange_diameter: float
    flange_width: float
    flange_thickness: float
    tip_radius: float
    root_radius: float

    @property
    def bore_radius(self) -> float:
        """Radius of the bore under the teeth and of the cup's inside (mm)."""
        return self.root_radius - self.wall_thickness


@dataclass(frozen=True)
class FlexsplineParams:
    """Flexspline part dimensions as the design file gives them (``None``: the default).

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> dims = FlexsplineParams(face_width=8.0).resolve(REFERENCE_GEAR)
    >>> dims.shape, dims.face_width, round(dims.wall_thickness, 3)
    ('cup', 8.0, 0.83)
    """

    KEY_OWNER: ClassVar[str] = "flexspline"

    shape: FlexsplineShape = default("flexspline.shape")
    face_width: float | None = None
    wall_thickness: float | None = None
    cup_length: float | None = None
    diaphragm_thickness: float | None = None
    hub_diameter: float | None = None
    hub_bore_diameter: float | None = None
    hub_length: float | None = None
    flange_diameter: float | None = None
    flange_width: float | None = None
    flange_thickness: float | None = None

    def __post_init__(self) -> None:
        check_fields(self)

    def resolve(self, gear: GearParams) -> FlexsplineDimensions:
        """Fill in the defaults for ``gear`` and check that the part can be made.

        Raises
        ------
        ParameterError
            Naming the ``flexspline.*`` key whose value does not fit (e.g. a wall thicker than
            the root radius, a hub bore wider than the hub, a cup shorter than the teeth).
        """
        d = gear.module * gear.flexspline_teeth
        wall = self.wall_thickness if self.wall_thickness is not None \
            else 2 * gear.tooth.root_distance
        diaphragm = self.diaphragm_thickness if self.diaphragm_thickness is not None else wall
        root_radius = flexspline_root_radius(gear)

        def pick(name: str, default: float) -> float:
            value = getattr(self, name)
            return float(default if value is None else value)

        dims = FlexsplineDimensions(
            shape=self.shape, face_width=pick("face_width", 0.16 * d), wall_thickness=float(wall),
            cup_length=pick("cup_length", 0.8 * d), diaphragm_thickness=float(diaphragm),
            hub_diameter=pick("hub_diameter", 0.4 * d),
            hub_bore_diameter=pick("hub_bore_diameter", 0.2 * d),
            hub_length=pick("hub_length", 0.1 * d + diaphragm),
            flange_diameter=pick("flange_diameter", 2 * root_radius + 0.4 * d),
            flange_width=pick("flange_width", 0.1 * d),
            flange_thickness=pick("flange_thickness", 0.1 * d + diaphragm),
            tip_radius=flexspline_tip_radius(gear), root_radius=root_radius)
        self._check(dims)
        return dims

    @staticmethod
    def _check(dims: FlexsplineDimensions) -> None:
        def bad(field: str, requirement: str) -> Exception:
            return refuse(FlexsplineParams, field, requirement, getattr(dims, field))

        if dims.bore_radius <= 0:
            raise bad("wall_thickness", f"must be below the FS root radius "
                                        f"{dims.root_radius:.6g} mm")
        if dims.shape == "ring":
            return
        body = dims.cup_length - dims.face_width
        between = (f"must lie between diaphragm_thickness = {dims.diaphragm_thickness:.6g} mm "
                   f"and cup_length - face_width = {body:.6g} mm")
        if dims.cup_length <= dims.face_width + dims.diaphragm_thickness:
            raise bad("cup_length", f"must exceed face_width + diaphragm_thickness = "
                                    f"{dims.face_width + dims.diaphragm_thickness:.6g} mm (teeth, "
                                    "then the bottom)")
        if dims.shape == "cup":
            if dims.hub_diameter >= 2 * dims.bore_radius:
                raise bad("hub_diameter", f"must be below the cup's inner diameter "
                                          f"{2 * dims.bore_radius:.6g} mm")
            if dims.hub_bore_diameter >= dims.hub_diameter:
                raise bad("hub_bore_diameter",
                          f"must be below {key_name(FlexsplineParams, 'hub_diameter')} = "
                          f"{dims.hub_diameter:.6g} mm")
            if not dims.diaphragm_thickness < dims.hub_length < body:
                raise bad("hub_length", between)
        else:
            outside = dims.root_radius
            if dims.flange_diameter / 2 - dims.flange_width <= outside:
                raise bad("flange_diameter", f"minus 2 x flange_width must exceed the FS root "
                                             f"diameter {2 * outside:.6g} mm (the flange rim "
                                             "sits outside the body)")
            if not dims.diaphragm_thickness < dims.flange_thickness < body:
                raise bad("flange_thickness", between)


@dataclass(frozen=True)
class CircularSplineDimensions:
    """The circular spline's part dimensions, resolved to numbers (mm).

    ``tip_radius`` stays ``None`` when the design leaves it to the solved flank (the end of
    the fitted convex arc); :func:`strainwave.cad.outline.circular_spline_outline` fills it in
    and checks both radii against the flank.
    """

    face_width: float
    outer_diameter: float
    root_radius: float
    tip_radius: float | None
    bolt_holes: int
    bolt_circle_diameter: float
    bolt_hole_diameter: float


@dataclass(frozen=True)
class CircularSplineParams:
    """Circular spline part dimensions as the design file gives them (``None``: default).

    Bolt holes are axial through-holes on the bolt circle, the first half a hole pitch
    counter-clockwise from +Y.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> fs = FlexsplineParams().resolve(REFERENCE_GEAR)
    >>> dims = CircularSplineParams(bolt_holes=12).resolve(REFERENCE_GEAR, fs)
    >>> round(dims.root_radius, 6), round(dims.outer_diameter, 6), dims.bolt_holes
    (25.987119, 67.214239, 12)
    """

    KEY_OWNER: ClassVar[str] = "circular_spline"

    face_width: float | None = None
    outer_diameter: float | None = None
    root_radius: float | None = None
    tip_radius: float | None = None
    bolt_holes: int = default("circular_spline.bolt_holes")
    bolt_circle_diameter: float | None = None
    bolt_hole_diameter: float | None = None
    #: Normal offset of the synthesised flank (mm): > 0 into the CS material (thinner CS
    #: teeth, more backlash), < 0 into the tooth space (thicker teeth), to test margins.
    flank_offset: float = default("circular_spline.flank_offset")

    def __post_init__(self) -> None:
        check_fields(self)

    def default_root_radius(self, gear: GearParams) -> float:
        """FS tip radius + w0 (the FS tip at the major axis) + 0.25 m (mm)."""
        return (flexspline_tip_radius(gear) + gear.radial_deformation
                + ROOT_CLEARANCE_MODULES * gear.module)

    def resolve(self, gear: GearParams,
                flexspline: FlexsplineDimensions) -> CircularSplineDimensions:
        """Fill in the defaults and check the rim and the bolt holes (the root and tip radii
        are checked against the solved flank when the outline is made).

        Raises
        ------
        ParameterError
            Naming the ``circular_spline.*`` key whose value does not fit.
        """
        d = gear.module * gear.flexspline_teeth
        root_r = self.root_radius if self.root_radius is not None \
            else self.default_root_radius(gear)
        outer = float(self.outer_diameter if self.outer_diameter is not None
                      else 2 * root_r + 0.3 * d)
        if outer / 2 <= root_r + MIN_RIM:
            given = self.outer_diameter is not None
            raise refuse(self, "outer_diameter" if given else "root_radius",
                         f"the outer diameter {outer:.6g} mm must exceed the CS root diameter "
                         f"{2 * root_r:.6f} mm by more than {2 * MIN_RIM:g} mm",
                         outer if given else root_r)
        rim = outer / 2 - root_r
        circle = float(self.bolt_circle_diameter if self.bolt_circle_diameter is not None
                       else outer / 2 + root_r)
        hole = float(self.bolt_hole_diameter if self.bolt_hole_diameter is not None
                     else 0.3 * rim)
        n = self.bolt_holes
        if n:
            if self.bolt_circle_diameter is not None:
                field, shown = "bolt_circle_diameter", circle
            elif self.bolt_hole_diameter is not None:
                field, shown = "bolt_hole_diameter", hole
            else:
                field, shown = "outer_diameter", outer
            if not (root_r + MIN_RIM < (circle - hole) / 2
                    and (circle + hole) / 2 < outer / 2 - MIN_RIM):
                raise refuse(self, field,
                             f"bolt holes of diameter {hole:.6g} mm on the bolt circle "
                             f"{circle:.6g} mm must lie between the CS root circle "
                             f"({2 * root_r:.6f} mm) and the outer diameter ({outer:.6g} mm) "
                             f"with {MIN_RIM:g} mm of material each side", shown)
            if circle * math.sin(math.pi / n) <= hole + MIN_RIM:
                raise refuse(self, "bolt_holes", f"{n} holes of diameter {hole:.6g} mm do not "
                                                 f"fit on the bolt circle {circle:.6g} mm")
        return CircularSplineDimensions(
            face_width=float(self.face_width if self.face_width is not None
                             else flexspline.face_width),
            outer_diameter=outer, root_radius=float(root_r),
            tip_radius=None if self.tip_radius is None else float(self.tip_radius),
            bolt_holes=n, bolt_circle_diameter=circle, bolt_hole_diameter=hole)


@dataclass(frozen=True)
class CheckParams:
    """Settings of the interference check.

    Attributes
    ----------
    angles : int
        WG angles sampled over one full WG turn.
    volume_angles : int
        WG angles of the 3D check on the part meshes, spread over the turn; the worst angle
        of the 2D sweep is always added.
    tolerance : float
        Overlap depth (mm) above which the check declares interference (default 0.5 um).
    principle : "exact" or "approximate"
        Deformation model that places the FS teeth.
    """

    KEY_OWNER: ClassVar[str] = "check"

    angles: int = default("check.angles")
    volume_angles: int = default("check.volume_angles")
    tolerance: float = default("check.tolerance")
    principle: Principle = default("check.principle")

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class ExportParams:
    """Tessellation of the STL files (mm, rad).

    Attributes
    ----------
    stl_tolerance : float
        Absolute chordal deviation between the B-rep and the STL facets (mm).
    stl_angular_tolerance : float
        Largest angle between adjacent facets along one curve (rad); on small arcs this, not
        the chordal tolerance, sets the facet count.
    """

    KEY_OWNER: ClassVar[str] = "export"

    stl_tolerance: float = default("export.stl_tolerance")
    stl_angular_tolerance: float = default("export.stl_angular_tolerance_deg")

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class VerifyParams:
    """How close part files on disk must be to their design (``strainwave verify``; mm).

    Attributes
    ----------
    radius_tolerance : float
        Tip and root radius of every tooth.
    face_width_tolerance : float
        Axial length of every tooth.
    flank_tolerance : float
        Normal deviation of every flank from the design's profile (the DCA profile, the
        conjugate CTP points); the built CS flank is a two-arc fit to those points, 0.1 um
        from them on the reference gear.
    """

    KEY_OWNER: ClassVar[str] = "verify"

    radius_tolerance: float = default("verify.radius_tolerance")
    face_width_tolerance: float = default("verify.face_width_tolerance")
    flank_tolerance: float = default("verify.flank_tolerance")

    def __post_init__(self) -> None:
        check_fields(self)
