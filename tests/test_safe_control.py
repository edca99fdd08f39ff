"""`safe_control` (issue 35, item 3): a finite command for every finite input, with a status, in
all three targets alike; the NF law itself in E; outside D on the Buehler arm the NF gradient
continued inward from the collar, checked against the truth model's own margins."""

import numpy as np
import pytest

from support import ROOT, CModule, compile_shared, load_python, manifest_of

NAMES = ["buehler", "planar", "spatial", "puma560", "ur5_eye_in_hand"]


@pytest.fixture(scope="module", params=NAMES)
def modules(request, build_dir):
    d = ROOT / "generated" / request.param
    py = load_python(d / f"{request.param}.py", f"{request.param}_safe")
    c = CModule(compile_shared(d / f"{request.param}.c", build_dir), manifest_of(d))
    return request.param, py, c


def test_a_finite_command_everywhere_alike_in_c_and_python(modules, rng):
    name, py, c = modules
    q0 = np.array(py.Q_GOAL)
    seen = set()
    for scale in (0.05, 0.5, 3.0, 1e3):
        for _ in range(60):
            q, qd = q0 + rng.normal(0, scale, q0.size), rng.normal(0, scale, q0.size)
            status, u = py.safe_command(q, qd)
            assert np.all(np.isfinite(u)), (name, q, qd, status)
            rc, uc = c.call("safe_control", q, qd)
            assert rc == status and np.allclose(uc, u, rtol=1e-9, atol=1e-9 * (1 + np.abs(u).max()))
            seen.add(status)
    assert py.OK in seen and (py.SAFE_HOLD in seen or getattr(py, "SAFE_RECOVERY", -1) in seen)
    assert py.safe_command([np.nan] + [0.0] * (q0.size - 1), np.zeros(q0.size))[0] == py.ERR_NONFINITE


def test_in_e_it_is_the_nf_law(modules, rng):
    name, py, c = modules
    q0 = np.array(py.Q_GOAL)
    for _ in range(20):
        q, qd = q0 + rng.normal(0, 0.01, q0.size), rng.normal(0, 0.01, q0.size)
        if py.in_safe_set(q, qd):
            status, u = py.safe_command(q, qd)
            assert status == py.OK and np.array_equal(u, py.control(q, qd))


def test_the_batch_gives_the_scalar_commands(rng):
    py = load_python(ROOT / "generated" / "buehler" / "buehler.py", "buehler_safe_scalar")
    from nfgen.pipeline import generate_file
    _, files = generate_file(ROOT / "specs" / "buehler.yaml", targets=("python-batch",))
    space = {}
    exec(compile(files["buehler_batch.py"], "buehler_batch.py", "exec"), space)  # noqa: S102 - generated here
    q = np.array(py.Q_GOAL) + rng.normal(0, 1.0, (200, 3))
    qd = rng.normal(0, 2.0, (200, 3))
    status, u = space["safe_command"](q, qd)
    np.testing.assert_array_equal(space["safe_control"](q, qd), u)
    scalar = [py.safe_command(a, b) for a, b in zip(q, qd)]
    assert list(status) == [s for s, _ in scalar]
    np.testing.assert_allclose(u, [v for _, v in scalar], rtol=1e-12, atol=1e-12)


def test_outside_d_the_push_brings_the_pointer_back(rng):
    """200 points just past dD (1.02 times the distance along rays from q*): the recovery's
    acceleration M^-1 (u - g) at rest raises the truth model's smallest collar/FOV margin."""
    pytest.importorskip("pinocchio")
    from conftest import simulation_controller
    from nfgen.simulate.problem import load_problem

    p = load_problem(*simulation_controller(ROOT / "specs" / "buehler.yaml"), plant=True)
    py = p.py
    q0, checked = np.array(py.Q_GOAL), 0
    while checked < 200:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        lo, hi = 0.0, 4.0
        if py.in_domain(q0 + hi * d):
            continue
        for _ in range(50):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if py.in_domain(q0 + mid * d) else (lo, mid)
        q = q0 + 1.02 * hi * d
        status, u = py.safe_command(q, np.zeros(3))
        if status != py.SAFE_RECOVERY:
            continue
        step = 1e-4 * np.linalg.solve(p.plant.mass_matrix(q), u - p.plant.gravity_torque(q))
        margin = lambda x: min(p.truth.margins(x[None]).fov[0], p.truth.margins(x[None]).collar[0])  # noqa: E731
        assert margin(q + step) > margin(q), q
        checked += 1
