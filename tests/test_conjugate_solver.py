"""Meshing equations and the conjugate solver on the reference gear.

Independent references: finite differences of the FS -> CS transform (errata 4) for both
meshing equations, a dense brute-force sign-change scan, an own brentq re-solve of the meshing
equation for the CTP tangency check.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from strainwave.profiles import (DOMAINS, REFERENCE_GEAR, SEGMENTS, SolverParams,
                                 envelope_equation, kinematic_equation, meshing_equation, solve,
                                 to_cs_frame)

PRINCIPLES = ("exact", "approximate")
METHODS = ("kinematic", "envelope")
RESIDUAL = 1e-10
COMBOS = [(p, m) for p in PRINCIPLES for m in METHODS]


def all_roots_by_s(result):
    """{s: sorted [q, ...]} over both domains (breakpoints shared by two pieces count once)."""
    table: dict[float, set[float]] = {}
    for domain in result.domains:
        for piece in domain.pieces:
            for s, q in zip(piece.s, piece.q):
                table.setdefault(float(s), set()).add(float(q))
    return {s: sorted(qs) for s, qs in table.items()}


def domain_by_s(result, name, field="phi1"):
    table = {}
    for piece in result.domain(name).pieces:
        for s, value in zip(piece.s, getattr(piece, field)):
            table[float(s)] = float(value)
    return table


# --------------------------------------------------------------------------------------------
# The meshing equations themselves, against finite differences of the transform


@pytest.mark.parametrize("principle", PRINCIPLES)
def test_meshing_equations_match_finite_differences_of_transform(reference_results, principle):
    result = reference_results[(principle, "kinematic")]
    model, profile = result.model, result.profile
    rng = np.random.default_rng(1)
    h_q, h_s = 1e-6, 1e-6
    for segment in SEGMENTS:
        lo, hi = profile.segment_range(segment)
        s = rng.uniform(lo + 1e-4, hi - 1e-4, 20)
        q = rng.uniform(-1.2, 0.3, 20)
        sample = profile.evaluate(s)
        kin = model.kinematics(q)

        def r2(s_, q_):
            return to_cs_frame(model.kinematics(q_), profile.point(s_))

        dq = (r2(s, q + h_q) - r2(s, q - h_q)) / (2 * h_q)
        ds = (r2(s + h_s, q) - r2(s - h_s, q)) / (2 * h_s)
        c, si = np.cos(kin.beta), np.sin(kin.beta)
        n2 = np.c_[c * sample.normal[:, 0] - si * sample.normal[:, 1],
                   si * sample.normal[:, 0] + c * sample.normal[:, 1]]
        kinematic_fd = np.einsum("ij,ij->i", n2, dq) / kin.dphi
        envelope_fd = (ds[:, 0] * dq[:, 1] - dq[:, 0] * ds[:, 1]) / kin.dphi
        kinematic = kinematic_equation(sample.point, sample.normal, kin)
        envelope = envelope_equation(sample.point, sample.tangent, kin)
        assert np.abs(kinematic).max() > 1e-3            # not trivially zero
        np.testing.assert_allclose(kinematic, kinematic_fd, atol=2e-8)
        np.testing.assert_allclose(envelope, envelope_fd, atol=2e-8)
    with pytest.raises(ValueError, match="method"):
        meshing_equation("bogus", sample.point, sample.normal, sample.tangent, kin)


def test_find_roots_on_known_functions():
    """Rows: a root on a grid point, a root between grid points, two roots, none."""
    from strainwave.profiles import find_roots
    q_grid = np.linspace(-1.0, 1.0, 21)
    funcs = [lambda q: q - 0.2,                 # 0.2 is (to rounding) a grid point
             lambda q: np.sin(3 * (q - 0.0333)),
             lambda q: q**2 - 0.3,
             lambda q: q**2 + 1.0]

    def f_pairs(rows, q):
        return np.array([funcs[r](x) for r, x in zip(rows, q)])

    grid = np.array([f(q_grid) for f in funcs])
    grid[0, 12] = 0.0                           # make it an exact zero on the grid
    rows, roots, converged = find_roots(grid, q_grid, f_pairs, 1e-14)
    assert list(rows) == [0, 1, 2, 2] and np.all(converged)
    np.testing.assert_allclose(roots, [q_grid[12], 0.0333, -math.sqrt(0.3), math.sqrt(0.3)],
                               rtol=0, atol=1e-14)


# --------------------------------------------------------------------------------------------
# Residuals and agreement of the two methods


@pytest.mark.parametrize("principle,method", COMBOS)
def test_reported_roots_have_small_residual(reference_results, principle, method):
    result = reference_results[(principle, method)]
    assert result.success, result.message
    assert result.max_residual < RESIDUAL
    profile, model = result.profile, result.model
    count = 0
    for domain in result.domains:
        for piece in domain.pieces:
            sample = profile.evaluate(piece.s)
            kin = model.kinematics(piece.q)
            own_k = np.abs(kinematic_equation(sample.point, sample.normal, kin))
            own_e = np.abs(envelope_equation(sample.point, sample.tangent, kin))
            assert own_k.max() < RESIDUAL and own_e.max() < RESIDUAL
            np.testing.assert_allclose(piece.residual, own_k if method == "kinematic" else own_e,
                                       atol=1e-15)
            assert np.all(piece.residual <= result.max_residual)
            # The reported CTP points and normals are the transformed FS points and normals.
            np.testing.assert_allclose(piece.points, to_cs_frame(kin, sample.point), atol=1e-12)
            c, s = np.cos(kin.beta), np.sin(kin.beta)
            n = sample.normal
            np.testing.assert_allclose(piece.normals, np.c_[c * n[:, 0] - s * n[:, 1],
                                                            s * n[:, 0] + c * n[:, 1]],
                                       atol=1e-14)
            np.testing.assert_allclose(piece.wave_generator_angle, 160 / 162 * kin.phi,
                                       atol=1e-15)
            if principle == "exact":
                np.testing.assert_array_equal(piece.phi1, piece.q)
            lo, hi = profile.segment_range(piece.segment)
            assert np.all((piece.s >= lo) & (piece.s <= hi))
            count += piece.size
    assert count == 2 * result.s.size + 4        # B and C are shared by two pieces, twice


@pytest.mark.parametrize("principle", PRINCIPLES)
def test_envelope_and_kinematic_roots_agree(reference_results, principle):
    kin_result = reference_results[(principle, "kinematic")]
    env_result = reference_results[(principle, "envelope")]
    for name in DOMAINS:
        for segment in SEGMENTS:
            a, b = kin_result.piece(name, segment), env_result.piece(name, segment)
            np.testing.assert_array_equal(a.s, b.s)
            np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-9)
            np.testing.assert_allclose(a.points, b.points, rtol=0, atol=1e-9)


# --------------------------------------------------------------------------------------------
# Root counts: dual conjugation, none missed, none duplicated


@pytest.mark.parametrize("principle,method", COMBOS)
def test_every_sample_has_two_conjugate_angles(reference_results, principle, method):
    result = reference_results[(principle, method)]
    assert result.root_count_histogram == {2: result.solver.profile_samples}
    assert result.s.size == 1200
    for s, qs in all_roots_by_s(result).items():
        assert len(qs) == 2, s
        assert qs[1] - qs[0] > 1e-3                    # two distinct angles, not a duplicate


@pytest.mark.parametrize("principle", PRINCIPLES)
def test_refining_the_angle_grid_changes_nothing(reference_results, principle):
    coarse = reference_results[(principle, "kinematic")]
    fine = solve(REFERENCE_GEAR, principle, "kinematic",
                 dataclasses.replace(SolverParams(), angle_grid_points=4 * 2880 + 1))
    assert fine.root_count_histogram == coarse.root_count_histogram == {2: 1200}
    np.testing.assert_array_equal(fine.roots_per_s, coarse.roots_per_s)
    for name in DOMAINS:
        for segment in SEGMENTS:
            np.testing.assert_allclose(fine.piece(name, segment).q,
                                       coarse.piece(name, segment).q, rtol=0, atol=1e-11)


@pytest.mark.parametrize("principle", PRINCIPLES)
def test_roots_match_brute_force_scan(reference_results, principle):
    """A dense sign-change scan (half a turn, 2e5 points) finds the same roots."""
    result = reference_results[(principle, "kinematic")]
    profile, model = result.profile, result.model
    grid = np.linspace(-math.pi / 2, math.pi / 2, 200_001)[:-1]
    spacing = grid[1] - grid[0]
    kin = model.kinematics(grid)
    table = all_roots_by_s(result)
    picks = [0.0]
    for segment in SEGMENTS:
        lo, hi = profile.segment_range(segment)
        picks += [s for s in result.s if lo < s < hi][::37][:4]
    picks.append(float(result.s[-1]))
    for s in picks:
        f = kinematic_equation(profile.point(s), profile.normal(s), kin)
        assert not np.any(f == 0)
        changes = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
        # The wrap from +90 to -90 deg is the same point on the next half turn.
        scanned = grid[changes] + spacing / 2
        found = table[float(s)]
        assert len(scanned) == len(found) == 2, (s, scanned, found)
        np.testing.assert_allclose(found, scanned, rtol=0, atol=spacing)


# --------------------------------------------------------------------------------------------
# Domains


@pytest.mark.parametrize("principle,method", COMBOS)
def test_domains_have_three_populated_pieces(reference_results, principle, method):
    result = reference_results[(principle, method)]
    assert [d.name for d in result.domains] == ["CED-1", "CED-2"]
    for domain in result.domains:
        assert [p.segment for p in domain.pieces] == list(SEGMENTS)
        for piece in domain.pieces:
            assert piece.size >= 50, (domain.name, piece.segment, piece.size)
            assert np.all(np.diff(piece.s) > 0)


@pytest.mark.parametrize("principle,method", COMBOS)
def test_ced1_is_nearer_the_major_axis(reference_results, principle, method):
    result = reference_results[(principle, method)]
    ced1, ced2 = domain_by_s(result, "CED-1"), domain_by_s(result, "CED-2")
    assert ced1.keys() == ced2.keys()
    assert len(ced1) == result.s.size
    for s in ced1:
        assert abs(ced1[s]) < abs(ced2[s]), s


def test_right_flank_meshes_before_the_major_axis(reference_results):
    """Convention of the solver docstring: the right flank's conjugate angles are (nearly all)
    negative; the two domains are separated (continuous branches of roots)."""
    result = reference_results[("exact", "kinematic")]
    for name in DOMAINS:
        for piece in result.domain(name).pieces:
            assert np.all(piece.phi1 < math.radians(0.5))
            assert np.abs(np.diff(piece.phi1)).max() < math.radians(0.5)


# --------------------------------------------------------------------------------------------
# The CTP envelops the FS profile


def _own_root(model, profile, s, q0, width=2e-3):
    def f(q):
        return float(kinematic_equation(profile.point(s), profile.normal(s),
                                        model.kinematics(np.array(q))))

    a, b = q0 - width, q0 + width
    assert f(a) * f(b) < 0
    return brentq(f, a, b, xtol=1e-15, rtol=1e-15, maxiter=200)


@pytest.mark.parametrize("principle", PRINCIPLES)
def test_ctp_is_tangent_to_the_enveloped_fs_profile(reference_results, principle):
    result = reference_results[(principle, "kinematic")]
    profile, model = result.profile, result.model
    h = 1e-6
    checked = 0
    for domain in result.domains:
        for piece in domain.pieces:
            inner = np.nonzero((piece.s > piece.s[0] + 1e-4) & (piece.s < piece.s[-1] - 1e-4))[0]
            for i in inner[np.linspace(0, inner.size - 1, 5).astype(int)]:
                s, q = float(piece.s[i]), float(piece.q[i])
                assert _own_root(model, profile, s, q) == pytest.approx(q, abs=1e-12)
                ends = []
                for s_ in (s - h, s + h):
                    q_ = _own_root(model, profile, s_, q)
                    ends.append(to_cs_frame(model.kinematics(np.array([q_])),
                                            profile.point(np.array([s_])))[0])
                ctp_tangent = (ends[1] - ends[0]) / (2 * h)
                speed = float(np.hypot(*ctp_tangent))
                if speed < 1e-2:            # near a cusp of the envelope the direction is lost
                    continue
                kin = model.kinematics(np.array(q))
                t1 = profile.tangent(s)
                fs_tangent = np.array([math.cos(kin.beta) * t1[0] - math.sin(kin.beta) * t1[1],
                                       math.sin(kin.beta) * t1[0] + math.cos(kin.beta) * t1[1]])
                cross = ctp_tangent[0] * fs_tangent[1] - ctp_tangent[1] * fs_tangent[0]
                assert abs(math.asin(cross / speed)) < 1e-6, (domain.name, piece.segment, s)
                # The CTP normal reported by the solver is perpendicular to the CTP.
                assert abs(ctp_tangent @ piece.normals[i]) / speed < 1e-6
                checked += 1
    assert checked >= 25


# --------------------------------------------------------------------------------------------
# Paper claims


def test_exact_and_approximate_domains_differ(reference_results):
    """The approximate principle shrinks CED-2 noticeably; the tangent piece changes most."""
    exact = reference_results[("exact", "kinematic")]
    approx = reference_results[("approximate", "kinematic")]

    def span(result, segment=None):
        pieces = (result.domain("CED-2").pieces if segment is None
                  else [result.piece("CED-2", segment)])
        phi1 = np.concatenate([p.phi1 for p in pieces])
        return math.degrees(phi1.max() - phi1.min())

    assert span(exact) - span(approx) > 0.5                           # degrees
    relative = {seg: (span(exact, seg) - span(approx, seg)) / span(exact, seg)
                for seg in SEGMENTS}
    assert all(r > 0 for r in relative.values()), relative
    assert max(relative, key=relative.get) == "tangent"
    e2, a2 = domain_by_s(exact, "CED-2"), domain_by_s(approx, "CED-2")
    assert max(abs(e2[s] - a2[s]) for s in e2) > math.radians(0.3)


def test_solver_rejects_unknown_principle():
    from strainwave.profiles import DesignError
    with pytest.raises(DesignError, match="principle"):
        solve(REFERENCE_GEAR, principle="bogus")


# --------------------------------------------------------------------------------------------
# Circle fits and the synthesised CS flank (strainwave.profiles.fitting)


def _arc(center, radius, start, stop, n):
    t = np.linspace(start, stop, n)
    return np.c_[center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)], t


@pytest.mark.parametrize("center,radius,start,stop", [
    ((3.0, -2.0), 5.0, 0.1, 0.5),
    ((-0.43, 25.6), 0.62, 1.0, 1.0 + math.radians(17)),        # CTP-like: far, short arc
    ((0.0, 0.0), 1e-3, -3.0, 3.0),
])
def test_fit_circle_recovers_exact_circle(center, radius, start, stop):
    from strainwave.profiles.fitting import fit_circle
    points, _ = _arc(center, radius, start, stop, 60)
    fit = fit_circle(points)
    np.testing.assert_allclose(fit.center, center, rtol=0, atol=1e-9)
    assert fit.radius == pytest.approx(radius, abs=1e-9)
    assert fit.rms_um < 1e-6 and fit.max_um < 1e-6


def test_fit_circle_noisy_points():
    from strainwave.profiles.fitting import fit_circle
    rng = np.random.default_rng(7)
    sigma = 1e-3                                                  # 1 um radial noise
    center, radius = np.array([0.5, 24.0]), 0.6
    _, t = _arc(center, radius, 0.2, 0.2 + math.pi / 2, 400)
    r = radius + rng.normal(0.0, sigma, t.size)
    points = np.c_[center[0] + r * np.cos(t), center[1] + r * np.sin(t)]
    fit = fit_circle(points)
    assert fit.rms_um == pytest.approx(sigma * 1e3, rel=0.15)
    np.testing.assert_allclose(fit.center, center, atol=5e-4)
    assert fit.radius == pytest.approx(radius, abs=5e-4)
    # Residuals are the signed radial distances of the fitted circle ...
    own = (np.hypot(*(points - fit.center).T) - fit.radius) * 1e3
    np.testing.assert_allclose(fit.residual_um, own, atol=1e-9)
    # ... and the fit is a least-squares minimum: every perturbation makes it worse.
    def cost(c, rad):
        return np.sum((np.hypot(*(points - c).T) - rad) ** 2)
    best = cost(fit.center, fit.radius)
    for dc in ([1e-5, 0], [-1e-5, 0], [0, 1e-5], [0, -1e-5]):
        assert cost(fit.center + dc, fit.radius) > best
    assert cost(fit.center, fit.radius + 1e-5) > best
    assert cost(fit.center, fit.radius - 1e-5) > best


def test_fit_circle_is_geometric_least_squares_for_large_noise():
    """With large noise on a short arc the algebraic (Kasa) fit is biased; the fit must be the
    minimum of the squared radial distances, found here by an own Gauss-Newton iteration."""
    from strainwave.profiles.fitting import fit_circle
    rng = np.random.default_rng(11)
    center, radius = np.array([0.0, 25.0]), 0.6
    t = np.linspace(1.0, 1.0 + math.radians(40), 200)
    r = radius + rng.normal(0.0, 0.02, t.size)
    points = np.c_[center[0] + r * np.cos(t), center[1] + r * np.sin(t)]
    fit = fit_circle(points)
    origin = points.mean(axis=0)
    local = points - origin
    design = np.c_[2 * local, np.ones(t.size)]
    (cx, cy, c), *_ = np.linalg.lstsq(design, (local**2).sum(axis=1), rcond=None)
    kasa = np.array([cx, cy, math.sqrt(c + cx * cx + cy * cy)])
    p = kasa.copy()
    for _ in range(200):
        rel = local - p[:2]
        dist = np.hypot(*rel.T)
        jac = np.c_[-rel / dist[:, None], -np.ones(t.size)]
        step = np.linalg.lstsq(jac, -(dist - p[2]), rcond=None)[0]
        p = p + step
        if np.abs(step).max() < 1e-15:
            break
    assert np.abs(jac.T @ (dist - p[2])).max() < 1e-12            # own optimum converged
    assert np.abs(kasa - p).max() > 1e-5                           # Kasa is not the optimum
    np.testing.assert_allclose(fit.center, p[:2] + origin, rtol=0, atol=1e-7)
    assert fit.radius == pytest.approx(p[2], abs=1e-7)


def test_fit_circle_needs_three_points():
    from strainwave.profiles import DesignError
    from strainwave.profiles.fitting import fit_circle
    with pytest.raises(DesignError):
        fit_circle(np.zeros((2, 2)))


def test_synthesised_cs_flank(reference_results):
    from strainwave.profiles.fitting import synthesize_cs_flank
    result = reference_results[("exact", "kinematic")]
    flank = synthesize_cs_flank(result)
    assert flank.concave.rms_um < 1.0 and flank.convex.rms_um < 1.0
    # The CED-1 CTP of the FS common tangent lies on the synthesised flank (1 um).
    tangent_ctp = result.piece("CED-1", "tangent").points
    assert np.abs(flank.signed_distance(tangent_ctp)).max() < 1e-3
    # The fitted arcs do fit their pieces: CTP points within a few um of the flank.
    assert np.abs(flank.signed_distance(result.piece("CED-1", "convex").points)).max() < 3e-3
    # Geometry of the flank: the common tangent touches both fitted circles.
    direction = flank.tangent_end - flank.tangent_start
    direction = direction / np.hypot(*direction)
    for circle, foot in ((flank.concave, flank.tangent_start), (flank.convex, flank.tangent_end)):
        assert np.hypot(*(foot - circle.center)) == pytest.approx(circle.radius, abs=1e-12)
        assert abs((foot - circle.center) @ direction) < 1e-12
    assert np.hypot(*(flank.root_point - flank.concave.center)) == pytest.approx(
        flank.concave.radius, abs=1e-12)
    assert np.hypot(*(flank.tip_point - flank.convex.center)) == pytest.approx(
        flank.convex.radius, abs=1e-12)
    # Root farther from the gear centre than the tip; distance sign: + into the tooth space.
    assert np.hypot(*flank.root_point) > np.hypot(*flank.tip_point)
    middle = 0.5 * (flank.tangent_start + flank.tangent_end)
    for step in (1e-3, -1e-3):
        moved = middle + step * flank.space_normal
        assert float(flank.signed_distance(moved)[0]) == pytest.approx(step, abs=1e-12)
