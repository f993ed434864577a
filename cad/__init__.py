"""strainwave.cad: flexspline and circular-spline sections and solids, interference checks.

Imports flow export -> cad -> profiles; nothing here is imported by profiles. This package
imports no CAD kernel itself, so that reading a design (which checks the part dimensions of
:mod:`strainwave.cad.params`) stays light:

* :mod:`strainwave.cad.params`  part dimensions and export tolerances (numpy only)
* :mod:`strainwave.cad.outline` exact 2D sections of both tooth rings (numpy only)
* :mod:`strainwave.cad.solids`  the build123d solids (imports build123d / OCP)
"""

__all__: list[str] = []
