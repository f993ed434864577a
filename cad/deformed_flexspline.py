"""The flexspline tooth ring deformed by the wave generator, as one clean solid.

Every tooth is the built tooth (the 8 exact segments of
:func:`strainwave.cad.outline.flexspline_outline`) moved rigidly by the placement the solver
and the interference check use (:func:`strainwave.cad.placement.tooth_frames`).
Two neighbouring rigid placements no longer meet exactly: the root arc of tooth j ends up to
0.7 um (reference gear) short of the concave flank arc of tooth j + 1, or runs across it.
A gap is closed by a line, as the rigid teeth leave it; where the arcs cross, a joining line
would make a tiny loop, a self-intersecting section wire (issue 17: a STEP reader repairs
such a face by splitting it, and the ring came back as a filled disc with a zero-thickness
void), so both arcs end at their crossing instead. A gap under 10 nm is closed at the
crossing of the two circles too: its line would give a side face of almost no area. The
section stays one simple closed loop of exact arcs and lines. The deformed bore is
a periodic B-spline through the bore's material points carried by the same deformation; the
face (toothed wire outside, bore wire inside) is extruded once, so the solid has one shell
and two annular end faces.

WG angles a whole number of circular-spline pitches apart (k 360/z2 deg) give the same
deformed ring, turned by the difference (each FS tooth takes the place of another:
:func:`repeats_by_turning` checks it for a model), which lets a document show the mesh at many
angles with one solid.
"""

from __future__ import annotations

import math

import numpy as np
from build123d import Edge, Solid, Vector, Wire

from strainwave.profiles import DeformationModel, DesignError
from strainwave.profiles.planar import rotate

from .placement import ring_points, tooth_frames
from .outline import Arc, Line, Segment, flexspline_outline
from .solids import planar_face, segments_wire

__all__ = ["placed_teeth", "deformed_flexspline_segments", "deformed_flexspline_solid",
           "repeats_by_turning"]

#: Largest distance between the rigid placements of two neighbouring teeth, in modules; a
#: larger one means the placement is broken (a tooth pitch is pi modules). The approximate
#: model's tangential displacement does not close at the minor axis: its two lobes leave 0.04
#: modules between the teeth there for the reference gear (12.7 um), 0.072 for a designed
#: m = 0.79 mm, z1 = 98 gear (56.7 um, past the former fixed 50 um limit).
_MAX_JOINT_GAP_MODULES = 0.25
#: Shortest joining line (mm): a shorter gap is closed at the crossing of the two circles
#: (the area moves by about the gap squared, far below 1e-9 of the section).
_MIN_JOINT_LINE = 1e-5


def _moved(segment: Segment, turn: float, shift: np.ndarray) -> Segment:
    """The segment turned counter-clockwise by ``turn`` (rad) about the origin, then shifted."""
    def move(point: np.ndarray) -> np.ndarray:
        return rotate(point, turn) + shift

    if isinstance(segment, Arc):
        return Arc(move(segment.center), segment.radius, move(segment.start), move(segment.end),
                   segment.ccw)
    return Line(move(segment.start), move(segment.end))


def _on_arc(arc: Arc, point: np.ndarray) -> bool:
    """Whether ``point`` (on the arc's circle) lies between the arc's ends."""
    start = math.atan2(*(arc.start - arc.center)[::-1])
    angle = math.atan2(*(point - arc.center)[::-1])
    sense = 1.0 if arc.ccw else -1.0
    # The turn from the start to the point in the arc's own sense, in [0, 2 pi).
    return (sense * (angle - start)) % (2 * math.pi) <= abs(arc.sweep)


def _joined(root: Arc, flank: Arc) -> tuple[Segment, ...]:
    """The root arc of one tooth and the first flank arc of the next, joined: ending at the
    crossing of their circles where they cross (or nearly meet), else with a line between."""
    gap = float(np.hypot(*(flank.start - root.end)))
    point = _circle_crossing(root, flank, 0.5 * (root.end + flank.start))
    if gap >= _MIN_JOINT_LINE and not (_on_arc(root, point) and _on_arc(flank, point)):
        return root, Line(root.end, flank.start), flank
    return (Arc(root.center, root.radius, root.start, point, root.ccw),
            Arc(flank.center, flank.radius, point, flank.end, flank.ccw))


def _circle_crossing(first: Arc, second: Arc, near: np.ndarray) -> np.ndarray:
    """The crossing point of the two arcs' circles nearest to ``near`` (mm)."""
    offset = second.center - first.center
    distance = float(np.hypot(*offset))
    along = (distance**2 + first.radius**2 - second.radius**2) / (2 * distance)
    height_sq = first.radius**2 - along**2
    if distance == 0.0 or height_sq < 0.0:
        raise DesignError("the deformed FS section: the root arc and the flank arc of two "
                          "neighbouring teeth do not cross")
    unit = offset / distance
    foot = first.center + along * unit
    normal = np.array([-unit[1], unit[0]]) * math.sqrt(height_sq)
    candidates = (foot + normal, foot - normal)
    return min(candidates, key=lambda p: float(np.hypot(*(p - near))))


