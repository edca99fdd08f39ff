"""Example 3 (Section 4.3) and the PUMA 560 of Section 5.3: f and f^-1 (33), the inverse camera
map c^-1 (Section 4.3.2), and the NF through D_q(f o h) = Df Dh, in Python and in the compiled C.

`spatial` has N = 4 points on a free body, `puma560` N = 8 points on a plate carried by the arm.
"""

import functools
import itertools
import json

import numpy as np
import pytest
import yaml

from nfgen.geometry.features import smallest_enclosing_circle
from nfgen.peers.casadi_peer import casadi_function, jacobian_function
from nfgen.pipeline import build_problem
from nfgen.spec import load_spec
from support import (ROOT, limit_terms, nf_with_limits, CModule, camera_from_world, compile_shared, load_python, manifest_of, sample_domain,
                     wrap)
from support import rotation as rot

NAMES = ["spatial", "puma560"]
#: Standard deviation of the samples of D around the goal (metres and radians for the free
#: body, radians for the joints).
SCALE = {"spatial": 0.15, "puma560": 0.15}


@pytest.fixture(scope="module", params=NAMES)
def example(request, build_dir):
    name = request.param
    directory = ROOT / "generated" / name
    manifest = manifest_of(directory)
    py = load_python(directory / f"{name}.py", f"{name}_example3")
    c = CModule(compile_shared(directory / f"{name}.c", build_dir), manifest)
    return name, py, c, manifest


_PROBLEMS = {}


def problem_of(name):
    if name not in _PROBLEMS:
        _PROBLEMS[name] = build_problem(load_spec(ROOT / "specs" / f"{name}.yaml"))
    return _PROBLEMS[name]


def random_model_points(rng, n):
    """Points of the interior of Z = [-1, 1]^5 x S^1, away from its faces by 5%."""
    return np.column_stack([rng.uniform(-0.95, 0.95, size=(n, 5)), rng.uniform(-np.pi, np.pi, size=n)])


# -- f and f^-1 (33) -------------------------------------------------------------------------


def reference_f_inverse(paper, z):
    """(33) from the paper's text: h1(f1^-1(x_1, x_2, x_3)) h2(x_4 th, x_5 th, theta)."""
    b, v = np.array(paper["b"]), np.array(paper["v"])
    x = z[:5]
    T = b + x[2] * v + np.array([x[0] * (paper["m1"] * x[2] + paper["d1"]), x[1] * (paper["m2"] * x[2] + paper["d2"]), 0.0])
    e2 = np.array([0.0, 1.0, 0.0])
    c1 = np.cross(e2, T)
    c2 = np.cross(T, c1)
    H1 = np.eye(4)
    H1[:3, :3] = np.column_stack([c1 / np.linalg.norm(c1), c2 / np.linalg.norm(c2), T / np.linalg.norm(T)])
    H1[:3, 3] = T
    H2 = np.eye(4)
    th = paper["theta_max"]
    H2[:3, :3] = rot("x", x[3] * th) @ rot("y", x[4] * th) @ rot("z", z[5])
    return H1 @ H2


def test_f_inverse_is_eq_33(example, rng):
    _, py, c, manifest = example
    for z in random_model_points(rng, 100):
        H = py.model_to_pose(z)
        np.testing.assert_allclose(H, reference_f_inverse(manifest["paper"], z), rtol=0, atol=1e-12)
        rc, Hc = c.call("model_to_pose", z)
        assert rc == 0
        np.testing.assert_allclose(Hc, H, rtol=0, atol=1e-13)


def test_f_of_f_inverse_is_the_identity(example, rng):
    """f(f^-1(x, theta)) = (x, theta) to 1e-9 at random points of Z, in Python and in C."""
    _, py, c, _ = example
    worst = 0.0
    for z in random_model_points(rng, 300):
        H = py.model_to_pose(z)
        back = py.pose_to_model(H)
        rc, back_c = c.call("pose_to_model", H.ravel())
        assert rc == 0
        for out in (back, back_c):
            err = np.abs(np.r_[out[:5] - z[:5], wrap(out[5] - z[5])])
            worst = max(worst, err.max())
    assert worst < 1e-9, worst


def test_f_inverse_of_f_is_the_identity_on_d(example, rng):
    """f^-1(f(h(q))) = h(q): the image of a configuration of D through its pose and back."""
    name, py, c, _ = example
    for q in sample_domain(py, 100, rng, SCALE[name]):
        z = py.model_map(q)
        H = py.model_to_pose(z)
        np.testing.assert_allclose(py.pose_to_image(H), py.camera_map(q), rtol=0, atol=1e-9)
        np.testing.assert_allclose(py.pose_to_model(H), z, rtol=0, atol=1e-12)


