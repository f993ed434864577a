"""The two meshing equations, implemented independently (errata 5).

Both are written for the right flank in the tooth frame (point r1, outward normal n1, unit
tangent t1 at arc length s) placed in the CS frame by a deformation model at solver
parameter q (see :mod:`strainwave.profiles.deformation` for the symbols). Both are divided by
d phi / d q, as in the paper, so that they are rates per unit of the undeformed angle phi,
which is proportional to the WG angle (time).

* Envelope theory: the Jacobian of (x2, y2)(s, q),
  dx2/ds dy2/dq - dx2/dq dy2/ds, built from the CS-frame coordinates.
* Modified kinematic method: n1^T B r1 with the paper's matrix
  B = (W21*)^T dM21/dt, i.e. the relative velocity expressed in the tooth frame.

They differ only by a positive factor (|t1| = 1 here), so their roots must agree: that is a
consistency test of the code, not a finding. The units are mm per rad.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .deformation import Kinematics

__all__ = ["envelope_equation", "kinematic_equation", "meshing_equation", "Method", "METHODS"]

Method = Literal["kinematic", "envelope"]
METHODS: tuple[str, ...] = ("kinematic", "envelope")


def kinematic_equation(point: np.ndarray, normal: np.ndarray, kin: Kinematics) -> np.ndarray:
    """n1^T B r1 / (d phi/d q): the modified kinematic method.

    ``point`` and ``normal`` have shape (..., 2) and broadcast against the arrays of ``kin``.
    """
    x, y = point[..., 0], point[..., 1]
    nx, ny = normal[..., 0], normal[..., 1]
    mu, rho = kin.mu, kin.rho
    # The two non-zero rows of B: [0, -beta', 0, b14] and [beta', 0, 0, b24], so that
    # B r1 = (-beta' y + b14, beta' x + b24). Terms that depend on q alone are scaled by
    # 1/(d phi/d q) before they meet the profile (cheaper on an s x q grid).
    per_phi = 1.0 / kin.dphi
    dbeta = kin.dbeta * per_phi
    b14 = (-kin.drho * np.sin(mu) - rho * kin.d_delta_phi * np.cos(mu)) * per_phi
    b24 = (kin.drho * np.cos(mu) - rho * kin.d_delta_phi * np.sin(mu)) * per_phi
    moment = x * ny - y * nx            # n1 . (J r1) with J the 90-degree rotation
    return dbeta * moment + nx * b14 + ny * b24


def envelope_equation(point: np.ndarray, tangent: np.ndarray, kin: Kinematics) -> np.ndarray:
    """Jacobian d(x2, y2)/d(s, q) / (d phi/d q): envelope theory.

    ``point`` and ``tangent`` (d r1/ds) have shape (..., 2) and broadcast against ``kin``.
    """
    x, y = point[..., 0], point[..., 1]
    tx, ty = tangent[..., 0], tangent[..., 1]
    cb, sb = np.cos(kin.beta), np.sin(kin.beta)
    cd, sd = np.cos(kin.delta_phi), np.sin(kin.delta_phi)
    # x2 = cb x - sb y - rho sd,  y2 = sb x + cb y + rho cd
    dx2_ds = cb * tx - sb * ty
    dy2_ds = sb * tx + cb * ty
    dx2_dq = (-sb * x - cb * y) * kin.dbeta - kin.drho * sd - kin.rho * cd * kin.d_delta_phi
    dy2_dq = (cb * x - sb * y) * kin.dbeta + kin.drho * cd - kin.rho * sd * kin.d_delta_phi
    return (dx2_ds * dy2_dq - dx2_dq * dy2_ds) / kin.dphi


def meshing_equation(method: Method, point: np.ndarray, normal: np.ndarray, tangent: np.ndarray,
                     kin: Kinematics) -> np.ndarray:
    """Evaluate the meshing equation of ``method`` ("kinematic" or "envelope")."""
    if method == "kinematic":
        return kinematic_equation(point, normal, kin)
    if method == "envelope":
        return envelope_equation(point, tangent, kin)
    raise ValueError(f"method = {method!r}: must be one of {list(METHODS)}")
