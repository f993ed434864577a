"""3D interference on the meshes of the exported parts (manifold3d).

The CS mesh is the triangulation of the built circular-spline solid made by the very mesher
call of :func:`strainwave.export.cad_files.write_stl` (``BRepMesh_IncrementalMesh`` with the
design's absolute chordal and angular tolerances, after dropping any older mesh), so its
triangles are the ones the STL file holds, read here in float64. A binary STL stores float32:
at r = 33 mm (the CS outside) one float32 step is 3.8e-6 mm, a rounding of at most 1.9 nm,
250 times below the 0.5 um interference tolerance, so the file would give the same answer to
nanometres; float64 is kept because the FS vertices are moved by the deformation and the
faces' shared edge nodes are merged by exact equality.

The FS mesh is the triangulation of the built flexspline part (same call), trimmed to the
axial band the CS overlaps: in the assembly both parts start at z = 0 (the FS open end, see
:mod:`strainwave.cad.solids`), so the band is 0 <= z <= min(FS, CS face width). What the CS
might overlap beyond the FS face width is the cup or hat body, whose outside is the FS root
circle; even at the major axis that stays below the CS tip circle
(:func:`~strainwave.cad.outline.circular_spline_outline` refuses a CS tip that does not clear
it), so leaving it out loses nothing. Every band vertex is moved by the rigid placement of
the FS tooth whose sector (+-pi/z1 about the tooth axis) holds it, the placement the 2D check
and :func:`~strainwave.cad.deformed_flexspline.deformed_flexspline_solid` use; z is
unchanged (the paper's plane model: a straight ring, no coning). The topology is unchanged,
so the moved mesh is still a closed manifold: per WG angle only the FS vertices move and one
boolean runs against the CS manifold built once.

The volume is that of the exported facets, not of the B-rep: at the default 1 um / 5 deg the
chords of the 0.5-0.6 mm flank arcs sag by up to 0.57 um (the angular limit). On the 5 um
overlaps of CS teeth 5 um too thick that costs 1.0 % against the 2D overlap of the exact
outlines (sampled at 1 um); on an overlap only 1.5 um deep (approximate kinematics on the
exact CS) 24 %, and 1 % with a 2 deg angular tolerance.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import manifold3d
import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
from OCP.TopExp import TopExp_Explorer
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS

from strainwave.profiles import DeformationModel, DesignError, GearParams
from strainwave.profiles.swept import polar_angle

from .interference import place_fs_teeth
from .solids import PartSolid

__all__ = ["PartMesh", "triangulate", "MeshOverlap", "MeshInterference", "mesh_interference",
           "manifold_volume"]


@dataclass(frozen=True)
class PartMesh:
    """A closed triangle mesh (mm, float64): ``vertices`` (n, 3), ``triangles`` (m, 3)
    indices, counter-clockwise seen from outside."""

    vertices: np.ndarray
    triangles: np.ndarray

    def manifold(self) -> manifold3d.Manifold:
        return _manifold(self.vertices, self.triangles, "mesh")


def manifold_volume(solid: manifold3d.Manifold) -> float:
    """Enclosed volume (mm^3), the same bit for bit on every run: manifold3d sums its volume
    in parallel, in an order that changes from run to run (the last digits differ); an exactly
    rounded sum (math.fsum) of the tetrahedra does not depend on the order."""
    mesh = solid.to_mesh64()
    vertices = np.asarray(mesh.vert_properties)[:, :3]
    a, b, c = (vertices[np.asarray(mesh.tri_verts)[:, k]] for k in range(3))
    return math.fsum(np.einsum("ij,ij->i", a, np.cross(b, c)).tolist()) / 6.0


def _manifold(vertices: np.ndarray, triangles: np.ndarray, what: str) -> manifold3d.Manifold:
    mesh = manifold3d.Mesh64(vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
                             tri_verts=np.ascontiguousarray(triangles, dtype=np.uint64))
    solid = manifold3d.Manifold(mesh)
    if solid.status() != manifold3d.Error.NoError:
        raise DesignError(f"the {what} is not a closed manifold mesh ({solid.status().name})")
    return solid


def triangulate(solid, tolerance: float, angular_tolerance: float) -> PartMesh:
    """The triangulation of ``solid`` that :func:`~strainwave.export.cad_files.write_stl`
    writes for these tolerances (mm, rad), in float64, with each face's nodes merged into one
    closed mesh.

    OCCT meshes every edge once for both of its faces, so the faces' nodes on a shared edge
    are the same points bit for bit and exact equality merges them.

    Examples
    --------
    >>> from build123d import Box
    >>> mesh = triangulate(Box(1, 2, 3), 1e-3, 0.1)
    >>> len(mesh.vertices), len(mesh.triangles), round(mesh.manifold().volume(), 9)
    (8, 12, 6.0)
    """
    topo = getattr(solid, "wrapped", solid)
    BRepTools.Clean_s(topo)            # as write_stl: never reuse a mesh made otherwise
    mesher = BRepMesh_IncrementalMesh(topo, tolerance, False, angular_tolerance, True)
    if not mesher.IsDone():
        raise DesignError("OCCT could not mesh the solid")
    points, faces, offset = [], [], 0
    explorer = TopExp_Explorer(topo, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        location = TopLoc_Location()
        triangulation = BRep_Tool.Triangulation_s(face, location)
        if triangulation is None:
            raise DesignError("OCCT left a face of the solid without triangles")
        move = location.Transformation()
        n = triangulation.NbNodes()
        nodes = [triangulation.Node(i).Transformed(move) for i in range(1, n + 1)]
        points.append(np.array([(p.X(), p.Y(), p.Z()) for p in nodes]))
        tri = np.array([triangulation.Triangle(i).Get()
                        for i in range(1, triangulation.NbTriangles() + 1)]) - 1 + offset
        # A reversed face's triangles are wound for the underlying surface: flip them so that
        # all face outwards (StlAPI_Writer does the same).
        faces.append(tri[:, ::-1] if face.Orientation() == TopAbs_REVERSED else tri)
        offset += n
        explorer.Next()
    # OCCT's node positions vary by an ulp from process to process (and manifold3d's results
    # with them, in the last digits): snapped to a 1e-9 mm grid, the mesh is the same on
    # every run. np.unique then merges the nodes that faces share.
    snapped = np.round(np.vstack(points) / _GRID) * _GRID
    vertices, index = np.unique(snapped, axis=0, return_inverse=True)
    return PartMesh(vertices=vertices,
                    triangles=_canonical(index.reshape(-1)[np.vstack(faces)]))


#: Grid (mm) the mesh vertices are snapped to; far below any tolerance of the check.
_GRID = 1e-9


def _canonical(triangles: np.ndarray) -> np.ndarray:
    """The triangles in one order whatever order OCCT produced them in (it walks maps keyed
    by memory addresses, so the order changes from process to process, and manifold3d's
    booleans then differ in the last digits): each triangle starts at its smallest vertex
    index (a rotation: the winding is kept), and the rows are sorted."""
    shift = np.argmin(triangles, axis=1)
    rolled = triangles[np.arange(len(triangles))[:, None], (shift[:, None] + np.arange(3)) % 3]
    return rolled[np.lexsort(rolled.T[::-1])]


@dataclass(frozen=True)
class MeshOverlap:
    """The overlap of the deformed FS band with the CS at one WG angle (rad; mm^3).

    ``pair_volume``: {(FS tooth, CS tooth): volume}, each overlap piece attributed to the FS
    tooth whose placed axis is nearest to it and to the CS tooth it lies on (CS tooth k spans
    the polar angles between tooth spaces k - 1 and k).
    """

    theta: float
    volume: float
    pair_volume: dict[tuple[int, int], float]
    pieces: int


class MeshInterference:
    """The two part meshes, made once; :func:`mesh_interference` makes one.

    Attributes
    ----------
    cs : manifold3d.Manifold
        The CS mesh.
    fs_band : PartMesh
        The undeformed FS band; :meth:`deformed_fs` moves it, :meth:`overlap` intersects.
    band : (float, float)
        Its axial extent, z from and to (mm).
    triangles : dict
        ``circular_spline`` and ``flexspline`` (as the STL files hold them) and
        ``flexspline_band`` (after trimming) triangle counts.
    tolerance, angular_tolerance : float
        The STL tolerances of the meshes (mm, rad).
    seconds : float
        Time to triangulate, merge and trim (s).
    """

    def __init__(self, gear: GearParams, fs_band: PartMesh, cs: PartMesh,
                 fs_triangles: int, band: tuple[float, float], tolerance: float,
                 angular_tolerance: float) -> None:
        self.gear = gear
        self.fs_band = fs_band
        self.cs = cs.manifold()
        self.band = band
        self.tolerance = tolerance
        self.angular_tolerance = angular_tolerance
        self.seconds = 0.0               # set-up time (s), filled in by mesh_interference
        self.triangles = {"circular_spline": len(cs.triangles), "flexspline": fs_triangles,
                          "flexspline_band": len(fs_band.triangles)}
        z1 = gear.flexspline_teeth
        pitch = 2 * math.pi / z1
        vertices = fs_band.vertices
        self._triangles = np.ascontiguousarray(fs_band.triangles, dtype=np.uint64)
        self._z = vertices[:, 2]
        self._tooth = np.remainder(np.rint(polar_angle(vertices[:, :2]) / pitch), z1).astype(int)
        # Into the frame of that tooth: turn it back onto +Y, origin on the neutral layer.
        c, s = np.cos(-self._tooth * pitch), np.sin(-self._tooth * pitch)
        x, y = vertices[:, 0], vertices[:, 1]
        self._local = np.c_[c * x - s * y, s * x + c * y - gear.neutral_radius]

    def deformed_fs(self, model: DeformationModel, theta: float,
                    fs_rotation: float = 0.0) -> tuple[manifold3d.Manifold, np.ndarray]:
        """The FS band at WG angle ``theta`` (CS frame) and the polar angle of every placed
        tooth axis (rad)."""
        z1 = self.gear.flexspline_teeth
        frame = np.array([[0.0, 0.0], [1.0, 0.0]])          # the tooth origin and +x axis
        placed, polar = place_fs_teeth(model, theta, np.arange(z1), frame, fs_rotation)
        origin, axis = placed[:, 0], placed[:, 1] - placed[:, 0]
        c, s = axis[self._tooth, 0], axis[self._tooth, 1]   # cos, sin of each tooth's turn
        x, y = self._local[:, 0], self._local[:, 1]
        moved = np.c_[c * x - s * y + origin[self._tooth, 0],
                      s * x + c * y + origin[self._tooth, 1], self._z]
        return _manifold(moved, self._triangles, "deformed FS mesh"), polar

    def overlap(self, model: DeformationModel, theta: float,
                fs_rotation: float = 0.0) -> MeshOverlap:
        """Intersect the FS band deformed at ``theta`` with the CS (manifold3d)."""
        fs, polar = self.deformed_fs(model, theta, fs_rotation)
        common = fs ^ self.cs
        volume = manifold_volume(common)
        pairs: dict[tuple[int, int], float] = {}
        pieces = common.decompose() if volume > 0 else []
        z2 = self.gear.circular_spline_teeth
        for piece in pieces:
            centre = np.asarray(piece.to_mesh64().vert_properties)[:, :2].mean(axis=0)
            angle = float(polar_angle(centre))
            gap = np.abs(np.remainder(polar - angle + math.pi, 2 * math.pi) - math.pi)
            cs_tooth = math.ceil(angle / (2 * math.pi / z2)) % z2
            key = (int(np.argmin(gap)), int(cs_tooth))
            pairs[key] = pairs.get(key, 0.0) + manifold_volume(piece)
        return MeshOverlap(theta=float(theta), volume=volume, pair_volume=pairs,
                           pieces=len(pieces))


def mesh_interference(gear: GearParams, flexspline: PartSolid, circular_spline: PartSolid,
                      tolerance: float, angular_tolerance: float) -> MeshInterference:
    """Triangulate both parts with the STL tolerances (mm, rad), trim the FS to the band the
    CS overlaps axially and build the CS manifold once.

    Raises
    ------
    DesignError
        When OCCT cannot mesh a part or a mesh is not a closed manifold.
    """
    started = time.perf_counter()
    fs = triangulate(flexspline.solid, tolerance, angular_tolerance)
    cs = triangulate(circular_spline.solid, tolerance, angular_tolerance)
    top = min(flexspline.face_width, circular_spline.face_width)
    # Keep z <= top; the FS starts at z = 0 like the CS, so nothing lies below the band.
    band = _manifold(fs.vertices, fs.triangles, "flexspline mesh").trim_by_plane((0, 0, -1), -top)
    mesh = band.to_mesh64()
    band_mesh = PartMesh(vertices=np.asarray(mesh.vert_properties)[:, :3].copy(),
                         triangles=np.asarray(mesh.tri_verts).astype(np.int64))
    result = MeshInterference(gear, band_mesh, cs, len(fs.triangles), (0.0, top), tolerance,
                              angular_tolerance)
    result.seconds = time.perf_counter() - started
    return result