def test_the_workspace_box_touches_the_field_of_view(example):
    """Section 4.3.3: the corners of f_1^-1([-1, 1]^3) keep a ball of radius rho exactly inside
    the FOV (29). Checked against the planes through the camera centre and the image edges,
    built from the image corners and A (not from the FOV angles the code uses)."""
    _, _, _, manifest = example
    paper = manifest["paper"]
    A_inv = np.linalg.inv(np.array(paper["A"]))
    (u0, v0), (u1, v1) = paper["y_min"], paper["y_max"]
    ray = lambda u, v: A_inv @ [u, v, 1.0]  # noqa: E731
    corners = [ray(u0, v0), ray(u1, v0), ray(u1, v1), ray(u0, v1)]
    planes = []
    for a, b in zip(corners, corners[1:] + corners[:1]):
        n = np.cross(a, b)
        n /= np.linalg.norm(n)
        inside = np.array([0.0, 0.0, 1.0])
        planes.append(n if n @ inside > 0 else -n)
    b, v = np.array(paper["b"]), np.array(paper["v"])
    rho = paper["rho"]
    for x3 in (-1.0, 1.0):
        for x1, x2 in itertools.product((-1.0, 1.0), repeat=2):
            T = b + x3 * v + np.array([x1 * (paper["m1"] * x3 + paper["d1"]), x2 * (paper["m2"] * x3 + paper["d2"]), 0.0])
            distances = sorted(n @ T for n in planes)
            assert distances[0] == pytest.approx(rho, rel=1e-9)   # touches the nearest planes ...
            assert distances[1] == pytest.approx(rho, rel=1e-9)   # ... of both image axes
            assert distances[2] > rho
        assert (b + x3 * v)[2] == pytest.approx(paper["delta_max"] if x3 > 0 else paper["delta_min"], rel=1e-12)


# -- c^-1 (Section 4.3.2) -------------------------------------------------------------------


def test_inverse_camera_map_of_the_camera_map_is_the_identity(example, rng):
    """c^-1(c(H)) = H to 1e-9 at random poses of D, in Python and C."""
    _, py, c, _ = example
    worst = 0.0
    for z in random_model_points(rng, 300):
        H = py.model_to_pose(z)
        y = py.pose_to_image(H)
        assert np.all(np.isfinite(y))
        rc, Hc = c.call("pose_from_image", y)
        assert rc == 0
        worst = max(worst, np.abs(py.pose_from_image(y) - H).max(), np.abs(Hc - H).max())
    assert worst < 1e-9, worst


@pytest.mark.parametrize("sigma", [0.3])
def test_noisy_images_give_rigid_motions_near_the_truth(example, rng, sigma):
    """Gaussian pixel noise: the pose is a rigid motion (R in SO(3) to 1e-9), the translation
    error is small and shrinks with the noise, the reprojection residual is what least squares
    predicts, sigma^2 (2N - 6) / 2N per coordinate, and Python and C agree."""
    name, py, c, _ = example
    n = py.NY // 2
    stats = {}
    for s in (sigma, sigma / 10):
        errors, residuals = [], []
        for z in random_model_points(rng, 200):
            H = py.model_to_pose(z)
            y = py.pose_to_image(H) + rng.normal(size=py.NY) * s
            Hn = py.pose_from_image(y)
            rc, Hc = c.call("pose_from_image", y)
            assert rc == 0 and np.all(np.isfinite(Hn)), (name, z)
            # the least-squares pose is fixed to about eps cond(J)^2 (cond(J) up to ~300 here)
            assert np.abs(Hc - Hn).max() <= 1e-10 * max(1.0, np.abs(Hn).max())
            R = Hn[:3, :3]
            assert np.abs(R.T @ R - np.eye(3)).max() < 1e-9 and abs(np.linalg.det(R) - 1) < 1e-9
            assert np.array_equal(Hn[3], [0.0, 0.0, 0.0, 1.0])
            errors.append(np.linalg.norm(Hn[:3, 3] - H[:3, 3]) / H[2, 3])
            residuals.append(np.mean((py.pose_to_image(Hn) - y) ** 2))
        stats[s] = (np.median(errors), np.max(errors), np.sqrt(np.mean(residuals)))
    median, worst, rms = stats[sigma]
    assert median < 0.005 and worst < 0.05, stats        # relative to the depth
    assert 5 < median / stats[sigma / 10][0] < 20, stats  # first order in the noise
    expected = sigma * np.sqrt((2 * n - 6) / (2 * n))
    assert 0.8 * expected < rms < 1.2 * expected, (rms, expected)


def degenerate_images(py, rng):
    """(what, image, error name) of images that fix no pose."""
    n = py.NY // 2
    y = py.pose_to_image(py.model_to_pose(py.Z_GOAL)).reshape(n, 2)
    three = y.copy()
    three[2] = 0.3 * y[0] + 0.7 * y[1]
    line = np.array([[100.0 + 17.0 * i, 50.0 + 9.0 * i] for i in range(n)])
    nan, inf = y.copy(), y.copy()
    nan[1, 0], inf[0, 1] = np.nan, np.inf
    # a plate through the camera's plane: some points in front, some behind (projected anyway)
    H = np.eye(4)
    H[:3, :3] = rot("x", 1.45)
    H[:3, 3] = [0.0, 0.0, 0.01]
    body = np.array(py._BODY)
    p = H[:3, :2] @ body.T + H[:3, 3:]
    assert np.any(p[2] < 0) and np.any(p[2] > 0)
    image = py._A @ p
    behind = (image[:2] / image[2]).T
    return [("coincident", np.tile([300.0, 200.0], n), "DEGENERATE_IMAGE"),
            ("collinear", line.ravel(), "DEGENERATE_IMAGE"),
            ("three collinear", three.ravel(), "DEGENERATE_IMAGE"),
            ("points at infinity", (y * 1e300).ravel(), None),
            ("behind the camera", behind.ravel(), "DEGENERATE_IMAGE"),
            ("random", rng.uniform(-1e4, 1e4, size=2 * n), None),
            ("NaN", nan.ravel(), "NONFINITE"),
            ("infinite", inf.ravel(), "NONFINITE")]


