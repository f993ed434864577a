"""Where every flexspline tooth is at a WG angle: the rigid placement of its tooth frame.

The drive: CS fixed, WG input, FS output. At WG angle theta (counter-clockwise, rad) the FS
has turned by -theta/ratio and the WG major axis points at theta. Every FS tooth is a rigid
body on the deformed neutral layer, placed by the deformation model the solver uses (exact or
approximate), so the 2D clearance check, the 3D check on the part meshes and the assembly
all see the geometry the backlash figures describe.

Indexing: FS tooth j sits at the undeformed angle 2 pi j / z1 on the FS (j may be fractional:
a material point of the ring between two tooth axes); its tooth frame has the origin on the
neutral layer and +y along the tooth axis. Angles from +Y, counter-clockwise positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from strainwave.profiles import DeformationModel, GearParams, Kinematics, to_cs_frame
from strainwave.profiles.planar import rotate

__all__ = ["ToothFrames", "tooth_frames", "ring_points", "distinct_angles"]


@dataclass(frozen=True)
class ToothFrames:
    """The placed tooth frames of some FS teeth at WG angles (CS frame).

    ``kinematics`` (shape (..., 1)) place a tooth frame on the neutral curve in the solver's
    frame, which ``turn`` (shape (...,), rad) then rotates about the gear centre; the leading
    shape is that of the teeth (and angles) asked for.
    """

    kinematics: Kinematics
    turn: np.ndarray

    @property
    def polar(self) -> np.ndarray:
        """Polar angle of each placed tooth axis (rad)."""
        return self.kinematics.delta_phi[..., 0] + self.turn

    def place(self, points: np.ndarray) -> np.ndarray:
        """Tooth-frame points (n, 2) in the CS frame, for every tooth: (..., n, 2)."""
        return rotate(to_cs_frame(self.kinematics, points), self.turn[..., None])

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """Each frame's origin (..., 2) and the unit direction of its +x axis (..., 2), the
        rigid motion of the whole tooth: p -> origin + R p, R = [[c, -s], [s, c]] with
        (c, s) the direction."""
        placed = self.place(np.array([[0.0, 0.0], [1.0, 0.0]]))
        return placed[..., 0, :], placed[..., 1, :] - placed[..., 0, :]

    def take(self, index) -> "ToothFrames":
        """The frames of the teeth ``index`` selects (an index into the leading axes)."""
        return ToothFrames(kinematics=self.kinematics[index], turn=self.turn[index])


def tooth_frames(model: DeformationModel, theta: float | np.ndarray, teeth: np.ndarray,
                 fs_rotation: float = 0.0) -> ToothFrames:
    """The frames of FS teeth ``teeth`` at WG angle(s) ``theta`` (rad; broadcast against
    ``teeth``).

    Tooth j is at phi = 2 pi j / z1 - theta / ratio - theta from the major axis. The solver's
    frame puts the major axis at -phi_H (phi_H = (z1/z2) phi), so the placement is turned by
    theta + phi_H; the neutral curve repeats every pi, and a tooth in the other lobe is placed
    as its image at phi - pi turned by pi more. ``fs_rotation`` turns the FS off its assembled
    position (rad, counter-clockwise; a negative control).
    """
    gear = model.gear
    z1 = gear.flexspline_teeth
    theta = np.asarray(theta, dtype=float)
    phi = (2 * math.pi * np.asarray(teeth) / z1 + fs_rotation - theta / gear.reduction_ratio
           - theta)
    phi = np.remainder(phi + math.pi / 2, 2 * math.pi) - math.pi / 2      # [-pi/2, 3pi/2)
    lobe = np.where(phi >= math.pi / 2, math.pi, 0.0)
    base = phi - lobe
    q = model.q_of_phi(base)
    # The neutral curve and its tooth placement are symmetric under a half turn: a tooth in the
    # other lobe is its image at base, turned by pi.
    turn = theta + gear.teeth_ratio * base + lobe
    return ToothFrames(kinematics=model.kinematics(q[..., None]), turn=turn)


def ring_points(model: DeformationModel, theta: float, angles: np.ndarray,
                point: np.ndarray) -> np.ndarray:
    """One tooth-frame ``point`` carried by the deformation at many undeformed FS angles
    (rad, FS-fixed, 2 pi j / z1 for tooth j), e.g. the bore circle: shape (len(angles), 2)."""
    z1 = model.gear.flexspline_teeth
    frames = tooth_frames(model, theta, np.asarray(angles) * z1 / (2 * math.pi))
    return frames.place(point[None, :])[:, 0, :]


def distinct_angles(gear: GearParams, count: int) -> int:
    """Of ``count`` WG angles evenly over one turn (theta_a = 2 pi a / count), how many place
    identical FS teeth differently against identical CS tooth spaces: the first
    ``count / gcd(count, z2)``; every later angle repeats one of them.

    FS tooth j sits at phi = 2 pi j / z1 - theta z2 / z1 from the major axis
    (:func:`tooth_frames`), and its placement is the one phi decides, turned by
    theta + (z1 / z2) phi = 2 pi j / z2 (plus whole CS pitches for the other lobe, as
    z2 - z1 is even): whole CS pitches. So at theta_a' with (a' - a) z2 / count whole, FS
    tooth j stands where tooth j - (a' - a) z2 / count stood at theta_a, moved by whole CS
    pitches: where the teeth are one tooth patterned and the CS one space patterned, the
    clearances at a' are those at a. That holds when a' = a (mod count / gcd(count, z2)).

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR
    >>> distinct_angles(REFERENCE_GEAR, 720), distinct_angles(REFERENCE_GEAR, 100)
    (40, 50)
    """
    return count // math.gcd(count, gear.circular_spline_teeth)
