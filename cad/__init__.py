"""strainwave.cad: flexspline and circular-spline sections and solids, interference checks.

Imports flow export -> cad -> profiles; nothing here is imported by profiles. This package
imports no CAD kernel itself, so that reading a design (which checks the part dimensions of
:mod:`strainwave.cad.params`) stays light. One job per module:

* :mod:`strainwave.cad.params`      part dimensions and export tolerances (numpy only)
* :mod:`strainwave.cad.outline`     exact 2D sections of both tooth rings (numpy only)
* :mod:`strainwave.cad.flank`       the CS flank as built: fit, offset, outline (numpy only)
* :mod:`strainwave.cad.layout`      what both parts are made from, checked (numpy only)
* :mod:`strainwave.cad.placement`   where every FS tooth is at a WG angle (numpy only)
* :mod:`strainwave.cad.sections`    sampled 2D sections for the check (numpy, manifold3d)
* :mod:`strainwave.cad.clearance`   the 2D clearance check and its sweep (numpy, manifold3d)
* :mod:`strainwave.cad.mesh_check`  the 3D check on the part meshes (numpy, manifold3d)
* :mod:`strainwave.cad.check`       the check's settings, steps and report (numpy, manifold3d)
* :mod:`strainwave.cad.solids`      the build123d solids (imports build123d / OCP)
* :mod:`strainwave.cad.meshing`     the one mesher call and its triangles (OCP)
* :mod:`strainwave.cad.assembly`    the deformed FS and the overlap solids (build123d)
* :mod:`strainwave.cad.interference` the whole check of built parts (meshes them: OCP)
"""

__all__: list[str] = []
