"""The whole interference check of built parts: the deformed flexspline against the
circular spline over one WG turn, in 2D on the sections and in 3D on the part meshes.

The steps and their results are in :mod:`strainwave.cad.check`; this module adds the part
meshes (the CAD kernel's mesher, :mod:`strainwave.cad.meshing`) and runs the steps in order.
"""

from __future__ import annotations

import time

from .check import (CheckSettings, InterferenceReport, MeshSummary, interference_sweep,
                    volume_checks)
from .mesh_check import mesh_interference
from .meshing import mesh_part
from .solids import DriveParts

__all__ = ["interference_check"]


def interference_check(parts: DriveParts, settings: CheckSettings,
                       progress=None) -> InterferenceReport:
    """The whole check of built parts: :func:`interference_sweep`, both parts meshed with
    the settings' tolerances (:func:`~strainwave.cad.meshing.mesh_part`, the STL files'
    call) and :func:`volume_checks`.

    Raises
    ------
    DesignError
        When a part cannot be meshed or a mesh is not a closed manifold.
    """
    layout = parts.layout
    sweep = interference_sweep(layout, settings, progress)
    started = time.perf_counter()
    tolerances = settings.mesh_tolerance, settings.mesh_angular_tolerance
    meshes = mesh_interference(layout.gear,
                               mesh_part(parts.flexspline.solid, *tolerances).triangles(),
                               mesh_part(parts.circular_spline.solid, *tolerances).triangles(),
                               layout.band_width, *tolerances,
                               meshing_seconds=time.perf_counter() - started)
    return InterferenceReport(layout=layout, settings=settings, sweep=sweep,
                              volume_check=volume_checks(layout, settings, sweep, meshes),
                              mesh=MeshSummary.of(meshes))