def test_degenerate_images_give_an_error_code_never_a_pose(example, rng):
    _, py, c, manifest = example
    errors = manifest["errors"]
    q, qd = py.Q_GOAL, np.zeros(py.NQ)
    for what, y, code in degenerate_images(py, rng):
        rc, H = c.call("pose_from_image", y)
        if code is None:   # no pose explains it: refused one way or another
            assert rc in (errors["DEGENERATE_IMAGE"], errors["NUMERIC"]), (what, rc)
        else:
            assert rc == errors[code], (what, rc)
        assert np.all(np.isnan(H)) and np.all(np.isnan(py.pose_from_image(y))), what
        for fn, args in (("image_to_model", (y,)), ("control_from_image", (y, q, qd)), ("position_step", (y, q))):
            rc_fn, out = c.call(fn, *args)
            assert rc_fn == rc and np.all(np.isnan(out)), (what, fn, rc_fn)
            assert np.all(np.isnan(getattr(py, fn)(*args))), (what, fn)


def test_images_of_poses_outside_d_are_refused_by_g(example):
    """A pose in view but beyond delta_max, or tilted past theta_max: c^-1 finds it, and
    g = f o c^-1 refuses it (OUTSIDE_DOMAIN), as do the controllers of the image."""
    _, py, c, manifest = example
    paper, errors = manifest["paper"], manifest["errors"]
    far = np.eye(4)
    far[:3, 3] = [0.0, 0.0, 1.15 * paper["delta_max"]]
    tilted = np.eye(4)
    tilted[:3, :3] = rot("x", 1.1 * paper["theta_max"])
    tilted[:3, 3] = np.array(paper["b"])
    for H in (far, tilted):
        y = py.pose_to_image(H)
        assert np.all(np.isfinite(y)) and np.all(y > 0)
        np.testing.assert_allclose(py.pose_from_image(y), H, atol=1e-9)
        for fn, args in (("image_to_model", (y,)), ("control_from_image", (y, py.Q_GOAL, np.zeros(py.NQ))),
                         ("position_step", (y, py.Q_GOAL))):
            rc, out = c.call(fn, *args)
            if fn == "position_step" and H is tilted:
                # 10 % past theta_max is within the tilt noise band (1 + 0.25): a safe command, not NaN
                assert rc == manifest["statuses"]["RECOVERED"] and np.all(np.isfinite(out)), (fn, rc)
                assert np.all(np.isfinite(py.position_step(*args)))
                continue
            assert rc == errors["OUTSIDE_DOMAIN"] and np.all(np.isnan(out)), (fn, rc)
            assert np.all(np.isnan(getattr(py, fn)(*args)))


# -- the camera map and the NF of q ---------------------------------------------------------


@functools.lru_cache(maxsize=None)
def spec_text(name):
    return (ROOT / "specs" / f"{name}.yaml").read_text()


def puma_pose(q):
    """^cH_b of the plate: Corke's standard DH table of the PUMA 560, the tool, the camera."""
    table = [(0.0, 0.0, np.pi / 2), (0.0, 0.4318, 0.0), (0.15005, 0.0203, -np.pi / 2), (0.4318, 0.0, np.pi / 2),
             (0.0, 0.0, -np.pi / 2), (0.0, 0.0, 0.0)]
    H = _spec_camera_from_world()
    for theta, (d, a, alpha) in zip(q, table):
        link = np.eye(4)
        link[:3, :3] = rot("z", theta) @ rot("x", alpha)
        link[:3, 3] = [a * np.cos(theta), a * np.sin(theta), d]
        H = H @ link
    tool = np.eye(4)
    tool[:3, :3] = rot("x", np.pi)
    tool[2, 3] = 0.1
    return H @ tool


def free_body_pose(q):
    """h(q) = h1(T) h2(phi, psi, theta) of (31)."""
    T = np.array(q[:3])
    c1 = np.cross([0.0, 1.0, 0.0], T)
    c2 = np.cross(T, c1)
    H = np.eye(4)
    H[:3, :3] = np.column_stack([c1 / np.linalg.norm(c1), c2 / np.linalg.norm(c2), T / np.linalg.norm(T)]) @ \
        rot("x", q[3]) @ rot("y", q[4]) @ rot("z", q[5])
    H[:3, 3] = T
    return H


def reference_pose(name, q):
    return puma_pose(q) if name == "puma560" else free_body_pose(q)


def test_camera_map_and_model_map_against_an_independent_pose(example, rng):
    """c(q) = image of h(q), f(h(q)) = model_map(q), phi(q) = phi~(f(h(q))), with h(q) computed
    here by numpy from (31) or from the PUMA's DH table."""
    name, py, c, manifest = example
    paper = manifest["paper"]
    A = np.array(paper["A"])
    # the points as the spec writes them: for the arm in the plate's (tool) frame, for the free body
    # in the frame at p_c that q places (Section 4.3); f takes the pose of the frame at p_c
    chain = name == "puma560"
    spec_points = np.array(yaml.safe_load((ROOT / "specs" / f"{name}.yaml").read_text())["features"]["points"])
    body = spec_points if chain else np.array(paper["features"])
    centre = np.eye(4)
    centre[:2, 3] = spec_points[0] - np.array(paper["features"][0])     # p_c
    for q in sample_domain(py, 100, rng, SCALE[name]):
        H = reference_pose(name, q)
        p = H[:3, :2] @ body.T + H[:3, 3:]
        image = A @ p
        np.testing.assert_allclose(py.camera_map(q), (image[:2] / image[2]).T.ravel(), rtol=1e-12, atol=1e-9)
        z = py.pose_to_model(H @ centre if chain else H)
        np.testing.assert_allclose(py.model_map(q), z, rtol=0, atol=1e-11)
        assert py.nf(q) == pytest.approx(nf_with_limits(py.model_nf(z), q, manifest), rel=1e-11, abs=1e-14)


