"""Triangle meshes of the solids (OCCT's mesher): the one call that makes them and the
reading of its triangles in float64.

:func:`mesh_part` is the only mesher call of the project: the STL files
(:func:`strainwave.export.cad_files.write_stl`) and the 3D interference check
(:mod:`strainwave.cad.mesh_check`) both take its triangles, so the check sees the very facets
the files hold. It meshes with an *absolute* chordal deviation (mm) and an angular deviation
(rad), after dropping any mesh the shape carried (build123d's own export meshes with a
relative deflection, which is not the tolerance a design file states).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
from OCP.TopExp import TopExp_Explorer
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS

from strainwave.profiles import DesignError

from .mesh_check import PartMesh

__all__ = ["MeshedSolid", "mesh_part"]

#: Grid (mm) the mesh vertices are snapped to; far below any tolerance of the check.
_GRID = 1e-9


@dataclass(frozen=True)
class MeshedSolid:
    """A shape whose faces carry the triangulation :func:`mesh_part` made, and its
    tolerances (mm, rad)."""

    shape: object
    tolerance: float
    angular_tolerance: float

    def triangles(self) -> PartMesh:
        """The triangulation in float64, each face's nodes merged into one closed mesh.

        OCCT meshes every edge once for both of its faces, so the faces' nodes on a shared
        edge are the same points bit for bit and exact equality merges them.

        Examples
        --------
        >>> from build123d import Box
        >>> mesh = mesh_part(Box(1, 2, 3), 1e-3, 0.1).triangles()
        >>> len(mesh.vertices), len(mesh.triangles), round(mesh.manifold().volume(), 9)
        (8, 12, 6.0)
        """
        points, faces, offset = [], [], 0
        explorer = TopExp_Explorer(self.shape, TopAbs_FACE)
        while explorer.More():
            face = TopoDS.Face(explorer.Current())
            location = TopLoc_Location()
            triangulation = BRep_Tool.Triangulation_s(face, location)
            if triangulation is None:
                raise DesignError("OCCT left a face of the solid without triangles")
            n = triangulation.NbNodes()
            nodes = [triangulation.Node(i) for i in range(1, n + 1)]
            if not location.IsIdentity():
                move = location.Transformation()
                nodes = [p.Transformed(move) for p in nodes]
            points.append(np.array([p.Coord() for p in nodes]))
            tri = np.array([triangulation.Triangle(i).Get()
                            for i in range(1, triangulation.NbTriangles() + 1)]) - 1 + offset
            # A reversed face's triangles are wound for the underlying surface: flip them so
            # that all face outwards (StlAPI_Writer does the same).
            faces.append(tri[:, ::-1] if face.Orientation() == TopAbs_REVERSED else tri)
            offset += n
            explorer.Next()
        # OCCT's node positions vary by an ulp from process to process (and manifold3d's
        # results with them, in the last digits): snapped to a 1e-9 mm grid, the mesh is the
        # same on every run. np.unique then merges the nodes that faces share.
        snapped = np.round(np.vstack(points) / _GRID) * _GRID
        vertices, index = np.unique(snapped, axis=0, return_inverse=True)
        return PartMesh(vertices=vertices,
                        triangles=_canonical(index.reshape(-1)[np.vstack(faces)]))


def mesh_part(solid, tolerance: float, angular_tolerance: float) -> MeshedSolid:
    """Triangulate ``solid`` (a build123d shape or a TopoDS_Shape) with an absolute chordal
    deviation ``tolerance`` (mm) and ``angular_tolerance`` (rad), after dropping any older
    mesh; the triangles stay on the shape's faces.

    Raises
    ------
    DesignError
        When OCCT cannot mesh the shape.
    """
    shape = getattr(solid, "wrapped", solid)
    BRepTools.Clean_s(shape)            # never reuse a mesh made otherwise
    mesher = BRepMesh_IncrementalMesh(shape, tolerance, False, angular_tolerance, True)
    if not mesher.IsDone():
        raise DesignError("OCCT could not mesh the solid")
    return MeshedSolid(shape=shape, tolerance=tolerance, angular_tolerance=angular_tolerance)


def _canonical(triangles: np.ndarray) -> np.ndarray:
    """The triangles in one order whatever order OCCT produced them in (it walks maps keyed
    by memory addresses, so the order changes from process to process, and manifold3d's
    booleans then differ in the last digits): each triangle starts at its smallest vertex
    index (a rotation: the winding is kept), and the rows are sorted."""
    shift = np.argmin(triangles, axis=1)
    rolled = triangles[np.arange(len(triangles))[:, None], (shift[:, None] + np.arange(3)) % 3]
    return rolled[np.lexsort(rolled.T[::-1])]
