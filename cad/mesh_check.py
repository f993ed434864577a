"""3D interference on the meshes of the exported parts (manifold3d).

The CS mesh is the triangulation of the built circular-spline solid that the STL file holds
(:func:`strainwave.cad.meshing.mesh_part`, the design's absolute chordal and angular
tolerances), read in float64 (:meth:`strainwave.cad.meshing.MeshedSolid.triangles`). A
binary STL stores float32: at r = 33 mm (the CS outside) one float32 step is 3.8e-6 mm, a
rounding of at most 1.9 nm, 250 times below the 0.5 um interference tolerance, so the file
would give the same answer to nanometres; float64 is kept because the FS vertices are moved
by the deformation and the faces' shared edge nodes are merged by exact equality.

The FS mesh is the triangulation of the built flexspline part (same call), trimmed to the
axial band the CS overlaps: in the assembly both parts start at z = 0 (the FS open end, see
:mod:`strainwave.cad.solids`), so the band is 0 <= z <= min(FS, CS face width). What the CS
might overlap beyond the FS face width is the cup or hat body, whose outside is the FS root
circle; even at the major axis that stays below the CS tip circle
(:func:`~strainwave.cad.outline.circular_spline_outline` refuses a CS tip that does not clear
it), so leaving it out loses nothing. Every band vertex is moved by the rigid placement of
the FS tooth whose sector (+-pi/z1 about the tooth axis) holds it
(:func:`strainwave.cad.placement.tooth_frames`, as for the 2D check and the assembly); z is
unchanged (the paper's plane model: a straight ring, no coning). The topology is unchanged, so the moved
mesh is still a closed manifold: per WG angle only the FS vertices move and one boolean runs
against the CS manifold built once.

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
from strainwave.profiles import DeformationModel, DesignError, GearParams
from strainwave.profiles.planar import polar_angle, rotate

from .placement import tooth_frames

__all__ = ["PartMesh", "closed_manifold", "manifold_volume", "MeshOverlap", "MeshInterference",
           "mesh_interference"]


@dataclass(frozen=True)
class PartMesh:
    """A closed triangle mesh (mm, float64): ``vertices`` (n, 3), ``triangles`` (m, 3)
    indices, counter-clockwise seen from outside."""

    vertices: np.ndarray
    triangles: np.ndarray

    def manifold(self) -> manifold3d.Manifold:
        return closed_manifold(self.vertices, self.triangles, "mesh")


def manifold_volume(solid: manifold3d.Manifold) -> float:
    """Enclosed volume (mm^3), the same bit for bit on every run: manifold3d sums its volume
    in parallel, in an order that changes from run to run (the last digits differ); an exactly
    rounded sum (math.fsum) of the tetrahedra does not depend on the order."""
    mesh = solid.to_mesh64()
    vertices = np.asarray(mesh.vert_properties)[:, :3]
    a, b, c = (vertices[np.asarray(mesh.tri_verts)[:, k]] for k in range(3))
    return math.fsum(np.einsum("ij,ij->i", a, np.cross(b, c)).tolist()) / 6.0


def closed_manifold(vertices: np.ndarray, triangles: np.ndarray,
                    what: str) -> manifold3d.Manifold:
    """A manifold3d Manifold of the mesh (float64); DesignError naming ``what`` when it is
    not a closed manifold."""
    mesh = manifold3d.Mesh64(vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
                             tri_verts=np.ascontiguousarray(triangles, dtype=np.uint64))
    solid = manifold3d.Manifold(mesh)
    if solid.status() != manifold3d.Error.NoError:
        raise DesignError(f"the {what} is not a closed manifold mesh ({solid.status().name})")
    return solid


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
        Time to make the meshes, trim the band and build the CS manifold (s).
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
        self.seconds = 0.0
        self.triangles = {"circular_spline": len(cs.triangles), "flexspline": fs_triangles,
                          "flexspline_band": len(fs_band.triangles)}
        z1 = gear.flexspline_teeth
        pitch = 2 * math.pi / z1
        vertices = fs_band.vertices
        self._triangles = np.ascontiguousarray(fs_band.triangles, dtype=np.uint64)
        self._z = vertices[:, 2]
        self._tooth = np.remainder(np.rint(polar_angle(vertices[:, :2]) / pitch), z1).astype(int)
        # Into the frame of that tooth: turn it back onto +Y, origin on the neutral layer.
        self._local = (rotate(vertices[:, :2], -self._tooth * pitch)
                       - np.array([0.0, gear.neutral_radius]))

    def deformed_fs(self, model: DeformationModel, theta: float,
                    fs_rotation: float = 0.0) -> tuple[manifold3d.Manifold, np.ndarray]:
        """The FS band at WG angle ``theta`` (CS frame) and the polar angle of every placed
        tooth axis (rad)."""
        z1 = self.gear.flexspline_teeth
        frames = tooth_frames(model, theta, np.arange(z1), fs_rotation)
        (origin, axis), polar = frames.axes(), frames.polar
        c, s = axis[self._tooth, 0], axis[self._tooth, 1]   # cos, sin of each tooth's turn
        x, y = self._local[:, 0], self._local[:, 1]
        moved = np.c_[c * x - s * y + origin[self._tooth, 0],
                      s * x + c * y + origin[self._tooth, 1], self._z]
        return closed_manifold(moved, self._triangles, "deformed FS mesh"), polar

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


def mesh_interference(gear: GearParams, flexspline: PartMesh, circular_spline: PartMesh,
                      band_top: float, tolerance: float, angular_tolerance: float,
                      meshing_seconds: float = 0.0) -> MeshInterference:
    """Trim the FS mesh to the band the CS overlaps axially (0 <= z <= ``band_top``, mm) and
    build the CS manifold once. ``tolerance`` and ``angular_tolerance`` (mm, rad) are those
    the meshes were made with, ``meshing_seconds`` the time that took (s), for the record.

    Raises
    ------
    DesignError
        When a mesh is not a closed manifold.
    """
    started = time.perf_counter()
    # Keep z <= top; the FS starts at z = 0 like the CS, so nothing lies below the band.
    band = closed_manifold(flexspline.vertices, flexspline.triangles,
                           "flexspline mesh").trim_by_plane((0, 0, -1), -band_top)
    mesh = band.to_mesh64()
    band_mesh = PartMesh(vertices=np.asarray(mesh.vert_properties)[:, :3].copy(),
                         triangles=np.asarray(mesh.tri_verts).astype(np.int64))
    result = MeshInterference(gear, band_mesh, circular_spline, len(flexspline.triangles),
                              (0.0, band_top), tolerance, angular_tolerance)
    result.seconds = meshing_seconds + time.perf_counter() - started
    return result