def _fd(fn, q, h=1e-6):
    cols = []
    for i in range(q.size):
        e = np.zeros(q.size)
        e[i] = h
        cols.append((np.asarray(fn(q + e)) - np.asarray(fn(q - e))) / (2 * h))
    return np.array(cols).T


def test_jacobians_and_nf_gradient_against_finite_differences_and_casadi(example, rng):
    """Dc, D_q(f o h) and D_q phi^T against central differences and CasADi AD (CasADi
    differentiates the same intermediates, translated node by node, by its own AD)."""
    name, py, c, _ = example
    problem = problem_of(name)
    g, model = problem.geometry, problem.model
    from_q = tuple(b for layer in model.pose_chart.from_q for b in layer)
    cam = jacobian_function(casadi_function("c", [("q", g.q)], list(g.y), bindings=g.q_bindings))
    fh = jacobian_function(casadi_function("fh", [("q", g.q)], list(model.z), bindings=from_q))
    # phi(q) = sigma(phi_bar + beta(q)) with beta from the manifest (docs/spec.md), differentiated by CasADi
    total = model.phi_bar + limit_terms(g.q, manifest_of(ROOT / "generated" / name))
    phi = jacobian_function(casadi_function("phi", [("q", g.q)], [total / (1 + total)],
                                            bindings=from_q + model.model_bindings))
    for q in sample_domain(py, 40, rng, SCALE[name]):
        J = py.camera_jacobian(q)
        np.testing.assert_allclose(J, np.array(cam(q)), rtol=1e-10, atol=1e-9 * np.abs(J).max())
        np.testing.assert_allclose(J, _fd(py.camera_map, q), rtol=1e-5, atol=1e-6 * np.abs(J).max())
        D = py.model_map_jacobian(q)
        np.testing.assert_allclose(D, np.array(fh(q)), rtol=1e-10, atol=1e-12 * np.abs(D).max())
        np.testing.assert_allclose(D, _fd(py.model_map, q), rtol=1e-5, atol=1e-7 * np.abs(D).max())
        grad = py.nf_gradient(q)
        scale = np.abs(grad).max()
        np.testing.assert_allclose(grad, np.array(phi(q)).ravel(), rtol=1e-10, atol=1e-12 * scale)
        np.testing.assert_allclose(grad, _fd(lambda x: np.array([py.nf(x)]), q).ravel(), rtol=1e-5, atol=1e-7 * scale)
        rc, grad_c = c.call("nf_gradient", q)
        assert rc == 0
        np.testing.assert_allclose(grad_c, grad, rtol=1e-12, atol=1e-15)


def test_nf_is_a_navigation_function_on_d(example, rng):
    """phi(q*) = 0 with zero gradient, 0 <= phi < 1 on D, and phi~ -> 1 at the faces of Z."""
    name, py, _, _ = example
    assert py.nf(py.Q_GOAL) == pytest.approx(0.0, abs=1e-20)
    assert np.abs(py.nf_gradient(py.Q_GOAL)).max() < 1e-12
    values = [py.nf(q) for q in sample_domain(py, 300, rng, 2 * np.array(SCALE[name]))]
    assert min(values) >= 0 and max(values) < 1
    for i in range(5):
        for side in (-1, 1):
            z = np.array(py.Z_GOAL, dtype=float)
            z[i] = side * (1 - 1e-12)
            phi, grad = py.model_nf(z), py.model_nf_gradient(z)
            assert np.isfinite(phi) and np.all(np.isfinite(grad)) and 1 - phi < 1e-5, (i, side, phi)


def test_control_from_image_is_the_control_at_noise_free_images(example, rng):
    name, py, c, _ = example
    for q in sample_domain(py, 50, rng, SCALE[name]):
        qd = rng.normal(size=py.NQ)
        y = py.camera_map(q)
        u = py.control(q, qd)
        np.testing.assert_allclose(py.control_from_image(y, q, qd), u, rtol=1e-8, atol=1e-9 * np.abs(u).max())
        rc, uc = c.call("control_from_image", y, q, qd)
        assert rc == 0
        np.testing.assert_allclose(uc, u, rtol=1e-8, atol=1e-9 * np.abs(u).max())


