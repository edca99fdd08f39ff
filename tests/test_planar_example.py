"""Example 1 (Section 4.1) against the paper's own formulas, finite differences and CasADi AD."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import root

from nfgen.peers.casadi_peer import casadi_function, jacobian_function
from nfgen.pipeline import build_problem
from nfgen.spec import load_spec
from nfgen.symbolic import inline
from support import ROOT, manifest_of, sample_domain

#: The spec's constants as nfgen reports them (the manifest's paper block), not copied here.
PAPER = manifest_of(ROOT / "generated" / "planar")["paper"]
L = np.array(PAPER["l"])
K = PAPER["k"]
RHO = np.array(PAPER["rho"])                  # rho_1 .. rho_4 of the four gaps
ALPHA = PAPER["alpha"]                        # the half-angles of the field of view
SCALE = np.array([0.5, 0.8, 0.4])


@pytest.fixture(scope="module")
def problem():
    return build_problem(load_spec(ROOT / "specs" / "planar.yaml"))


def central_difference(f, q, h=1e-6):
    cols = [(np.atleast_1d(f(q + h * e)) - np.atleast_1d(f(q - h * e))) / (2 * h) for e in np.eye(q.size)]
    return np.array(cols).T


def test_camera_map_is_eq_17(planar_py, rng):
    for q in sample_domain(planar_py, 50, rng, SCALE):
        tx, ty, th = q
        expected = (tx + L * np.cos(th)) / (ty + L * np.sin(th))
        np.testing.assert_allclose(planar_py.camera_map(q), expected, rtol=1e-14, atol=1e-15)


def test_camera_jacobian_against_finite_differences(planar_py, rng):
    for q in sample_domain(planar_py, 50, rng, SCALE):
        np.testing.assert_allclose(planar_py.camera_jacobian(q), central_difference(planar_py.camera_map, q),
                                   rtol=1e-7, atol=1e-8)


def test_camera_jacobian_against_casadi_ad(planar_py, problem, rng):
    c = casadi_function("c", [("q", problem.geometry.q)], list(problem.geometry.camera_map))
    jac = jacobian_function(c)
    for q in sample_domain(planar_py, 50, rng, SCALE):
        np.testing.assert_allclose(planar_py.camera_jacobian(q), np.array(jac(q)), rtol=1e-12, atol=1e-14)


def test_jacobian_determinant_is_the_closed_form_of_section_4_1_2(planar_py, rng):
    """|Dc(q)| = v(H) (l1-l2)(l2-l3)(l3-l1) / prod_i (T_y + l_i sin theta)^2, Section 4.1.2 (iii)."""
    l1, l2, l3 = L
    for q in sample_domain(planar_py, 100, rng, SCALE):
        tx, ty, th = q
        v = ty * np.cos(th) - tx * np.sin(th)
        closed = v * (l1 - l2) * (l2 - l3) * (l3 - l1) / np.prod((ty + L * np.sin(th)) ** 2)
        assert np.linalg.det(planar_py.camera_jacobian(q)) == pytest.approx(closed, rel=1e-10)
        assert closed != 0


def test_nf_gradient_against_finite_differences(planar_py, rng):
    for q in sample_domain(planar_py, 50, rng, SCALE):
        np.testing.assert_allclose(planar_py.nf_gradient(q), central_difference(planar_py.nf, q)[0],
                                   rtol=1e-6, atol=1e-8)


def test_nf_gradient_against_casadi_ad(planar_py, problem, rng):
    """CasADi differentiates phi = phi~ o c as one expression; nfgen composes Dc^T Dphi~^T."""
    model = problem.model
    phi_z = inline(model.nf, model.model_bindings)
    phi_q = phi_z.xreplace(dict(zip(model.z, problem.geometry.camera_map)))
    grad = jacobian_function(casadi_function("phi", [("q", problem.geometry.q)], [phi_q]))
    for q in sample_domain(planar_py, 50, rng, SCALE):
        np.testing.assert_allclose(planar_py.nf_gradient(q), np.array(grad(q)).ravel(), rtol=1e-10, atol=1e-13)


def test_model_nf_gradient_against_finite_differences(planar_py, rng):
    for q in sample_domain(planar_py, 30, rng, SCALE):
        z = planar_py.model_map(q)
        np.testing.assert_allclose(planar_py.model_nf_gradient(z), central_difference(planar_py.model_nf, z)[0],
                                   rtol=1e-6, atol=1e-8)


def test_nf_is_the_paper_eq_21(planar_py, rng):
    """The stable form s/(s^k+Pi)^(1/k) equals (21) written as the paper does, where (21) is finite."""
    k, rho, y_min, y_max = K, RHO, np.tan(ALPHA[0]), np.tan(ALPHA[1])
    y_goal = planar_py.camera_map(planar_py.Q_GOAL)
    for q in sample_domain(planar_py, 50, rng, SCALE):
        y = planar_py.camera_map(q)
        ends = np.concatenate([[y_min], y, [y_max]])
        phi_bar = np.sum((y - y_goal) ** 2) ** k / np.prod(np.diff(ends) ** 2 - rho ** 2)
        paper = phi_bar ** (1 / k) / (1 + phi_bar) ** (1 / k)
        assert planar_py.nf(q) == pytest.approx(paper, rel=1e-12, abs=1e-300)


def test_goal_is_the_minimum(planar_py):
    goal = planar_py.Q_GOAL
    assert planar_py.in_domain(goal)
    assert planar_py.nf(goal) == 0.0
    np.testing.assert_array_equal(planar_py.nf_gradient(goal), 0.0)
    np.testing.assert_array_equal(planar_py.control(goal, np.zeros(3)), 0.0)


def test_nf_takes_values_in_unit_interval_on_d(planar_py, rng):
    values = np.array([planar_py.nf(q) for q in sample_domain(planar_py, 2000, rng, SCALE)])
    assert np.all(values >= 0) and np.all(values < 1)
    assert values.max() > 0.9  # the sample reaches close to the boundary


def boundary_point(module, q_in, direction):
    """Bisection along q_in + t*direction to the last point inside D (to double precision)."""
    lo, hi = 0.0, 1.0
    while module.in_domain(q_in + hi * direction):
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if module.in_domain(q_in + mid * direction) else (lo, mid)
    return q_in + lo * direction, np.linalg.norm((hi - lo) * direction)


def paper_nf_exact(y, y_goal, k=K, rho=tuple(RHO), alpha=tuple(ALPHA)):
    """(21) as the paper writes it, in 60-digit arithmetic (no rounding to speak of)."""
    import mpmath as mp

    mp.mp.dps = 60
    y = [mp.mpf(float(v)) for v in y]
    # the image edges as the doubles the generated code holds
    ends = [mp.mpf(np.tan(alpha[0])), *y, mp.mpf(np.tan(alpha[1]))]
    s = sum((a - mp.mpf(float(b))) ** 2 for a, b in zip(y, y_goal))
    prod = mp.mpf(1)
    for i in range(4):
        prod *= (ends[i + 1] - ends[i]) ** 2 - mp.mpf(rho[i]) ** 2
    phi_bar = s ** k / prod
    return float(phi_bar ** (mp.mpf(1) / k) / (1 + phi_bar) ** (mp.mpf(1) / k))


def test_nf_tends_to_one_at_the_collar_boundary_and_stays_finite(planar_py, rng):
    """Within 1e-12 of the boundary of D: phi is (21) to 1e-12, <= 1, and its gradient finite."""
    y_goal = planar_py.camera_map(planar_py.Q_GOAL)
    for q in sample_domain(planar_py, 100, rng, SCALE):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        qb, gap = boundary_point(planar_py, q, d)
        assert gap < 1e-12
        assert planar_py.in_domain(qb)
        phi = planar_py.nf(qb)
        assert phi <= 1.0
        assert phi == pytest.approx(paper_nf_exact(planar_py.camera_map(qb), y_goal), rel=1e-12)
        grad = planar_py.nf_gradient(qb)
        assert np.all(np.isfinite(grad)) and np.linalg.norm(grad) > 0
        assert np.isnan(planar_py.nf(qb + 1e-9 * d))  # just outside D


def test_model_nf_tends_to_one_at_each_collar(planar_py):
    """phi~ with one collar gap rho_i + eps, eps = 1e-4 .. 1e-12: equals (21) and tends to 1."""
    y_min, y_max = np.tan(ALPHA[0]), np.tan(ALPHA[1])
    z_goal = planar_py.Z_GOAL
    for i in range(4):
        gaps = []
        for eps in 10.0 ** -np.arange(4, 13):
            z = z_goal.copy()
            if i == 0:
                z[0] = y_min + RHO[0] + eps
            elif i == 3:
                z[2] = y_max - RHO[3] - eps
            else:
                z[i] = z[i - 1] + RHO[i] + eps
            phi = planar_py.model_nf(z)
            assert phi <= 1.0
            assert phi == pytest.approx(paper_nf_exact(z, z_goal), rel=1e-12)
            assert np.all(np.isfinite(planar_py.model_nf_gradient(z)))
            gaps.append(1 - phi)
        assert all(b < a for a, b in zip(gaps, gaps[1:]))  # monotone approach to 1
        assert 0 < gaps[-1] < 1e-2 * gaps[0]
        # once eps << s^k, 1 - phi~ = Pi / (k s^k) + ... is linear in the collar gap
        assert gaps[-1] / gaps[-2] == pytest.approx(0.1, rel=0.05)


def test_no_critical_point_but_the_goal(planar_py, rng):
    """Newton-type root finding of D_q phi from 60 random starts in D finds only q* in the interior.

    Roots on the boundary are not critical points of the NF on D: where two collars are active
    at once (a corner of I_rho), every term of DPi holds a vanishing factor and the gradient of
    (21) is 0 to rounding while phi = 1.  Those are told apart by phi < 0.999.
    """
    found = []
    for q0 in sample_domain(planar_py, 60, rng, SCALE):
        sol = root(planar_py.nf_gradient, q0, jac=lambda q: central_difference(planar_py.nf_gradient, q, 1e-7),
                   method="hybr", options={"xtol": 1e-13})
        if sol.success and planar_py.in_domain(sol.x) and np.linalg.norm(planar_py.nf_gradient(sol.x)) < 1e-9 \
                and planar_py.nf(sol.x) < 0.999:
            found.append(sol.x)
    assert len(found) >= 10
    for q in found:
        np.testing.assert_allclose(q, planar_py.Q_GOAL, atol=1e-6)


def test_gradient_flow_converges_from_random_starts(planar_py, rng):
    """The flow (12) from random starts stays in D and reaches q* (Proposition 1).

    The Hessian at q* has eigenvalues from about 2e-3 to 15, so the flow needs t ~ 1e4."""
    for q0 in sample_domain(planar_py, 6, rng, SCALE):
        sol = solve_ivp(lambda t, q: planar_py.gradient_step(q), (0, 2e4), q0, method="BDF", rtol=1e-6, atol=1e-10,
                        jac=lambda t, q: central_difference(planar_py.gradient_step, q, 1e-7))
        assert sol.status == 0
        assert all(planar_py.in_domain(q) for q in sol.y.T)
        assert planar_py.nf(sol.y[:, -1]) < 1e-10
        np.testing.assert_allclose(sol.y[:, -1], planar_py.Q_GOAL, atol=1e-4)


def test_control_is_eq_13(planar_py, rng):
    for q in sample_domain(planar_py, 20, rng, SCALE):
        qdot = rng.normal(size=3)
        np.testing.assert_allclose(planar_py.control(q, qdot), -planar_py.nf_gradient(q) - 1.0 * qdot, rtol=1e-13)
        np.testing.assert_allclose(planar_py.gradient_step(q), -planar_py.nf_gradient(q), rtol=1e-13)
