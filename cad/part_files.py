"""Part files as they are on disk: STEP solids and STL meshes read back, and the plane
sections and axial probes that :mod:`strainwave.cad.file_geometry` measures.

Nothing here knows how a file was made: a STEP file from another CAD program, edited by hand
or left over from an older design is read the same way.

* **STEP** is read with OCCT's reader (``STEPControl_Reader``) and its usual shape healing,
  except the two self-intersection fixes: they would make a self-intersecting boundary look
  valid, and on the 1,300-edge boundary of a toothed face they cost seconds (they compare
  every edge with every other). The file's declared length unit is kept beside the solids
  (OCCT converts every length to mm on reading).
* **Sections** are cut by ``BRepAlgoAPI_Section`` with a plane z = const and chained into
  closed loops, each sampled on its own edges (lines and circles in closed form, any other
  curve through OCCT), so every point lies on the file's geometry: the distance from a point
  to the loop is exact up to the chord sagitta, 0.006 um for 5 um steps on a 0.5 mm arc.
* **Axial probes** intersect the solid with lines parallel to the axis
  (``IntCurvesFace_ShapeIntersector``): where the solid's material starts and ends in z.
* **STL** is read with trimesh (vertices merged, the file's float32 coordinates in float64).
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepAlgoAPI import BRepAlgoAPI_Section
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.collections import (DataMap_TCollection_AsciiString_TCollection_AsciiString,
                             IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher,
                             Sequence_TCollection_AsciiString)
from OCP.GCPnts import GCPnts_AbscissaPoint
from OCP.GeomAbs import GeomAbs_CurveType
from OCP.GProp import GProp_GProps
from OCP.gp import gp_Dir, gp_Lin, gp_Pln, gp_Pnt
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.IntCurvesFace import IntCurvesFace_ShapeIntersector
from OCP.Message import Message
from OCP.Standard import Standard_Failure
from OCP.StepBasic import StepBasic_ProductDefinition
from OCP.STEPControl import STEPControl_Reader
from OCP.TCollection import TCollection_AsciiString
from OCP.TopAbs import TopAbs_EDGE, TopAbs_SOLID
from OCP.TopExp import TopExp
from OCP.TopoDS import TopoDS
from scipy.spatial import cKDTree

from strainwave.profiles.planar import counter_clockwise, inside_polygon

__all__ = ["PartFileError", "StepPart", "StepFile", "read_step", "SectionLoops", "SectionError",
           "section_loops", "axial_extents", "read_stl", "stl_section_points",
           "solid_volume"]

#: Sample spacing (mm) along section edges: a chord of 5 um sags 0.006 um on a 0.5 mm arc.
SECTION_STEP = 5e-3
#: Gap (mm) up to which two section edge ends are taken as the same vertex.
_JOIN = 1e-5


class PartFileError(ValueError):
    """A part file that cannot be read at all (not a STEP or STL file, truncated, empty)."""


class SectionError(RuntimeError):
    """A plane section that OCCT cannot cut, or whose edges do not close into loops."""


@dataclass(frozen=True)
class StepPart:
    """The solids of one STEP file.

    Attributes
    ----------
    path : Path
    solids : tuple of TopoDS_Shape
        Every solid in the file, in the file's order.
    valid : tuple of bool (None: not checked)
        OCCT's BRepCheck verdict per solid.
    volumes : tuple of float
        Volume of each solid (mm^3).
    length_units : tuple of str
        The length units the file declares (OCCT's names, e.g. ``"millimetre"``); the solids
        are in mm whatever they say.
    """

    path: Path
    solids: tuple
    valid: tuple[bool | None, ...]
    volumes: tuple[float, ...]
    length_units: tuple[str, ...]

    @property
    def in_mm(self) -> bool:
        """Whether the file declares its lengths in millimetres (and nothing else)."""
        return bool(self.length_units) and all(
            unit.lower() in ("millimetre", "millimeter", "mm") for unit in self.length_units)

    @property
    def main(self) -> int:
        """Index of the largest solid (the part, when a file holds more than one)."""
        return int(np.argmax(self.volumes))


@contextmanager
def _quiet_occt():
    """OCCT's reader prints parse errors and transfer notes on the console: hold its printers
    back while a file is read, so that the command's own one-line message is all there is."""
    messenger = Message.DefaultMessenger_s()
    printers = list(messenger.Printers())
    for printer in printers:
        messenger.RemovePrinter(printer)
    try:
        yield
    finally:
        for printer in printers:
            messenger.AddPrinter(printer)


def solid_volume(shape) -> float:
    """Volume of a solid (mm^3), OCCT's ``BRepGProp`` integration."""
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


def _sub_shapes(shape, kind) -> list:
    """The distinct sub-shapes of one kind, in the order OCCT's map meets them."""
    found = IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher()
    TopExp.MapShapes_s(shape, kind, found)
    return [found.FindKey(i) for i in range(1, found.Extent() + 1)]


class StepFile:
    """A STEP file parsed by OCCT, not yet translated into shapes (that is the slow part):
    opening one says whether it can be read at all.

    Raises
    ------
    PartFileError
        When the file is missing, empty, not STEP or truncated.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise PartFileError(f"{self.path.name}: no such file")
        self._reader = STEPControl_Reader()
        with _quiet_occt():
            status = self._reader.ReadFile(str(self.path))
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise PartFileError(f"{self.path.name}: not a readable STEP file (OCCT's parser "
                                f"stops: {_truncation_hint(self.path)})")
        fixes = DataMap_TCollection_AsciiString_TCollection_AsciiString()
        for key in ("FixShape.FixSelfIntersectionMode", "FixShape.FixIntersectingWiresMode"):
            fixes.Bind(TCollection_AsciiString(key), TCollection_AsciiString("0"))
        self._reader.SetShapeFixParameters(fixes)

    @property
    def products(self) -> tuple[str, ...]:
        """The names of the file's top-level products ("" for a root that is none)."""
        names = []
        for i in range(1, self._reader.NbRootsForTransfer() + 1):
            root = self._reader.RootForTransfer(i)
            names.append(root.Formation().OfProduct().Name().ToCString()
                         if isinstance(root, StepBasic_ProductDefinition) else "")
        return tuple(names)

    def part(self, product: str | None = None, validate: bool = True) -> StepPart:
        """The solids of the whole file, or of the top-level product named ``product`` only
        (an assembly's other products can be large); ``validate``: run BRepCheck on each
        (else ``valid`` holds None: not checked).

        Raises
        ------
        PartFileError
            When OCCT cannot translate the file's shapes, or it has none (or no such
            product).
        """
        reader, name = self._reader, self.path.name
        with _quiet_occt():
            try:
                reader.ClearShapes()
                if product is None:
                    reader.TransferRoots()
                elif product in self.products:
                    reader.TransferRoot(self.products.index(product) + 1)
                else:
                    raise PartFileError(f"{name}: no product named {product!r}")
                shape = reader.OneShape()
            except Standard_Failure as err:
                raise PartFileError(f"{name}: OCCT cannot translate its shapes: {err}") \
                    from None
        if shape.IsNull():
            raise PartFileError(f"{name}: a STEP file without any shape")
        names = Sequence_TCollection_AsciiString()
        reader.FileUnits(names, Sequence_TCollection_AsciiString(),
                         Sequence_TCollection_AsciiString())
        units = tuple(sorted({names.Value(i).ToCString() for i in range(1, names.Length() + 1)}))
        solids = tuple(_sub_shapes(shape, TopAbs_SOLID))
        return StepPart(path=self.path, solids=solids,
                        valid=tuple(bool(BRepCheck_Analyzer(s).IsValid()) if validate else None
                                    for s in solids),
                        volumes=tuple(solid_volume(s) for s in solids), length_units=units)


def read_step(path: str | Path) -> StepPart:
    """Every solid of a STEP file, its validity, volume and declared length unit.

    Raises
    ------
    PartFileError
        When the file is missing, empty, not STEP, truncated, or holds no shape at all.
    """
    return StepFile(path).part()


def _truncation_hint(path: Path) -> str:
    size = path.stat().st_size
    if size == 0:
        return "the file is empty"
    with path.open("rb") as handle:
        handle.seek(max(0, size - 4096))
        tail = handle.read()
    if b"END-ISO-10303-21" not in tail:
        return f"{size} bytes and no END-ISO-10303-21 line at the end: cut short?"
    return f"{size} bytes, a syntax error"


@dataclass(frozen=True)
class SectionLoops:
    """A plane section z = const: closed loops of points on the file's edges (mm).

    ``loops[i]`` is (n, 2), counter-clockwise, the first point not repeated at the end;
    ``holes[i]`` says whether loop i lies inside another loop (then the material is outside
    it, else inside). ``edge_types``: how many section edges of each OCCT curve type.
    """

    z: float
    loops: tuple[np.ndarray, ...]
    holes: tuple[bool, ...]
    edge_types: dict[str, int]

    def toothed(self) -> int:
        """Index of the loop whose radius varies most (the tooth ring of a gear section)."""
        spread = [np.ptp(np.hypot(loop[:, 0], loop[:, 1])) for loop in self.loops]
        return int(np.argmax(spread))


def _sample_edge(edge, step: float) -> tuple[np.ndarray, str]:
    curve = BRepAdaptor_Curve(TopoDS.Edge(edge))
    first, last = curve.FirstParameter(), curve.LastParameter()
    kind = curve.GetType()
    if kind == GeomAbs_CurveType.GeomAbs_Line:
        a, b = curve.Value(first), curve.Value(last)
        ends = np.array([[a.X(), a.Y()], [b.X(), b.Y()]])
        n = max(math.ceil(np.hypot(*(ends[1] - ends[0])) / step), 1)
        return ends[0] + np.linspace(0.0, 1.0, n + 1)[:, None] * (ends[1] - ends[0]), "line"
    if kind == GeomAbs_CurveType.GeomAbs_Circle:
        circle = curve.Circle()
        centre, r = circle.Location(), circle.Radius()
        x, y = circle.Position().XDirection(), circle.Position().YDirection()
        n = max(math.ceil(r * abs(last - first) / step), 1)
        u = np.linspace(first, last, n + 1)
        points = np.c_[centre.X() + r * (np.cos(u) * x.X() + np.sin(u) * y.X()),
                       centre.Y() + r * (np.cos(u) * x.Y() + np.sin(u) * y.Y())]
        return points, "circle"
    length = GCPnts_AbscissaPoint.Length_s(curve)
    n = max(math.ceil(length / step), 1)
    points = [curve.Value(u) for u in np.linspace(first, last, n + 1)]
    return np.array([(p.X(), p.Y()) for p in points]), str(kind).rsplit("_", 1)[-1].lower()


def _chain(pieces: list[np.ndarray]) -> list[np.ndarray]:
    """Join sampled edges end to end into closed loops (each edge reversed where needed)."""
    ends = np.vstack([np.vstack([p[0], p[-1]]) for p in pieces])       # 2k, 2k + 1: edge k
    tree = cKDTree(ends)
    partner = np.full(len(ends), -1)
    for i, j in tree.query_pairs(_JOIN):
        # (i // 2 == j // 2: a closed edge, a whole circle, is a loop by itself.)
        if partner[i] >= 0 or partner[j] >= 0:
            raise SectionError("three or more section edges meet at one point")
        partner[i], partner[j] = j, i
    if np.any(partner < 0):
        raise SectionError(f"{int(np.sum(partner < 0))} section edge ends meet no other "
                           "edge: the section is not closed")
    used = np.zeros(len(pieces), dtype=bool)
    loops = []
    for start in range(len(pieces)):
        if used[start]:
            continue
        chain, k, forward = [], start, True
        while not used[k]:
            used[k] = True
            chain.append(pieces[k] if forward else pieces[k][::-1])
            end = 2 * k + 1 if forward else 2 * k             # the end we leave from
            nxt = partner[end]
            k, forward = nxt // 2, nxt % 2 == 0
        loop = np.vstack([c[:-1] for c in chain])
        loops.append(counter_clockwise(loop))
    return loops


def section_loops(solid, z: float, step: float = SECTION_STEP) -> SectionLoops:
    """Cut ``solid`` with the plane at height ``z`` (mm) and chain the section into loops.

    Raises
    ------
    SectionError
        When OCCT cannot cut the section, it is empty, or its edges do not close into loops.
    """
    try:
        section = BRepAlgoAPI_Section(solid, gp_Pln(gp_Pnt(0.0, 0.0, z), gp_Dir(0.0, 0.0, 1.0)),
                                      False)
        section.Approximation(False)
        section.Build()
        if not section.IsDone():
            raise SectionError(f"OCCT cannot cut the section at z = {z:g} mm")
        edges = _sub_shapes(section.Shape(), TopAbs_EDGE)
    except Standard_Failure as err:
        raise SectionError(f"OCCT cannot cut the section at z = {z:g} mm: {err}") from None
    if not edges:
        raise SectionError(f"the section at z = {z:g} mm is empty")
    pieces, types = [], {}
    for edge in edges:
        points, kind = _sample_edge(edge, step)
        pieces.append(points)
        types[kind] = types.get(kind, 0) + 1
    loops = _chain(pieces)
    holes = tuple(sum(bool(inside_polygon(loop[0], other)) for j, other in enumerate(loops)
                      if j != i) % 2 == 1 for i, loop in enumerate(loops))
    return SectionLoops(z=float(z), loops=tuple(loops), holes=holes, edge_types=types)


def axial_extents(solid, points: np.ndarray) -> list[tuple[float, float] | None]:
    """Where lines parallel to the z axis through ``points`` (n, 2; mm) enter the solid first
    and leave it last (z, mm); None for a line that misses it."""
    probe = IntCurvesFace_ShapeIntersector()
    probe.Load(solid, 1e-9)
    found: list[tuple[float, float] | None] = []
    for x, y in np.asarray(points, dtype=float):
        probe.Perform(gp_Lin(gp_Pnt(x, y, 0.0), gp_Dir(0.0, 0.0, 1.0)), -1e6, 1e6)
        hits = [probe.WParameter(i) for i in range(1, probe.NbPnt() + 1)]
        found.append((min(hits), max(hits)) if len(hits) >= 2 else None)
    return found


def read_stl(path: str | Path):
    """The triangle mesh of an STL file (trimesh, vertices merged).

    Raises
    ------
    PartFileError
        When the file is missing or not a readable, non-empty STL.
    """
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise PartFileError(f"{path.name}: no such file")
    try:
        mesh = trimesh.load_mesh(path, file_type="stl")
    except Exception as err:          # trimesh raises many kinds on a broken file
        raise PartFileError(f"{path.name}: not a readable STL file ({err})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise PartFileError(f"{path.name}: an STL file without triangles")
    return mesh


def stl_section_points(mesh, z: float) -> np.ndarray:
    """Points (n, 2; mm) where the mesh's facets cross the plane at height ``z``: the ends
    of the section segments, each on a facet edge."""
    import trimesh

    segments = trimesh.intersections.mesh_plane(mesh, plane_normal=[0.0, 0.0, 1.0],
                                                plane_origin=[0.0, 0.0, z])
    return np.asarray(segments, dtype=float).reshape(-1, 3)[:, :2]