def test_position_commands_converge_to_the_goal(example, rng):
    """Section 5.3: q_{k+1} = q_k + alpha u_k with u_k from the measured image goes to the goal
    without leaving D; noise-free, phi falls at every step; with 0.3 px noise it still settles."""
    name, py, c, manifest = example
    assert 0 < manifest["paper"]["step"] < manifest["paper"]["step_limit"] == 2.0
    lambda_min = min(1.0, manifest["paper"]["goal_hessian_eigenvalues"][0])
    for noise in (0.0, 0.3):
        for q in sample_domain(py, 3, rng, 2 * np.array(SCALE[name])):
            phi0 = previous = py.nf(q)
            for _ in range(300):
                y = py.camera_map(q) + rng.normal(size=py.NY) * noise
                rc, q_next = c.call("position_step", y, q)
                assert rc in (0, py.RECOVERED)
                # the noisy poses agree to ~1e-10 (their conditioning); the NF's curvature (up to
                # ~2000 near the faces of Z), through Dphi~ and, for the arm, Df at the measured
                # pose, and the metric's inverse M^-1 (norm 1 / lambda_min) amplify that in the command
                np.testing.assert_allclose(q_next, py.position_step(y, q), rtol=0, atol=1e-8 / lambda_min)
                q = q_next
                assert py.in_domain(q)
                if noise == 0.0:
                    assert py.nf(q) <= previous * (1 + 1e-12) + 1e-28   # floor: |q - q*| ~ 1e-15
                    previous = py.nf(q)
            assert py.nf(q) < 0.01 * phi0, (name, noise, phi0, py.nf(q))


