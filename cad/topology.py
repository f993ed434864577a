"""The topology every solid the project writes must have (issue 17).

BRepCheck passes a solid with a zero-thickness void, or a face whose wire crosses itself, and
its volume can still come out right; a STEP reader, a boolean or a mesher then trips on it.
So each written solid is also held to these rules, about the gear axis (+Z):

* exactly one shell (no void shells);
* no face smaller than :data:`MIN_FACE_AREA` (no slivers, no zero-area faces);
* one planar end face at each end (the lowest and the highest z), with the expected number of
  wires: the outside and one per hole (2 for a ring: teeth and bore);
* no end-face wire crossing itself (BRepCheck_Wire's self-intersection test, which
  BRepCheck_Analyzer leaves out: the wire of issue 17's ring crossed itself where two rigid
  teeth met, and the STEP reader's repair split its end faces into a disc and a void).
"""

from __future__ import annotations

from dataclasses import dataclass

from OCP.BRepAdaptor import BRepAdaptor_Surface
from OCP.BRepCheck import BRepCheck_Status, BRepCheck_Wire
from OCP.BRepGProp import BRepGProp
from OCP.GeomAbs import GeomAbs_SurfaceType
from OCP.GProp import GProp_GProps
from OCP.TopAbs import TopAbs_FACE, TopAbs_SHELL, TopAbs_WIRE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Edge

__all__ = ["MIN_FACE_AREA", "SolidTopology", "solid_topology", "topology_problems",
           "sub_shapes"]

#: Smallest face area (mm^2) a written solid may have.
MIN_FACE_AREA = 1e-6


@dataclass(frozen=True)
class SolidTopology:
    """What :func:`solid_topology` found in one solid.

    Attributes
    ----------
    shells, faces : int
    smallest_face_area : float
        mm^2.
    end_face_wires : tuple of two tuples of int
        The wire count of every planar face lying in the lowest (first) and in the highest
        (second) plane z = const of the solid.
    self_intersecting_wires : int
        End-face wires that cross themselves.
    """

    shells: int
    faces: int
    smallest_face_area: float
    end_face_wires: tuple[tuple[int, ...], tuple[int, ...]]
    self_intersecting_wires: int


def sub_shapes(shape, kind) -> list:
    """The sub-shapes of ``shape`` of the kind ``kind`` (a TopAbs_ShapeEnum), in order."""
    explorer, found = TopExp_Explorer(shape, kind), []
    while explorer.More():
        found.append(explorer.Current())
        explorer.Next()
    return found


def solid_topology(shape, plane_tolerance: float = 1e-7) -> SolidTopology:
    """Count the shells, faces and end-face wires of ``shape`` (a build123d shape or a
    TopoDS_Shape), find its smallest face and any self-intersecting end-face wire.

    End faces are the planar faces normal to +Z in the lowest and in the highest such plane
    (to ``plane_tolerance`` mm). Face areas come from the shape's triangulation where it has
    one (a part meshed for its STL file: within the chordal tolerance, exact for a planar
    face), else from OCCT's exact surface integration (0.3 ms a face).

    Examples
    --------
    >>> from build123d import Box
    >>> solid_topology(Box(2, 3, 4)).end_face_wires
    ((1,), (1,))
    """
    shape = getattr(shape, "wrapped", shape)
    smallest = float("inf")
    levels: list[tuple[float, object, int]] = []      # (z, face, wires) of Z-normal planes
    faces = sub_shapes(shape, TopAbs_FACE)
    for item in faces:
        face = TopoDS.Face(item)
        props = GProp_GProps()
        BRepGProp.SurfaceProperties_s(face, props, False, True)
        smallest = min(smallest, props.Mass())
        surface = BRepAdaptor_Surface(face)
        if surface.GetType() != GeomAbs_SurfaceType.GeomAbs_Plane:
            continue
        plane = surface.Plane()
        if abs(abs(plane.Axis().Direction().Z()) - 1.0) <= 1e-12:
            levels.append((plane.Location().Z(), face, len(sub_shapes(face, TopAbs_WIRE))))
    ends: tuple[list[int], list[int]] = ([], [])
    crossing = 0
    if levels:
        low, high = min(z for z, _, _ in levels), max(z for z, _, _ in levels)
        for z, face, wires in levels:
            for end, level in enumerate((low, high)):
                if abs(z - level) > plane_tolerance:
                    continue
                ends[end].append(wires)
                for wire in sub_shapes(face, TopAbs_WIRE):
                    status = BRepCheck_Wire(TopoDS.Wire(wire)).SelfIntersect(
                        face, TopoDS_Edge(), TopoDS_Edge(), False)
                    crossing += status == BRepCheck_Status.BRepCheck_SelfIntersectingWire
    return SolidTopology(shells=len(sub_shapes(shape, TopAbs_SHELL)), faces=len(faces),
                         smallest_face_area=smallest,
                         end_face_wires=(tuple(ends[0]), tuple(ends[1])),
                         self_intersecting_wires=crossing)


def topology_problems(topology: SolidTopology, end_wires: int | tuple[int, int] | None,
                      min_face_area: float = MIN_FACE_AREA) -> list[str]:
    """What breaks the rules of this module, one sentence each (empty: the solid passes).

    ``end_wires``: the wires the lowest and the highest end face must have (one number for
    both ends), e.g. 2 for a ring; None: one face at each end, both with the same number of
    wires (an extruded region whose holes are not known beforehand).

    Examples
    --------
    >>> from build123d import Box
    >>> for problem in topology_problems(solid_topology(Box(2, 3, 4)), 2):
    ...     print(problem)
    the lowest end: planar faces with [1] wires, not one face with 2
    the highest end: planar faces with [1] wires, not one face with 2
    """
    problems = []
    if topology.shells != 1:
        problems.append(f"{topology.shells} shells, not 1")
    if topology.smallest_face_area < min_face_area:
        problems.append(f"a face of {topology.smallest_face_area:.3g} mm^2, below "
                        f"{min_face_area:g} mm^2")
    if end_wires is None:
        low, high = topology.end_face_wires
        if len(low) != 1 or low != high:
            problems.append(f"end faces with {list(low)} and {list(high)} wires, not one face "
                            "at each end with the same wires")
    else:
        expected = (end_wires, end_wires) if isinstance(end_wires, int) else tuple(end_wires)
        for name, found, wires in zip(("lowest", "highest"), topology.end_face_wires, expected):
            if found != (wires,):
                problems.append(f"the {name} end: planar faces with {list(found)} wires, not "
                                f"one face with {wires}")
    if topology.self_intersecting_wires:
        problems.append(f"{topology.self_intersecting_wires} self-intersecting wires")
    return problems
