"""A headless picture of both parts, rendered from their STL files (matplotlib, Agg).

Three panels: the flexspline and the circular spline as shaded meshes, and the mid-face
sections of both near +Y (FS tooth 0 under CS tooth space 0, the FS undeformed) cut from the
same STL meshes, so the picture shows what the files hold.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh

__all__ = ["render_parts"]

_LIGHT = np.array([0.35, -0.55, 0.75]) / np.linalg.norm([0.35, -0.55, 0.75])


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _shaded(ax, mesh, colour: tuple[float, float, float], elev: float, azim: float) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    # Back faces culled (matplotlib sorts polygons by depth only, and long thin facets seen
    # from behind would show through), Lambert shading with a fixed light.
    e, a = np.radians(elev), np.radians(azim)
    towards_eye = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    front = mesh.face_normals @ towards_eye > 0
    brightness = 0.35 + 0.65 * np.clip(mesh.face_normals[front] @ _LIGHT, 0.0, 1.0)
    colours = np.c_[np.outer(brightness, colour), np.ones(len(brightness))]
    # Facets thinner than a pixel would leave antialiasing gaps: outline them in their
    # own colour.
    ax.add_collection3d(Poly3DCollection(mesh.triangles[front], facecolors=colours,
                                         edgecolors=colours, linewidths=0.3))
    lo, hi = mesh.bounds
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()


def _section(ax, mesh, z: float, colour: str, label: str, window: float) -> None:
    """The mesh cut by the plane at height ``z``, drawn near +Y.

    ``trimesh.intersections.mesh_plane`` gives the cut as loose line segments (numpy only);
    they are drawn as they are, without chaining them into loops, which trimesh's Path
    would do through networkx (a dependency this picture does not need).
    """
    from matplotlib.collections import LineCollection
    from trimesh.intersections import mesh_plane

    segments = mesh_plane(mesh, plane_normal=[0.0, 0.0, 1.0], plane_origin=[0.0, 0.0, z])
    xy = np.asarray(segments)[:, :, :2]
    near = np.any((np.abs(xy[..., 0]) < window) & (xy[..., 1] > 0), axis=1)
    if near.any():
        ax.add_collection(LineCollection(xy[near], colors=colour, linewidths=0.9, label=label))


def render_parts(flexspline_stl: Path | trimesh.Trimesh,
                 circular_spline_stl: Path | trimesh.Trimesh, path: Path,
                 flexspline_face_width: float, circular_spline_face_width: float,
                 title: str = "") -> Path:
    """Render both STL meshes and their mid-face sections (at half of each face width, the
    toothed part starting at z = 0) into a PNG at ``path``. Each mesh is an STL path, or the
    file already loaded (a ``trimesh.Trimesh``)."""
    import trimesh

    plt = _pyplot()
    fs, cs = (m if isinstance(m, trimesh.Trimesh) else trimesh.load_mesh(m)
              for m in (flexspline_stl, circular_spline_stl))
    # Shown with the open, toothed end of the flexspline up (z -> length - z, a mirror, so
    # the facets are flipped back to keep their normals outward).
    fs_view = fs.copy()
    fs_view.vertices[:, 2] = fs.bounds[1][2] - fs.vertices[:, 2]
    fs_view.invert()
    fig = plt.figure(figsize=(13, 4.8), layout="constrained")
    ax_fs = fig.add_subplot(1, 3, 1, projection="3d")
    _shaded(ax_fs, fs_view, (0.55, 0.65, 0.85), elev=35, azim=-60)
    ax_fs.set_title("flexspline.stl", fontsize=10)
    ax_cs = fig.add_subplot(1, 3, 2, projection="3d")
    _shaded(ax_cs, cs, (0.85, 0.65, 0.45), elev=35, azim=-60)
    ax_cs.set_title("circular_spline.stl", fontsize=10)
    ax = fig.add_subplot(1, 3, 3)
    window = 1.6
    _section(ax, fs, flexspline_face_width / 2, "tab:blue", "flexspline (undeformed)", window)
    _section(ax, cs, circular_spline_face_width / 2, "tab:orange", "circular spline", window)
    radius = np.hypot(cs.vertices[:, 0], cs.vertices[:, 1]).min()
    ax.set_xlim(-window, window)
    ax.set_ylim(radius - 0.55, radius + 0.75)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("mid-face sections near +Y (from the STL files)", fontsize=10)
    ax.legend(loc="upper center", ncol=2, fontsize=8, frameon=False)
    if title:
        fig.suptitle(f"strainwave build: {title}", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