def test_a_step_that_cannot_settle_is_refused(tmp_path, capsys):
    """In the metric M = Hess phi(q*) the command multiplies the error near q* by 1 - alpha, so
    alpha >= 2 makes q* unstable."""
    from nfgen.cli import main

    text = (ROOT / "specs" / "spatial.yaml").read_text()
    assert "  step:" not in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("  Kd: 1.0", "  Kd: 1.0\n  step: 2.0"))
    assert main(["generate", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "controller.step" in err and "Hess phi(q*)" in err and "below 2" in err
    assert not (tmp_path / "out").exists()
    bad.write_text(text.replace("  Kd: 1.0", "  Kd: 1.0\n  step: 1.9"))
    assert main(["generate", str(bad), "--out", str(tmp_path / "out")]) == 0


def test_the_goal_hessian_is_the_curvature_at_the_goal(example):
    """The manifest's Hessian eigenvalues at q* (the metric of the position command) against a
    finite-difference Hessian of nf."""
    _, py, _, manifest = example
    h = 1e-6
    H = np.array([(py.nf_gradient(py.Q_GOAL + h * e) - py.nf_gradient(py.Q_GOAL - h * e)) / (2 * h) for e in np.eye(py.NQ)])
    eig = np.linalg.eigvalsh((H + H.T) / 2)
    np.testing.assert_allclose(manifest["paper"]["goal_hessian_eigenvalues"], eig, rtol=1e-6, atol=1e-8)


def test_the_position_command_contracts_every_mode_by_one_minus_alpha(example, rng):
    """Near q*, noise-free, |q_k+1 - q*| / |q_k - q*| = 1 - alpha in every direction: the metric
    Hess phi(q*) equalizes the rates (with the identity metric the slow modes of the PUMA would
    shrink by 1 - alpha lambda_min = 0.996 per step)."""
    name, py, c, manifest = example
    alpha = manifest["paper"]["step"]
    for _ in range(6):
        d = rng.normal(size=py.NQ)
        q = py.Q_GOAL + 1e-5 * d / np.linalg.norm(d)
        for _ in range(4):
            rc, q_next = c.call("position_step", py.camera_map(q), q)
            assert rc == 0
            ratio = np.linalg.norm(q_next - py.Q_GOAL) / np.linalg.norm(q - py.Q_GOAL)
            assert abs(ratio - (1 - alpha)) < 0.02, (name, ratio)
            q = q_next


@pytest.mark.parametrize("q0", [
    [-0.03877250674918997, -0.12424350647286386, 1.0265577882062733, -0.9881015787527591, 0.942721777235074,
     -1.815148657448311],
    [0.42141988125689467, -0.04740311885239934, 1.256831776563481, 0.054120936398235564, -0.49773076908885805,
     0.707116072373327]])
def test_noisy_images_near_the_faces_never_stop_the_command(spatial_pair, q0, rng):
    """The two starts of issue 8 where position_step returned NaN inside D: (a) noise put the
    measured pose just outside D, (b) a step landed 7.7 mm from a face.  Now every command is
    finite, the truth never leaves D, and the loop reaches the goal image."""
    py, c = spatial_pair
    q = np.array(q0)
    assert py.in_domain(q)
    for k in range(60):
        y = py.camera_map(q) + rng.normal(size=py.NY) * 0.3
        rc, q_next = c.call("position_step", y, q)
        assert rc in (0, py.RECOVERED) and np.all(np.isfinite(q_next)), (k, rc)
        q = q_next
        assert py.in_domain(q)
    rms = np.sqrt(np.mean((py.camera_map(q) - py.camera_map(py.Q_GOAL)) ** 2))
    assert rms < 1.0


def test_a_pose_measured_just_outside_d_is_recovered(spatial_pair, rng):
    """An image whose pose lies just outside a face of D (x_i up to 1.02) gives RECOVERED and a
    finite command that lands inside D, not NaN; far outside (x_i > 1.5) it is refused."""
    py, c = spatial_pair
    recovered = 0
    for _ in range(20):
        i = rng.integers(5)
        side = rng.choice([-1.0, 1.0])
        z = np.array(py.Z_GOAL, dtype=float)
        z[i] = side * 0.99
        q_in = _free_body_q(py.model_to_pose(z), z)
        # the image of a pose a little beyond the face: move q_in outwards along the face normal of x_i
        direction = _free_body_q(py.model_to_pose(z + side * 0.005 * np.eye(6)[i]), z + side * 0.005 * np.eye(6)[i]) - q_in
        q_out = q_in + 4 * direction        # x_i ~ 1.01
        assert not py.in_domain(q_out)
        y = py.camera_map(q_out)
        if not np.all(np.isfinite(y)):
            continue       # beyond a face of W_rho a feature may really be out of the image: no image, no command
        for fn in (lambda: c.call("position_step", y, q_out), lambda: py.position_command(y, q_out)):
            rc, q_next = fn()
            assert rc == py.RECOVERED and np.all(np.isfinite(q_next))
            assert py.in_domain(q_next) or np.array_equal(q_next, q_out)
        recovered += py.in_domain(q_next)
        far = q_in + 200 * direction
        rc, q_next = c.call("position_step", py.camera_map(far), far)
        assert rc != 0 and rc != py.RECOVERED and np.all(np.isnan(q_next))
    assert recovered >= 10


def _free_body_q(H, z):
    """q = (T, phi, psi, theta) of the free body at f^-1(z): T from H, the angles x_4, x_5 scaled
    by theta_max and theta (f(h(q)) = (f_1(T), phi / theta_max, psi / theta_max, theta))."""
    th = manifest_of(ROOT / "generated" / "spatial")["paper"]["theta_max"]
    return np.array([*H[:3, 3], z[3] * th, z[4] * th, z[5]])


@pytest.fixture(scope="module")
def spatial_pair(build_dir):
    directory = ROOT / "generated" / "spatial"
    return (load_python(directory / "spatial.py", "spatial_noise"),
            CModule(compile_shared(directory / "spatial.c", build_dir), manifest_of(directory)))


# -- features and manifest --------------------------------------------------------------------


def _is_smallest_enclosing(points, centre, radius):
    """Optimality of an enclosing circle: every point inside, and the centre in the convex hull
    of the points on the rim (otherwise moving the centre towards them shrinks the circle)."""
    P = np.asarray(points, dtype=float)
    d = np.linalg.norm(P - centre, axis=1)
    assert np.all(d <= radius * (1 + 1e-12))
    rim = P[d >= radius * (1 - 1e-9)]
    assert len(rim) >= 2
    # the centre is a convex combination of rim points: some pair straddles it or some triangle holds it
    for a, b in itertools.combinations(rim, 2):
        if np.linalg.norm((a + b) / 2 - centre) < 1e-9 * radius:
            return True
    for a, b, cc in itertools.combinations(rim, 3):
        M = np.column_stack([b - a, cc - a])
        if abs(np.linalg.det(M)) < 1e-300:
            continue
        s, t = np.linalg.solve(M, centre - a)
        if s >= -1e-9 and t >= -1e-9 and s + t <= 1 + 1e-9:
            return True
    return False


def test_smallest_enclosing_circle(rng):
    """Footnote 9: p_c and rho of the smallest circle holding the features (not the centroid)."""
    # an obtuse triangle: the circle on its longest side, not the circumcircle
    centre, radius = smallest_enclosing_circle([[0.0, 0.0], [4.0, 0.0], [2.0, 0.5], [1.0, 0.2]])
    assert centre == pytest.approx((2.0, 0.0)) and radius == pytest.approx(2.0)
    # an equilateral triangle: the circumcircle, centred off the points' centroid when more are added
    pts = [[np.cos(a), np.sin(a)] for a in (0.0, 2 * np.pi / 3, 4 * np.pi / 3)] + [[0.3, 0.1], [0.2, -0.2]]
    centre, radius = smallest_enclosing_circle(pts)
    assert centre == pytest.approx((0.0, 0.0), abs=1e-12) and radius == pytest.approx(1.0)
    assert np.linalg.norm(np.mean(pts, axis=0)) > 0.05
    for _ in range(200):
        pts = rng.normal(size=(rng.integers(4, 12), 2)) * rng.uniform(0.01, 10)
        centre, radius = smallest_enclosing_circle(pts)
        assert _is_smallest_enclosing(pts, np.array(centre), radius)


def test_manifest_paper_block(example):
    name, py, _, manifest = example
    paper = manifest["paper"]
    spec = yaml.safe_load((ROOT / "specs" / f"{name}.yaml").read_text())
    raw = spec["features"]["points"]
    (cx, cy), rho = smallest_enclosing_circle(raw)
    assert paper["n"] == 5 and paper["m"] == 1
    assert paper["rho"] == pytest.approx(rho, rel=1e-15)
    np.testing.assert_allclose(paper["features"], np.array(raw) - [cx, cy], atol=1e-15)
    # the body frame is at p_c: the features' own enclosing circle is centred at the origin
    assert np.allclose(smallest_enclosing_circle(paper["features"])[0], 0.0, atol=1e-15)
    ws = spec["model_space"]["workspace"]
    assert (paper["delta_min"], paper["delta_max"], paper["theta_max"]) == (ws["delta_min"], ws["delta_max"], ws["theta_max"])
    assert len(paper["alpha"]) == 4 and np.array(paper["A"]).shape == (3, 3)
    assert np.array(paper["K"]).shape == (5, 5) and len(paper["kappa"]) == 1
    np.testing.assert_allclose(paper["z_goal"] + paper["zeta_goal"], py.model_map(py.Q_GOAL), atol=1e-15)
    assert paper["q_goal"] == spec["goal"]["q"]
    assert paper["step"] == spec["controller"].get("step", 0.5)     # alpha in the metric Hess phi(q*), docs/spec.md
    assert paper["step_metric"].startswith("D(f o h)^T Hess phi~(z*) D(f o h)") and paper["step_limit"] == 2.0
    assert np.array(paper["Kd"]).shape == (py.NQ, py.NQ)


# -- Section 5.3: the arm's controller needs no extrinsics ------------------------------------


@functools.lru_cache(maxsize=None)
def _camera_move(shift):
    look_at = yaml.safe_load(spec_text("puma560"))["camera"]["extrinsics"]["look_at"]
    moved = dict(look_at)
    moved["eye"] = list(np.array(look_at["eye"]) + shift)
    moved["target"] = list(np.array(look_at["target"]) + 0.5 * np.array(shift))
    return camera_from_world(moved) @ np.linalg.inv(camera_from_world(look_at))


@functools.lru_cache(maxsize=None)
def _spec_camera_from_world():
    return camera_from_world(yaml.safe_load(spec_text("puma560"))["camera"]["extrinsics"]["look_at"])


@functools.lru_cache(maxsize=None)
def _plate_centre() -> np.ndarray:
    """Trans(p_c): from the plate's frame to the frame F_b at the features' centre (Section 4.3),
    p_c being where the spec's points and the manifest's centred points differ."""
    spec_points = yaml.safe_load((ROOT / "specs" / "puma560.yaml").read_text())["features"]["points"]
    centred = json.loads((ROOT / "generated" / "puma560" / "puma560.json").read_text())["paper"]["features"]
    T = np.eye(4)
    T[:2, 3] = np.array(spec_points[0]) - np.array(centred[0])
    return T


def moved_camera_pose(q, shift):
    """^cH_b of the PUMA plate's frame F_b (at p_c) for a camera moved by `shift` (eye; half of it
    for the target)."""
    return _camera_move(tuple(shift)) @ puma_pose(q) @ _plate_centre()


@pytest.fixture(scope="module")
def puma(build_dir):
    directory = ROOT / "generated" / "puma560"
    manifest = manifest_of(directory)
    return (load_python(directory / "puma560.py", "puma560_moved"),
            CModule(compile_shared(directory / "puma560.c", build_dir), manifest))


def test_control_from_image_uses_the_measured_pose_not_the_extrinsics(puma, rng):
    """With the camera moved (the generated extrinsics now wrong), control_from_image is still
    -Kp D_q(phi~ o f)(H(q))^T - K_d qdot + g(q) for the pose H seen by the moved camera: Df at
    the measured pose times the body Jacobian, checked against central differences of
    phi~(f(H(q))), g(q) against Pinocchio's (the spec compensates gravity)."""
    import yaml
    from plants import Plant

    py, c = puma
    spec = yaml.safe_load((ROOT / "specs" / "puma560.yaml").read_text())
    kp, plant = spec["controller"]["Kp"], Plant(spec)
    assert spec["controller"]["gravity_compensation"]
    shift = np.array([0.0, 0.08, -0.05])
    checked = 0
    for q in sample_domain(py, 60, rng, SCALE["puma560"]):
        H = moved_camera_pose(q, shift)
        z = py.pose_to_model(H)
        if not np.all(np.isfinite(z)):
            continue
        y = py.pose_to_image(H)
        qd = rng.normal(size=py.NQ)
        manifest = manifest_of(ROOT / "generated" / "puma560")
        grad = _fd(lambda x: np.array([nf_with_limits(py.model_nf(py.pose_to_model(moved_camera_pose(x, shift))), x,
                                                      manifest)]), q).ravel()
        expected = -kp * grad - qd + plant.gravity_torque(q)     # K_d = 1
        u = py.control_from_image(y, q, qd)
        np.testing.assert_allclose(u, expected, rtol=1e-5, atol=1e-7 * np.abs(expected).max())
        rc, uc = c.call("control_from_image", y, q, qd)
        assert rc == 0
        np.testing.assert_allclose(uc, u, rtol=1e-9, atol=1e-12)
        # the q-based control, which uses the spec's extrinsics, is a different (wrong) field here
        assert np.abs(py.control(q, qd) - u).max() > 1e-3
        checked += 1
    assert checked > 30


def test_position_commands_converge_with_a_moved_camera(puma, rng):
    """"One may move the camera without recalibrating" (Section 5.3): the position command from
    images of a moved camera brings the plate to the goal pose relative to that camera."""
    py, c = puma
    shift = np.array([0.0, 0.08, -0.05])
    model_goal = py.model_nf
    converged = 0
    for q in sample_domain(py, 6, rng, SCALE["puma560"]):
        z = py.pose_to_model(moved_camera_pose(q, shift))
        if not np.all(np.isfinite(z)):
            continue
        start = model_goal(z)
        for k in range(330):
            # 300 steps with 0.3 px of noise (never leaving D), then 30 without, to the goal itself
            y = py.pose_to_image(moved_camera_pose(q, shift)) + rng.normal(size=py.NY) * (0.3 if k < 300 else 0.0)
            rc, q = c.call("position_step", y, q)
            assert rc in (0, py.RECOVERED)
            assert np.all(np.isfinite(py.pose_to_model(moved_camera_pose(q, shift))))   # never left D
        end = model_goal(py.pose_to_model(moved_camera_pose(q, shift)))
        assert end < 1e-6 * start, (start, end)
        converged += 1
    assert converged >= 4       # the moved camera still sees the plate in D from most starts


# -- c^-1 against independent least squares and against OpenCV ------------------------------


def reprojection_cost(py, H, y):
    return float(np.sum((py.pose_to_image(H) - y) ** 2))


def least_squares_pose(py, y, H0):
    """The pose minimising the pixel reprojection error from the start H0, by scipy's
    Levenberg-Marquardt in a rotation vector and the translation (independent of nfgen's code)."""
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation

    def residual(x):
        H = np.eye(4)
        H[:3, :3] = Rotation.from_rotvec(x[:3]).as_matrix()
        H[:3, 3] = x[3:]
        return py.pose_to_image(H) - y

    x0 = np.concatenate([Rotation.from_matrix(H0[:3, :3]).as_rotvec(), H0[:3, 3]])
    fit = least_squares(residual, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    H = np.eye(4)
    H[:3, :3] = Rotation.from_rotvec(fit.x[:3]).as_matrix()
    H[:3, 3] = fit.x[3:]
    return H


def mirrored(H):
    """The plane pose's mirror: the plate tilted the other way about the ray of its centre (the
    IPPE ambiguity), built from the pose alone by reflecting its normal in the ray."""
    ray = H[:3, 3] / np.linalg.norm(H[:3, 3])
    reflect = 2 * np.outer(ray, ray) - np.eye(3)        # a half turn about the ray
    M = H.copy()
    M[:3, :3] = reflect @ H[:3, :3] @ np.diag([-1.0, -1.0, 1.0])
    return M


NOISE = 0.3   # pixels


def test_pose_from_image_is_the_least_squares_pose(example, rng):
    """At 0.3 px noise, over 150 poses of D and 50 nearly fronto-parallel ones (tilt < 2 degrees):
    the least-squares pose, found by scipy from the true pose and from its mirror, against C's pose.
    Ours is never the mirror's local minimum, its reprojection error is the least-squares one to
    1e-9 relative at the median, and never more than 0.01 sigma^2 above it: where the images fix the
    pose poorly (a flat valley of the error, N = 4 at weak perspective) the bounded budget of
    Gauss-Newton trials may end short, but within a tenth of the pose's own standard deviation."""
    name, py, c, _ = example
    models = random_model_points(rng, 200)
    models[150:, 3:5] = rng.uniform(-0.02, 0.02, size=(50, 2))      # x_4, x_5: the tilt
    relative, excess = [], []
    for z in models:
        H = py.model_to_pose(z)
        y = py.pose_to_image(H) + rng.normal(size=py.NY) * NOISE
        rc, Hc = c.call("pose_from_image", y)
        assert rc == 0, (name, z)
        best = min(reprojection_cost(py, least_squares_pose(py, y, start), y) for start in (H, mirrored(H)))
        ours = reprojection_cost(py, Hc, y)
        relative.append((ours - best) / best)
        excess.append(ours - best)
    assert np.median(relative) < 1e-9, (name, np.median(relative))
    assert max(excess) < 0.01 * NOISE ** 2, (name, max(excess))


def test_pose_from_image_is_as_accurate_as_opencv_ippe(example, rng):
    """Over 1,000 poses of D at 0.3 px noise: OpenCV's solvePnP(SOLVEPNP_IPPE) refined by
    solvePnPRefineLM against C's pose_from_image.  Ours never has a reprojection error more than
    0.01 sigma^2 above OpenCV's, and where the two settle in the same minimum its pose errors against
    the truth are no larger on average.  Where they settle in different minima (a plate whose tilt
    the noise leaves ambiguous, at most 0.5 % of the images), ours is the one with the smaller error."""
    import cv2

    name, py, c, _ = example
    body = np.array(py._BODY)
    objects = np.column_stack([body, np.zeros(len(body))])
    same, flips = [], 0
    for z in random_model_points(rng, 1000):
        H = py.model_to_pose(z)
        y = py.pose_to_image(H) + rng.normal(size=py.NY) * NOISE
        rc, Hc = c.call("pose_from_image", y)
        assert rc == 0
        ok, rvec, tvec = cv2.solvePnP(objects, y.reshape(-1, 1, 2), py._A, None, flags=cv2.SOLVEPNP_IPPE)
        assert ok
        rvec, tvec = cv2.solvePnPRefineLM(objects, y.reshape(-1, 1, 2), py._A, None, rvec, tvec)
        Hcv = np.eye(4)
        Hcv[:3, :3], Hcv[:3, 3] = cv2.Rodrigues(rvec)[0], tvec.ravel()
        ours, theirs = reprojection_cost(py, Hc, y), reprojection_cost(py, Hcv, y)
        assert ours <= theirs + 0.01 * NOISE ** 2, (name, z, ours, theirs)
        error = lambda G: np.linalg.norm(G[:3, 3] - H[:3, 3]) + np.linalg.norm(G[:3, :3] - H[:3, :3])  # noqa: E731
        if np.abs(Hc - Hcv).max() < 1e-2:
            same.append((error(Hc), error(Hcv)))
        else:
            flips += 1
            assert ours < theirs, (name, z, ours, theirs)
    same = np.array(same)
    assert flips <= 5, (name, flips)
    assert same[:, 0].mean() <= same[:, 1].mean() * (1 + 1e-3), (name, same.mean(axis=0))
