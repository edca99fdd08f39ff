"""Example 2 (Section 4.2): the camera map (24) of the Buehler pointer against an independent
numpy model of the spec, finite differences and CasADi AD, in Python and in the compiled C."""

import numpy as np
import pytest
import yaml

from nfgen.geometry.kinematics import chain_transform
from nfgen.peers.casadi_peer import casadi_function, jacobian_function
from nfgen.pipeline import build_problem
from nfgen.spec import load_spec, load_spec_text
from support import ROOT, camera_from_world, manifest_of, rotation, sample_domain, wrap

SPEC = yaml.safe_load((ROOT / "specs" / "buehler.yaml").read_text())
RHO, DELTA = SPEC["parameters"]["varrho"], SPEC["parameters"]["delta"]
SCALE = np.array([0.3, 0.3, 2.0])


def rot(axis, a):
    R = np.eye(4)
    R[:3, :3] = rotation(axis, a)
    return R


def trans_x(d):
    H = np.eye(4)
    H[0, 3] = d
    return H


#: The spec's constants as nfgen reports them (the manifest's paper block), not copied here.
PAPER = manifest_of(ROOT / "generated" / "buehler")["paper"]
A = np.array(PAPER["A"])
LIMITS = [lim for lim in PAPER["limits"]]
COLLARS = np.array(PAPER["rho"])
Y_MIN, Y_MAX = np.array(PAPER["y_min"]), np.array(PAPER["y_max"])
H_CW = camera_from_world(SPEC["camera"]["extrinsics"]["look_at"])


def pointer(q):
    """(r, v, n) in the camera frame: ^cH_w R_z(q1) T_x(delta) R_x(q2) R_z(q3)."""
    H = H_CW @ rot("z", q[0]) @ trans_x(DELTA) @ rot("x", q[1]) @ rot("z", q[2])
    return (H @ [0, 0, RHO, 1])[:3], H[:3, :3] @ [0, 1, 0], H[:3, :3] @ [0, 0, -1]


def reference_camera_map(q):
    """(24): image position pi(r) and the angle of D pi(r) v."""
    r, v, _ = pointer(q)
    a = A @ r
    y = a[:2] / a[2]
    d_pi = (A[:2] * a[2] - np.outer(a[:2], A[2])) / a[2] ** 2
    w = d_pi @ v
    return np.array([y[0], y[1], np.arctan2(w[1], w[0])])


def reference_in_domain(q):
    """D = c^-1(I_rho) within R x S^1: limits, depth, facing (23), collars (Section 4.2.3)."""
    r, _, n = pointer(q)
    within = all(lim is None or lim[0] < qj < lim[1] for qj, lim in zip(q, LIMITS))
    if not within or r[2] <= 0 or r @ n <= 0:
        return False
    y = reference_camera_map(q)
    return bool(np.all(Y_MIN + COLLARS < y[:2]) and np.all(y[:2] < Y_MAX - COLLARS))


def test_camera_map_is_eq_24(buehler, rng):
    py, c, _ = buehler
    for q in sample_domain(py, 200, rng, SCALE):
        expected = reference_camera_map(q)
        got = py.camera_map(q)
        np.testing.assert_allclose(got[:2], expected[:2], rtol=1e-12)
        assert abs(wrap(got[2] - expected[2])) < 1e-12
        assert -np.pi < got[2] <= np.pi
        rc, out = c.call("camera_map", q)
        assert rc == 0
        np.testing.assert_allclose(out, got, rtol=1e-12, atol=1e-13)


def test_in_domain_against_an_independent_check(buehler, rng):
    py, c, _ = buehler
    agree = inside = 0
    for _ in range(3000):
        q = np.array([0.0, -1.0, 0.0]) + rng.normal(size=3) * [0.6, 0.6, 3.0]
        expected = reference_in_domain(q)
        assert py.in_domain(q) == expected, q
        assert c.call("in_domain", q)[0] == int(expected)
        inside += expected
        agree += 1
    assert 300 < inside < 2700  # both sides are exercised


