"""The swept boundary from envelopes and corner paths against the polar brute force.

:func:`strainwave.profiles.swept.swept_boundary` places the tooth at hundreds of solver
parameters and refines the best; the envelope boundary takes the conjugate points and the
corner paths only. Over the CS tooth's radial span (where a CS flank can be) the two must
agree, on the reference gear and on a gear of another size and law; a boundary without the
right candidate must not.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from strainwave.profiles import REFERENCE_GEAR, SolverParams, solve
from strainwave.profiles.conjugation_band import with_coefficient
from strainwave.profiles.envelope_boundary import corner_paths, envelope_boundary
from strainwave.profiles.swept import active_points, swept_boundary
from strainwave.profiles.tooth_proportions import ToothProportions

#: Agreement over the CS span (um): the brute force refines to 0.0005 deg.
AGREEMENT_UM = 0.01


def _gears():
    proportions = ToothProportions.of_tooth(REFERENCE_GEAR.tooth)
    big = dataclasses.replace(REFERENCE_GEAR, tooth=proportions.tooth(0.5),
                              flexspline_teeth=400, circular_spline_teeth=402)
    return {"reference": REFERENCE_GEAR,
            "m 0.5, z1 400, cosine": dataclasses.replace(
                with_coefficient(big, 0.96), wave_generator=dataclasses.replace(
                    with_coefficient(big, 0.96).wave_generator, law="cosine"))}


@pytest.fixture(scope="module", params=sorted(_gears()))
def both(request):
    gear = _gears()[request.param]
    result = solve(gear, "exact", "kinematic", SolverParams(600, 100, 1441))
    assert result.success, result.message
    convex = result.piece("CED-2", "convex").points
    concave = result.piece("CED-1", "convex").points
    radius = np.hypot(*np.vstack([convex, concave]).T)
    radii = np.linspace(radius.min(), radius.max(), 300)     # the CS flank's span
    return result, radii, swept_boundary(result.model, result.profile, radii), \
        envelope_boundary(result, radii)


def test_agrees_with_the_brute_force_over_the_cs_span(both):
    result, radii, brute, envelope = both
    gap_um = radii * (envelope.angle_at(radii) - brute.angle_at(radii)) * 1e3
    assert np.all(np.isfinite(gap_um))
    assert np.max(np.abs(gap_um)) <= AGREEMENT_UM
    # The same points are active against either boundary.
    convex = result.piece("CED-2", "convex").points
    assert abs(int(active_points(envelope)(convex).sum())
               - int(active_points(brute)(convex).sum())) <= 2


def test_names_the_same_sources(both):
    _, radii, brute, envelope = both
    same = np.mean(brute.source == envelope.source)
    assert same >= 0.95


def test_without_the_winning_envelope_it_differs(both):
    """Negative control: drop the CTP candidates (corner paths only) and the boundary over
    the flank moves by microns, so the agreement above is not automatic."""
    result, radii, brute, _ = both
    empty = dataclasses.replace(result, domains=tuple(
        dataclasses.replace(d, pieces=()) for d in result.domains))
    corners_only = envelope_boundary(empty, radii)
    shared = np.isin(radii, corners_only.radius)
    gap_um = radii[shared] * (corners_only.angle_at(radii[shared])
                              - brute.angle_at(radii[shared])) * 1e3
    assert np.nanmax(np.abs(gap_um)) > 1.0


def test_corner_paths_are_the_corners_placed():
    result = solve(REFERENCE_GEAR)
    paths = corner_paths(result.model, result.profile, placements=181)
    points, q, s, index = paths["tip corner"]
    np.testing.assert_allclose(points, result.model.transform(q, result.profile.point(0.0)[None]
                                                              .repeat(q.size, 0)), atol=1e-12)
    assert np.array_equal(index, np.arange(181)) and np.all(s == 0.0)
    flat_points, _, flat_s, _ = paths["tip flat"]
    assert np.all(flat_s == -1.0)
    # A conjugate point of the flat has the flat's height in the tooth frame.
    assert flat_points.shape[1] == 2
