"""The flexspline double-circular-arc (DCA) tooth profile, arc-length parametrised.

Tooth frame (errata 4): origin on the neutral layer, Y along the tooth axis, right flank at
x > 0. The right flank runs from the tip A (s = 0) down to the root D (s = l3):

===========  ================  ==========================================================
segment      s range           shape
===========  ================  ==========================================================
convex       [0, l1]           arc of radius rho_a about O_a, angle alpha_a -> delta_L
tangent      [l1, l2]          line B -> C along (sin delta_L, -cos delta_L), length h_l
concave      [l2, l3]          arc of radius rho_f about O_f, angle delta_L -> theta_D
===========  ================  ==========================================================

with l1 = rho_a (alpha_a - delta_L), l2 = l1 + h_l (errata 1: not the paper's printed
formula), l3 = l2 + rho_f (theta_D - delta_L), alpha_a = asin((h_a + X_a)/rho_a) and
theta_D = asin((y_of - d_s)/rho_f) (D on the root line y = d_s). Normals point out of the tooth
material on every segment (errata 2), so n = (cos t, sin t) with t the arc angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .params import DCAParams

__all__ = ["DCAProfile", "SEGMENTS", "Segment", "ProfileSample"]

Segment = Literal["convex", "tangent", "concave"]
SEGMENTS: tuple[Segment, ...] = ("convex", "tangent", "concave")


@dataclass(frozen=True)
class ProfileSample:
    """Points, outward unit normals and unit tangents (d/ds) at arc lengths ``s``.

    Arrays have shape (n, 2) except ``segment`` (n,), 0 convex, 1 tangent, 2 concave.
    """

    s: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    segment: np.ndarray


class DCAProfile:
    """The right flank of a DCA tooth, evaluated vectorised over the arc length ``s`` (mm).

    Examples
    --------
    >>> from strainwave.profiles import REFERENCE_GEAR, DCAProfile
    >>> profile = DCAProfile(REFERENCE_GEAR.tooth)
    >>> [round(float(v), 4) for v in profile.point(0.0)]   # the tip corner A
    [0.1119, 0.9]
    """

    def __init__(self, params: DCAParams) -> None:
        self.params = params
        self.convex_center = np.array(params.convex_center)
        self.concave_center = np.array(params.concave_center)
        self.convex_radius = params.convex_radius
        self.concave_radius = params.concave_radius
        self.pressure_angle = params.pressure_angle
        self.tip_angle = math.asin((params.addendum + params.convex_shift) / params.convex_radius)
        self.root_angle = math.asin((self.concave_center[1] - params.root_distance)
                                    / params.concave_radius)
        l1 = self.convex_radius * (self.tip_angle - self.pressure_angle)
        l2 = l1 + params.derived_tangent_length
        l3 = l2 + self.concave_radius * (self.root_angle - self.pressure_angle)
        #: Arc length at A, B, C, D (mm).
        self.breakpoints = np.array([0.0, l1, l2, l3])

    @property
    def length(self) -> float:
        """Arc length of the right flank, tip to root (mm)."""
        return float(self.breakpoints[-1])

    def segment_range(self, segment: Segment) -> tuple[float, float]:
        """(start, end) arc length of one segment (mm)."""
        i = SEGMENTS.index(segment)
        return float(self.breakpoints[i]), float(self.breakpoints[i + 1])

    def segment_index(self, s: np.ndarray | float) -> np.ndarray:
        """0, 1, 2 for convex, tangent, concave; a breakpoint belongs to the segment it starts."""
        s = np.asarray(s, dtype=float)
        return np.clip(np.searchsorted(self.breakpoints[1:3], s, side="right"), 0, 2)

    def evaluate(self, s: np.ndarray | float) -> ProfileSample:
        """Point, outward normal and unit tangent at arc lengths ``s`` in [0, l3]."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if np.any(s < -1e-12) or np.any(s > self.length + 1e-12):
            raise ValueError(f"arc length s must lie in [0, {self.length:.9g}] mm")
        seg = self.segment_index(s)
        _, l1, l2, _ = self.breakpoints
        # Arc angle t of the outward normal (cos t, sin t): the tangent is (sin t, -cos t) on
        # every segment because the flank runs downwards with x increasing.
        angle = np.where(seg == 0, self.tip_angle - s / self.convex_radius,
                         np.where(seg == 1, self.pressure_angle,
                                  self.pressure_angle + (s - l2) / self.concave_radius))
        normal = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        tangent = np.stack([normal[:, 1], -normal[:, 0]], axis=-1)
        point = np.empty_like(normal)
        convex, line, concave = seg == 0, seg == 1, seg == 2
        point[convex] = self.convex_center + self.convex_radius * normal[convex]
        b_point = self.convex_center + self.convex_radius * np.array(
            [math.cos(self.pressure_angle), math.sin(self.pressure_angle)])
        point[line] = b_point + (s[line] - l1)[:, None] * tangent[line]
        point[concave] = self.concave_center - self.concave_radius * normal[concave]
        return ProfileSample(s=s, point=point, normal=normal, tangent=tangent, segment=seg)

    def point(self, s: np.ndarray | float) -> np.ndarray:
        """Point(s) of the right flank (mm); shape (2,) for a scalar s, else (n, 2)."""
        p = self.evaluate(s).point
        return p[0] if np.ndim(s) == 0 else p

    def normal(self, s: np.ndarray | float) -> np.ndarray:
        """Outward unit normal(s); shape (2,) for a scalar s, else (n, 2)."""
        n = self.evaluate(s).normal
        return n[0] if np.ndim(s) == 0 else n

    def tangent(self, s: np.ndarray | float) -> np.ndarray:
        """Unit tangent d(point)/ds; shape (2,) for a scalar s, else (n, 2)."""
        t = self.evaluate(s).tangent
        return t[0] if np.ndim(s) == 0 else t

    def left_flank(self, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Point and outward normal of the mirrored left flank at the same ``s``."""
        sample = self.evaluate(s)
        mirror = np.array([-1.0, 1.0])
        return sample.point * mirror, sample.normal * mirror

    def samples(self, count: int, min_per_segment: int) -> np.ndarray:
        """Arc lengths over the flank: ``count`` in all, split by segment length with at least
        ``min_per_segment`` per segment; each segment includes its start, the last includes D.

        Breakpoints B and C appear once each and exactly; select a segment's samples with the
        closed interval of :meth:`segment_range` so that neighbouring pieces share them.
        """
        lengths = np.diff(self.breakpoints)
        share = np.maximum(min_per_segment, np.round(count * lengths / lengths.sum()).astype(int))
        share[np.argmax(share)] += count - share.sum()
        pieces = [np.linspace(a, b, k, endpoint=(i == 2))
                  for i, (a, b, k) in enumerate(zip(self.breakpoints[:-1], self.breakpoints[1:], share))]
        return np.concatenate(pieces)