def placed_teeth(model: DeformationModel, theta: float) -> list[list[Segment]]:
    """The z1 built teeth (8 exact segments each, right flank root to tip first) each moved
    rigidly to its place at WG angle ``theta`` (rad), CS frame; neighbours not joined."""
    gear = model.gear
    tooth = flexspline_outline(gear).segments[:8]
    lift = np.array([0.0, gear.neutral_radius])
    # Where each tooth frame goes: its origin and the direction of its +x axis.
    origin, axis = tooth_frames(model, theta, np.arange(gear.flexspline_teeth)).axes()
    teeth = []
    for j in range(gear.flexspline_teeth):
        turn = math.atan2(axis[j, 1], axis[j, 0])
        # Tooth 0 of the ring stands on its neutral point (0, r_m): into its frame first.
        shift = origin[j] - rotate(lift, turn)
        teeth.append([_moved(segment, turn, shift) for segment in tooth])
    return teeth


def deformed_flexspline_segments(model: DeformationModel, theta: float) -> tuple[Segment, ...]:
    """The section of the FS tooth ring deformed at WG angle ``theta`` (rad), CS frame.

    One closed counter-clockwise loop, 8 exact segments per tooth and a line where two
    neighbouring teeth leave a gap of 10 nm or more; where the root arc of one tooth and the
    first flank arc of the next cross (or nearly meet), both end at the crossing.

    Raises
    ------
    DesignError
        When two neighbouring teeth are placed more than 0.25 modules apart (a broken placement)
        or their arcs do not cross.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR, deformation_model
    >>> loop = deformed_flexspline_segments(deformation_model(REFERENCE_GEAR, "exact"), 0.3)
    >>> len(loop) >= 1280, all(np.array_equal(a.end, b.start) for a, b in zip(loop, loop[1:]))
    (True, True)
    """
    z1 = model.gear.flexspline_teeth
    largest_gap = _MAX_JOINT_GAP_MODULES * model.gear.module
    teeth = placed_teeth(model, theta)
    joints = []
    for j in range(z1):
        root, flank = teeth[j][-1], teeth[(j + 1) % z1][0]
        gap = float(np.hypot(*(flank.start - root.end)))
        if gap > largest_gap or not (isinstance(root, Arc) and isinstance(flank, Arc)):
            raise DesignError(f"the deformed FS section: teeth {j} and {(j + 1) % z1} are "
                              f"placed {gap * 1e3:.3f} um apart, more than "
                              f"{_MAX_JOINT_GAP_MODULES:g} modules ({largest_gap * 1e3:g} um)")
        joints.append(_joined(root, flank))
    loop: list[Segment] = []
    for j in range(z1):
        # Tooth j without its root arc, whose joint (root arc, line?, next flank arc) ends
        # with the next tooth's first arc; tooth j's first arc comes from the joint before.
        loop.append(joints[j - 1][-1])
        loop.extend(teeth[j][1:-1])
        loop.extend(joints[j][:-1])
    return tuple(loop)


def deformed_flexspline_solid(model: DeformationModel, theta: float, bore_radius: float,
                              face_width: float) -> Solid:
    """The FS tooth ring deformed at WG angle ``theta`` (rad), from z = 0 to ``face_width``
    (mm): one shell, annular end faces (the toothed wire and the deformed bore)."""
    gear = model.gear
    outer = segments_wire(deformed_flexspline_segments(model, theta))
    n = 4 * gear.flexspline_teeth
    bore = ring_points(model, theta, 2 * math.pi * np.arange(n) / n,
                       np.array([0.0, bore_radius - gear.neutral_radius]))
    inner = Wire([Edge.make_spline([Vector(x, y, 0.0) for x, y in bore], periodic=True)])
    return Solid.extrude(planar_face(outer, [inner]), Vector(0.0, 0.0, face_width))


def repeats_by_turning(model: DeformationModel, base: float, angles: np.ndarray,
                       tolerance: float = 1e-9) -> np.ndarray:
    """For each WG angle of ``angles`` (rad), whether the deformed FS there is the one at WG
    angle ``base`` turned by the difference, to ``tolerance`` mm (the placed origin and one
    more point of every tooth, compared as point sets). True at whole CS pitches from
    ``base``, base + k 2 pi / z2, for a placement that depends only on each tooth's angle
    from the WG axis.

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR, deformation_model
    >>> model = deformation_model(REFERENCE_GEAR, "exact")
    >>> pitch = 2 * math.pi / REFERENCE_GEAR.circular_spline_teeth
    >>> repeats_by_turning(model, 0.3, 0.3 + np.array([6 * pitch, 6.5 * pitch])).tolist()
    [True, False]
    """
    z1 = model.gear.flexspline_teeth
    teeth = 2 * math.pi * np.arange(z1) / z1
    probe = np.array([[0.0, 0.0], [0.3, 0.2]])

    def placed(theta: float) -> np.ndarray:
        return np.vstack([ring_points(model, theta, teeth, p) for p in probe])

    reference = placed(float(base))
    result = []
    for theta in np.asarray(angles, dtype=float):
        turned = rotate(reference, float(theta) - float(base))
        here = placed(float(theta))
        gap = np.hypot(*(here[:, None, :] - turned[None, :, :]).transpose(2, 0, 1)).min(axis=1)
        result.append(bool(gap.max() <= tolerance))
    return np.array(result, dtype=bool)