def test_camera_jacobian_against_finite_differences_and_casadi(buehler, rng):
    py, c, _ = buehler
    problem = build_problem(load_spec(ROOT / "specs" / "buehler.yaml"))
    jac = jacobian_function(casadi_function("c", [("q", problem.geometry.q)], list(problem.geometry.camera_map)))
    h = 1e-6
    for q in sample_domain(py, 100, rng, SCALE):
        J = py.camera_jacobian(q)
        fd = np.array([reference_camera_map(q + h * e) - reference_camera_map(q - h * e) for e in np.eye(3)]).T / (2 * h)
        fd[2] = np.array([wrap(reference_camera_map(q + h * e)[2] - reference_camera_map(q - h * e)[2])
                          for e in np.eye(3)]) / (2 * h)
        np.testing.assert_allclose(J, fd, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(J, np.array(jac(q)), rtol=1e-11, atol=1e-11)
        rc, out = c.call("camera_jacobian", q)
        assert rc == 0
        np.testing.assert_allclose(out, J, rtol=1e-12, atol=1e-12)
        assert abs(np.linalg.det(J)) > 1.0  # c is a local diffeomorphism on D


def test_orientation_across_the_pi_cut(buehler):
    """Turning the wrist carries the image angle across +-pi: the value wraps, the Jacobian and the
    NF and its gradient are continuous."""
    py, c, _ = buehler
    q = np.array(py.Q_GOAL)
    q3 = np.linspace(-np.pi, np.pi, 20001)
    theta = np.array([py.camera_map([q[0], q[1], t])[2] for t in q3])
    jumps = np.nonzero(np.abs(np.diff(theta)) > np.pi)[0]
    assert len(jumps) == 1
    i = jumps[0]
    before, after = np.array([q[0], q[1], q3[i]]), np.array([q[0], q[1], q3[i + 1]])
    assert abs(wrap(py.camera_map(after)[2] - py.camera_map(before)[2])) < 1e-3
    np.testing.assert_allclose(py.camera_jacobian(after), py.camera_jacobian(before), rtol=1e-3, atol=1e-3)
    step = after - before
    assert py.nf(after) - py.nf(before) == pytest.approx(py.nf_gradient(before) @ step, abs=1e-7)
    # Lipschitz across the cut with the size of the Hessian (about 0.2), no jump
    assert np.linalg.norm(py.nf_gradient(after) - py.nf_gradient(before)) < 1.0 * np.linalg.norm(step)
    for qq in (before, after):
        np.testing.assert_allclose(c.call("nf_gradient", qq)[1], py.nf_gradient(qq), rtol=1e-12, atol=1e-15)
    # unwrapped inputs: a full turn of the wrist changes nothing
    np.testing.assert_allclose(py.nf_gradient(q + [0, 0, 2 * np.pi * 5]), py.nf_gradient(q), rtol=1e-9, atol=1e-13)


def test_tip_on_a_sphere_without_shoulder_offset():
    """For delta = 0 the tip moves on the sphere of radius varrho (Appendix B), and the tip
    normal depends on (q1, q2) only."""
    text = (ROOT / "specs" / "buehler.yaml").read_text().replace("delta: 0.02", "delta: 0.0")
    spec = load_spec_text(text)
    import sympy as sp

    q = sp.symbols("a b c", real=True)
    H = chain_transform(spec.configuration.transforms, dict(zip(spec.configuration.joints, q)))
    tip = H * sp.Matrix([0, 0, RHO, 1])
    f = sp.lambdify(q, [tip[0], tip[1], tip[2], *(H[:3, :3] * sp.Matrix([0, 0, -1]))])
    rng = np.random.default_rng(1)
    for a, b, c3 in rng.uniform(-3, 3, (50, 3)):
        x = np.array(f(a, b, c3), dtype=float)
        assert np.linalg.norm(x[:3]) == pytest.approx(RHO, rel=1e-14)
        np.testing.assert_allclose(x[3:], np.array(f(a, b, c3 + 1.0), dtype=float)[3:], atol=1e-14)


def test_manifest_paper_block(buehler):
    _, _, manifest = buehler
    p = manifest["paper"]
    cam = SPEC["camera"]
    i = cam["intrinsics"]
    assert p["n"] == 2 and p["m"] == 1
    np.testing.assert_allclose(p["A"], [[i["fx"], i["skew"], i["cx"]], [0, i["fy"], i["cy"]], [0, 0, 1]])
    assert p["y_min"] == cam["fov"]["y_min"] and p["y_max"] == cam["fov"]["y_max"]
    assert p["rho"] == SPEC["model_space"]["collars"] and p["kappa"] == SPEC["model_space"]["kappa"]
    np.testing.assert_allclose(p["z_goal"] + p["zeta_goal"], [0, 0, 0], atol=2)  # goal near the image centre
    # the half-angles of the field of view from the principal point to each image edge
    edges = [(cam["fov"]["y_min"][0] - i["cx"]) / i["fx"], (cam["fov"]["y_max"][0] - i["cx"]) / i["fx"],
             (cam["fov"]["y_min"][1] - i["cy"]) / i["fy"], (cam["fov"]["y_max"][1] - i["cy"]) / i["fy"]]
    np.testing.assert_allclose(np.tan(p["alpha"]), edges, rtol=1e-12)
    assert p["q_goal"] == SPEC["goal"]["q"]
    assert SPEC["controller"]["Kd"] == "critical" and p["Kd_rule"]["damping_ratio"] == 1.0
    assert np.allclose(p["Kd"], np.transpose(p["Kd"]), rtol=0, atol=0) and np.all(np.linalg.eigvalsh(p["Kd"]) > 0)


def test_damped_second_order_closed_loop_keeps_the_pointer_in_view(buehler, rng):
    """(11) with M = I and the spec's gravity under (13) with its compensation: from rest anywhere
    in D the energy (14) decreases, the pointer stays in view and reaches the goal (Proposition
    2).  (tests/test_dynamics.py closes the loop around the arm's own M, C and g.)"""
    from scipy.integrate import solve_ivp

    py, _, _ = buehler
    kp = SPEC["controller"]["Kp"]
    for q0 in sample_domain(py, 5, rng, SCALE):
        def rhs(t, x):
            return np.concatenate([x[3:], py.control(x[:3], x[3:]) - py.gravity_torque(x[:3])])

        sol = solve_ivp(rhs, (0, 400), np.concatenate([q0, np.zeros(3)]), method="RK45", rtol=1e-8, atol=1e-10,
                        max_step=0.5)
        assert sol.status == 0
        energy = [kp * py.nf(x[:3]) + 0.5 * x[3:] @ x[3:] for x in sol.y.T]
        assert all(py.in_domain(x[:3]) for x in sol.y.T)
        assert all(b <= a + 1e-9 for a, b in zip(energy, energy[1:]))
        assert py.nf(sol.y[:3, -1]) < 1e-6


def test_goal_hessian_in_the_manifest_against_finite_differences(buehler):
    """The eigenvalues of Hess phi(q*) that the ill-conditioning warning reads (Dm^T Hess phi~ Dm)."""
    py, _, manifest = buehler
    h = 1e-6
    H = np.array([(py.nf_gradient(py.Q_GOAL + h * e) - py.nf_gradient(py.Q_GOAL - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(manifest["paper"]["goal_hessian_eigenvalues"], np.linalg.eigvalsh((H + H.T) / 2),
                               rtol=1e-6)
