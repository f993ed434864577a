"""How deep a point lies in the swept region, and which points count (errata 6).

The depth is the Euclidean distance from a point to the boundary of the region the FS tooth
sweeps; it is checked here against a brute force written independently of
profiles/swept.py: no polar construction, no boundary curve, no refinement, only the FS tooth
placed at dense steps of the solver parameter and rays from the point bisected until no placed
tooth holds them. CTP pieces are judged only within the CS tooth's radial span.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from strainwave.profiles import DesignError
from strainwave.profiles.flank import fit_active_flank
from strainwave.profiles.planar import rotate
from strainwave.profiles.swept import CSToothSpan, classify_piece, classify_pieces

#: Agreement asked of the depth against the brute force (mm): 2 nm.
AGREEMENT_MM = 2e-6


class BruteForceRegion:
    """The union of the FS tooth (both flanks, tip flat) placed at every ``step_deg`` of the
    solver parameter over [-90, 90) deg, in the CS frame.

    A point's depth is the shortest way out: rays in 36 directions (10 deg apart) and then 41
    around the best one (0.5 deg apart), each bisected on "some placed tooth holds it".
    """

    def __init__(self, model, profile, step_deg: float) -> None:
        kin = model.kinematics(np.radians(np.arange(-90.0, 90.0, step_deg)))
        self.origin = np.stack([-kin.rho * np.sin(kin.delta_phi), kin.rho * np.cos(kin.delta_phi)],
                               -1)
        self.cos, self.sin = np.cos(kin.beta), np.sin(kin.beta)
        flank = profile.point(np.linspace(0.0, profile.length, 20001))       # A -> D
        self.tip_y = flank[0, 1]
        self.flank_y, self.flank_x = flank[::-1, 1], flank[::-1, 0]           # y increasing
        coarse = profile.point(np.linspace(0.0, profile.length, 301))
        flat = np.stack([np.linspace(0.0, coarse[0, 0], 20), np.full(20, self.tip_y)], -1)
        outline = np.vstack([flat, coarse])                                   # right half
        self.outline = cKDTree(outline)
        self.outline_step = float(np.max(np.hypot(*np.diff(outline, axis=0).T)))

    def _local(self, points: np.ndarray, placements: np.ndarray):
        """Points (..., 2) in the tooth frame of each placement: (..., placements) x and y."""
        v = points[..., None, :] - self.origin[placements]
        c, s = self.cos[placements], self.sin[placements]
        return c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1]

    def _held(self, points: np.ndarray, placements: np.ndarray) -> np.ndarray:
        x, y = self._local(points, placements)
        half_width = np.interp(y, self.flank_y, self.flank_x, left=-1.0, right=-1.0)
        return np.any((y <= self.tip_y) & (np.abs(x) <= half_width), axis=-1)

    def exit(self, point: np.ndarray, reach: float = 0.02) -> tuple[float, np.ndarray | None]:
        """(depth in mm, the direction of the shortest way out) of a point; (0, None) when
        no placed tooth holds it. ``reach`` bounds the search (a placement farther from the
        point cannot matter)."""
        x, y = self._local(point, np.arange(len(self.origin)))
        gap, _ = self.outline.query(np.c_[np.abs(x), y])
        near = np.flatnonzero(gap <= reach + self.outline_step)
        if not self._held(point[None], near)[0]:
            return 0.0, None

        def way_out(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            u = np.stack([np.cos(angles), np.sin(angles)], -1)
            lo, hi = np.zeros(angles.size), np.full(angles.size, reach)
            leaves = ~self._held(point + reach * u, near)
            for _ in range(22):                                   # 20 um / 2^22: 5e-9 um
                mid = 0.5 * (lo + hi)
                held = self._held(point + mid[:, None] * u, near)
                lo, hi = np.where(held, mid, lo), np.where(held, hi, mid)
            return np.where(leaves, 0.5 * (lo + hi), np.inf), u

        angles = np.radians(np.arange(0.0, 360.0, 10.0))
        t, _ = way_out(angles)
        assert np.isfinite(t).any(), "no way out within the reach"
        angles = angles[np.argmin(t)] + np.radians(np.linspace(-10.0, 10.0, 41))
        t, u = way_out(angles)
        best = int(np.argmin(t))
        return float(t[best]), u[best]


@pytest.fixture(scope="module")
def exact(reference_results):
    return reference_results["exact", "kinematic"]


@pytest.fixture(scope="module")
def fit(exact):
    return fit_active_flank(exact)


@pytest.fixture(scope="module")
def span(fit):
    """The CS tooth as built by default: from the end of the fitted flank, no root limit."""
    return CSToothSpan(float(np.hypot(*fit.flank.tip_point)))


@pytest.fixture(scope="module")
def region(exact):
    return BruteForceRegion(exact.model, exact.profile, step_deg=0.01)


def _deepest_in_span(result, boundary, span, domain, segment) -> np.ndarray:
    points = result.piece(domain, segment).points
    depth = np.where(span.contains(np.hypot(*points.T)), boundary.depth(points), -np.inf)
    return points[int(np.argmax(depth))]


@pytest.mark.parametrize("piece", [("CED-2", "concave"), ("CED-1", "concave"),
                                   ("CED-2", "tangent"), ("CED-2", "convex")])
def test_depth_is_the_distance_to_the_swept_boundary(exact, fit, span, region, piece):
    point = _deepest_in_span(exact, fit.boundary, span, *piece)
    depth, _ = region.exit(point)
    assert fit.boundary.depth(point[None])[0] == pytest.approx(depth, abs=AGREEMENT_MM)


def test_a_point_moved_deeper_reads_that_much_deeper(exact, fit, span, region):
    """Negative control: the brute force and the depth both see a 1 um move."""
    point = _deepest_in_span(exact, fit.boundary, span, "CED-2", "convex")
    depth, way_out = region.exit(point)
    deeper = point - 1e-3 * way_out
    assert region.exit(deeper)[0] == pytest.approx(depth + 1e-3, abs=AGREEMENT_MM)
    assert fit.boundary.depth(deeper[None])[0] == pytest.approx(depth + 1e-3, abs=AGREEMENT_MM)


def test_depth_does_not_depend_on_where_the_flank_lies(exact, fit):
    """The same boundary and points turned about the gear centre read the same depths. The
    linearised depth this replaces took the boundary's slope as d(r theta)/dr, which holds
    theta itself: turned by 0.6 rad it read 11.1 um instead of 14.7 um for the deepest CED-2
    concave point in the span (14.76 um by the distance)."""
    points = np.vstack([p.points for d in exact.domains for p in d.pieces])
    turned = dataclasses.replace(fit.boundary, angle=fit.boundary.angle + 0.6)
    np.testing.assert_allclose(turned.depth(rotate(points, 0.6)), fit.boundary.depth(points),
                               atol=1e-9)


def test_pieces_are_judged_within_the_cs_tooth_span(exact, fit, span):
    piece = exact.piece("CED-2", "concave")
    radius = np.hypot(*piece.points.T)
    judged = classify_piece(fit.boundary, "CED-2", "concave", piece.points, span)
    whole = classify_piece(fit.boundary, "CED-2", "concave", piece.points, CSToothSpan(1.0))
    in_span = radius >= span.tip_radius
    assert judged.points == whole.points == whole.points_in_span == piece.size
    assert judged.points_in_span == np.count_nonzero(in_span) < piece.size
    assert judged.undercut_radius_mm[0] >= span.tip_radius
    depth = fit.boundary.depth(piece.points)
    assert judged.max_depth_um == pytest.approx(np.max(depth[in_span]) * 1e3, abs=1e-9)
    # Far below the CS tip (where there is no CS material) the piece lies hundreds of um deep.
    assert whole.max_depth_um > 10 * judged.max_depth_um
    # A root circle below the piece's top leaves those points out; above it, nothing to judge.
    low_root = classify_piece(fit.boundary, "CED-2", "concave", piece.points,
                              CSToothSpan(span.tip_radius, float(np.median(radius[in_span]))))
    assert 0 < low_root.points_in_span < judged.points_in_span
    above = classify_piece(fit.boundary, "CED-2", "concave", piece.points,
                           CSToothSpan(radius.max() + 1e-3))
    assert above.status == "off span" and above.points_in_span == 0
    assert math.isnan(above.max_depth_um) and above.undercut_radius_mm is None
    with pytest.raises(DesignError, match="tip radius"):
        CSToothSpan(25.9, 25.8)


def test_reference_gear_against_errata_6(exact, fit, span):
    """Errata 6 states what an independent brute force (0.002 deg placements) found within the
    CS tooth's span; compared to the figures as printed (one unit of the last digit)."""
    classes = {(c.domain, c.segment): c for c in classify_pieces(exact, fit.boundary, span)}
    assert classes["CED-1", "convex"].status == classes["CED-1", "tangent"].status == "active"
    assert classes["CED-2", "concave"].max_depth_um == pytest.approx(14.7, abs=0.1)
    assert classes["CED-1", "concave"].max_depth_um == pytest.approx(1.45, abs=0.01)
    assert classes["CED-1", "concave"].undercut_fraction == pytest.approx(0.38, abs=0.01)
    assert classes["CED-2", "tangent"].max_depth_um == pytest.approx(2.7, abs=0.1)
    assert classes["CED-2", "convex"].max_depth_um == pytest.approx(0.25, abs=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("principle", ["exact", "approximate"])
def test_depth_against_a_denser_brute_force(reference_results, principle):
    """0.002 deg placements, five points across the span of every CTP piece (on the
    boundary or inside it)."""
    result = reference_results[principle, "kinematic"]
    fit = fit_active_flank(result)
    span = CSToothSpan(float(np.hypot(*fit.flank.tip_point)))
    region = BruteForceRegion(result.model, result.profile, step_deg=0.002)
    for domain in result.domains:
        for piece in domain.pieces:
            points = piece.points[span.contains(np.hypot(*piece.points.T))]
            for point in points[np.linspace(0, len(points) - 1, 5).astype(int)]:
                # A point the brute force finds outside every placed tooth reads 0 there.
                expected = region.exit(point)[0]
                depth = max(fit.boundary.depth(point[None])[0], 0.0)
                assert depth == pytest.approx(expected, abs=AGREEMENT_MM), (domain.name,
                                                                             piece.segment)
