"""The plant of (11) and the safe set E of (15) (issue 12): the generated mass_matrix,
gravity_torque and coriolis against Pinocchio built from each spec's own YAML (tests/plants.py)
and, for the PUMA, against roboticstoolbox-python's Puma560; their structure (M symmetric
positive definite, Mdot - 2C skew-symmetric); energy, in_safe_set and speed_limit by their
definitions; and closed loops around Pinocchio's arm, where eta never rises from a start in E
and q never leaves D (scipy's solve_ivp), while starts with eta > Kp aimed at the boundary do leave."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from plants import Plant
from support import ROOT, CModule, compile_shared, load_python, manifest_of, sample_domain

NAMES = ("planar", "buehler", "spatial", "puma560")
#: scale of the Gaussian samples of D around q* (planar: x, y, theta)
SCALE = {"planar": np.array([0.5, 0.8, 0.4]), "buehler": 0.4, "spatial": 0.15, "puma560": 0.15}


def spec_of(name):
    return yaml.safe_load((ROOT / "specs" / f"{name}.yaml").read_text())


@pytest.fixture(scope="module")
def modules(tmp_path_factory):
    out = {}
    build = tmp_path_factory.mktemp("dynamics")
    for name in NAMES:
        directory = ROOT / "generated" / name
        out[name] = (load_python(directory / f"{name}.py", f"{name}_dynamics"),
                     CModule(compile_shared(directory / f"{name}.c", build), manifest_of(directory)),
                     Plant(spec_of(name)))
    return out


def configurations(name, py, rng, n=200):
    """n configurations: for a chain or a planar body anywhere (M is defined on all of Q), for the
    spatial body in D (where its chart h1 is defined and far from its singular set)."""
    goal = np.asarray(py.Q_GOAL, dtype=float)
    if name == "spatial":
        return sample_domain(py, n, rng, SCALE[name])
    return goal + rng.uniform(-np.pi, np.pi, (n, goal.size))


def relative(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() / max(np.abs(b).max(), 1e-300)


@pytest.mark.parametrize("name", ["buehler", "puma560"])
def test_compensated_control_is_the_law_with_pinocchios_gravity(modules, name, rng):
    """u = -Kp D_q phi^T - K_d qdot + g(q) (13) with gravity compensation, g from Pinocchio: control
    lowers D_q phi^T and g(q) together (their sines and cosines shared), and must still equal the
    law built from nf_gradient and the plant's own gravity, in Python and in C."""
    py, c, plant = modules[name]
    spec = spec_of(name)
    kd = spec["controller"]["Kd"]
    if kd == "critical":             # tuned by nfgen at the goal: the manifest's (tests/test_critical_damping.py checks it)
        kd = json.loads((ROOT / "generated" / name / f"{name}.json").read_text())["paper"]["Kd"]
    kd = np.array(kd, dtype=float)
    kp, kd = spec["controller"]["Kp"], kd if kd.ndim == 2 else np.diag(np.broadcast_to(kd, (py.NQ,)))
    assert spec["controller"]["gravity_compensation"]
    checked = 0
    for q in sample_domain(py, 40, rng, SCALE[name]):
        qd = rng.normal(size=q.size)
        expected = -kp * py.nf_gradient(q) - kd @ qd + plant.gravity_torque(q)
        scale = np.abs(expected).max()
        np.testing.assert_allclose(py.control(q, qd), expected, rtol=0, atol=1e-12 * scale)
        rc, u = c.call("control", q, qd)
        assert rc == 0
        np.testing.assert_allclose(u, expected, rtol=0, atol=1e-12 * scale)
        checked += 1
    assert checked == 40


@pytest.mark.parametrize("name", NAMES)
def test_plant_equals_pinocchio(modules, name, rng):
    """At 200 configurations: M = crba, g = computeGeneralizedGravity, C qdot = nonLinearEffects -
    g, to 1e-10 relative (the spatial body's C qdot to 1e-8: its reference differentiates the
    chart's Jacobian by finite differences)."""
    py, _, plant = modules[name]
    worst = np.zeros(3)
    for q in configurations(name, py, rng):
        qdot = rng.normal(size=q.size)
        worst = np.maximum(worst, [relative(py.mass_matrix(q), plant.mass_matrix(q)),
                                   relative(py.gravity_torque(q), plant.gravity_torque(q)) if
                                   np.abs(plant.gravity_torque(q)).max() > 0 else np.abs(py.gravity_torque(q)).max(),
                                   relative(py.coriolis(q, qdot), plant.coriolis(q, qdot))])
    assert worst[0] < 1e-10 and worst[1] < 1e-10, worst
    assert worst[2] < (1e-8 if name == "spatial" else 1e-10), worst


def test_puma_equals_the_robotics_toolbox(modules, rng):
    """Corke's Puma560 (roboticstoolbox-python): inertia (motor inertias G^2 Jm included) and
    gravload at 200 configurations, to 1e-10 relative."""
    rtb = pytest.importorskip("roboticstoolbox")
    puma = rtb.models.DH.Puma560()
    py, _, _ = modules["puma560"]
    worst_m = worst_g = 0.0
    for q in rng.uniform(-np.pi, np.pi, (200, 6)):
        worst_m = max(worst_m, relative(py.mass_matrix(q), puma.inertia(q)))
        worst_g = max(worst_g, relative(py.gravity_torque(q), puma.gravload(q)))
    assert worst_m < 1e-10 and worst_g < 1e-10, (worst_m, worst_g)


def test_a_chain_with_a_prismatic_joint_equals_pinocchio(rng):
    """The chain plant's other branch, untouched by the committed specs: the Buehler arm with its
    wrist made a joint sliding along y (then a fixed turn, an offset centre of mass and a full
    inertia tensor), M, g and C qdot evaluated from the derivation's own expressions at 20
    configurations, against Pinocchio's JointModelPrismaticUnaligned chain from the same YAML."""
    from nfgen.dynamics import build_plant
    from nfgen.geometry import build_geometry
    from nfgen.spec.validate import load_spec_text
    from nfgen.symbolic import evaluate

    d = spec_of("buehler")
    d["configuration"]["transforms"] = [{"rot_z": "q1"}, {"trans_x": "delta"}, {"rot_x": "q2"}, {"trans_y": "q3"},
                                        {"rot_z": 0.3}]
    d["configuration"]["limits"]["q3"] = [-0.1, 0.1]
    d["goal"]["q"] = [0.0, -1.0, 0.0]
    d["dynamics"]["links"]["q3"].update(com=[0.05, 0.1, 0.5], inertia=[0.003, 0.001, 0.003, 2e-4, 1e-4, 3e-4])
    spec = load_spec_text(yaml.safe_dump(d))
    geometry = build_geometry(spec)
    plant = build_plant(spec, geometry)
    reference = Plant(d)
    bindings = [b for layers in (plant.layers, plant.mass_layers, plant.gravity_layers, plant.velocity_layers)
                for layer in layers for b in layer]
    worst = np.zeros(3)
    for q in rng.uniform(-1.0, 1.0, (20, 3)):
        qdot = rng.normal(size=3)
        values = {**dict(zip(geometry.q, q)), **dict(zip(plant.qd, qdot))}
        M, g, c = (np.array([float(v) for v in evaluate(list(exprs), bindings, values, 20)])
                   for exprs in (plant.mass_matrix, plant.gravity, plant.coriolis))
        worst = np.maximum(worst, [relative(M.reshape(3, 3), reference.mass_matrix(q)),
                                   relative(g, reference.gravity_torque(q)), relative(c, reference.coriolis(q, qdot))])
    assert worst.max() < 1e-12, worst


@pytest.mark.parametrize("name", NAMES)
def test_mass_matrix_is_spd_and_mdot_minus_2c_is_skew(modules, name, rng):
    """M(q) symmetric positive definite at every sample; Mdot - 2C skew-symmetric, with C the
    Christoffel matrix recovered from the generated C(q, qdot) qdot by polarisation (it is
    quadratic in qdot) and Mdot by central differences of the generated M along qdot."""
    py, _, _ = modules[name]
    n = py.NQ
    for q in configurations(name, py, rng, 60):
        M = py.mass_matrix(q)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0
        qdot = rng.normal(size=n)
        E = np.eye(n)
        # c(e_i + e_j) - c(e_i) - c(e_j) = 2 Gamma_ij: C(q, qdot)_kj = sum_i Gamma_kij qdot_i
        single = [py.coriolis(q, E[i]) for i in range(n)]
        gamma = np.zeros((n, n, n))
        for i in range(n):
            for j in range(n):
                gamma[:, i, j] = single[i] if i == j else (py.coriolis(q, E[i] + E[j]) - single[i] - single[j]) / 2
        C = np.einsum("kij,i->kj", gamma, qdot)
        np.testing.assert_allclose(C @ qdot, py.coriolis(q, qdot), rtol=1e-9, atol=1e-12 * np.abs(C).max())
        h = 1e-6
        Mdot = (py.mass_matrix(q + h * qdot) - py.mass_matrix(q - h * qdot)) / (2 * h)
        S = Mdot - 2 * C
        assert np.abs(S + S.T).max() <= 1e-6 * max(1.0, np.abs(Mdot).max()), (q, np.abs(S + S.T).max())


@pytest.mark.parametrize("name", NAMES)
def test_energy_safe_set_and_speed_limit(modules, name, rng):
    """eta = Kp phi + 1/2 qdot^T M qdot with Pinocchio's M; in_safe_set is q in D and eta < Kp;
    speed_limit s puts (q, s qdot) on the boundary eta = Kp, +inf at rest in both targets."""
    py, c, plant = modules[name]
    kp = spec_of(name)["controller"].get("Kp", 1.0)
    inside = outside = 0
    for q in sample_domain(py, 60, rng, SCALE[name]):
        qdot = rng.normal(size=q.size) * rng.choice([0.1, 1.0, 10.0])
        kinetic = 0.5 * qdot @ plant.mass_matrix(q) @ qdot
        eta = py.energy(q, qdot)
        assert eta == pytest.approx(kp * py.nf(q) + kinetic, rel=1e-12)
        safe = py.in_safe_set(q, qdot)
        assert safe == (eta < kp)
        inside, outside = inside + safe, outside + (not safe)
        s = py.speed_limit(q, qdot)
        assert kp * py.nf(q) + s * s * kinetic == pytest.approx(kp, rel=1e-10)
        assert py.in_safe_set(q, s * (1 - 1e-6) * qdot) and not py.in_safe_set(q, s * (1 + 1e-6) * qdot)
    assert inside > 0 and outside > 0      # (C = Python for every function: test_targets)
    q = np.asarray(py.Q_GOAL, dtype=float)
    assert py.speed_limit(q, np.zeros(q.size)) == np.inf and np.ravel(c.call("speed_limit", q, np.zeros(q.size))[1])[0] == np.inf
    far = q + 100.0
    assert np.isnan(py.energy(far, q)) and not py.in_safe_set(far, q) and np.isnan(py.speed_limit(far, q))


def _closed_loop(py, c, plant, q0, qdot0, t_end):
    """M qddot + C qdot + g + B qdot = u(q, qdot) by scipy's solve_ivp (RK45), with Pinocchio's
    plant (ABA) and the generated control (with its gravity compensation), stopped by an event
    the moment q leaves D (where the control is undefined, u holds gravity alone: the plant stays
    defined for the solver's trial stages).  Returns (the solution, whether q left D)."""
    from scipy.integrate import solve_ivp

    n = q0.size

    def rhs(t, x):
        rc, u = c.call("control", x[:n], x[n:])
        if rc != 0:
            u = c.call("gravity_torque", x[:n])[1]
        return np.concatenate([x[n:], plant.acceleration(x[:n], x[n:], u)])

    def inside(t, x):
        return 1.0 if py.in_domain(x[:n]) else -1.0
    inside.terminal = True

    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([q0, qdot0]), method="RK45", rtol=1e-10, atol=1e-12,
                    max_step=0.01, events=inside, dense_output=True)
    assert sol.status in (0, 1), sol.message
    return sol, sol.status == 1


@pytest.mark.parametrize("name, t_end", [("buehler", 6.0), ("puma560", 2.0)])
def test_energy_never_rises_from_e_and_the_detuned_leave(modules, name, t_end, rng):
    """Proposition 2 on the arm's own dynamics (Pinocchio, viscous friction included): from
    states in E (eta = 0.8 Kp) eta does not increase and q stays in D; from states with eta =
    4 Kp moving up the gradient of phi (towards the boundary) the guarantee is lost: some leave D,
    as the paper's detuned runs did (Table 1)."""
    py, c, plant = modules[name]
    kp = spec_of(name)["controller"]["Kp"]

    def eta(x):
        n = x.size // 2
        return kp * py.nf(x[:n]) + 0.5 * x[n:] @ plant.mass_matrix(x[:n]) @ x[n:]

    def aimed(q, share):
        """qdot along D_q phi^T (M^-1 D_q phi^T, the steepest ascent in M) with eta = share * Kp."""
        grad = py.nf_gradient(q)
        v = np.linalg.solve(plant.mass_matrix(q), grad)
        room = share * kp - kp * py.nf(q)
        return v * np.sqrt(2 * room / (v @ plant.mass_matrix(q) @ v))

    starts = [q for q in sample_domain(py, 40, rng, SCALE[name]) if py.nf(q) < 0.5][:3]
    assert len(starts) == 3
    for q0 in starts:
        qdot0 = aimed(q0, 0.8)
        assert py.in_safe_set(q0, qdot0)
        sol, left = _closed_loop(py, c, plant, q0, qdot0, t_end)
        assert not left
        states = sol.sol(np.linspace(0.0, t_end, 2001)).T
        assert all(py.in_domain(x[:q0.size]) for x in states)
        energies = np.array([eta(x) for x in states])
        assert energies[0] == pytest.approx(0.8 * kp, rel=1e-9)
        assert np.all(np.diff(energies) <= 1e-7 * kp), np.diff(energies).max()     # integration error
        assert energies[-1] < 0.9 * energies[0]
    left_count = 0
    for q0 in starts:
        qdot0 = aimed(q0, 4.0)
        assert not py.in_safe_set(q0, qdot0)
        _, left = _closed_loop(py, c, plant, q0, qdot0, 1.0)
        left_count += left
    assert left_count > 0


def test_h1_body_rate_is_the_rate_of_h1(rng):
    """The free body's J1(T) (closed form) against vee(R1^T dR1/dT_k), dR1 by central differences
    of h1 (31) evaluated numerically, at 50 positions in front of the camera (T_x, T_z not both 0)."""
    import sympy as sp

    from nfgen.geometry.kinematics import h1, h1_body_rate

    T = sp.symbols("tx ty tz", real=True)
    R1 = sp.lambdify(T, h1(sp.Matrix(T))[:3, :3], "numpy")
    J1 = sp.lambdify(T, h1_body_rate(sp.Matrix(T)), "numpy")
    worst, h = 0.0, 1e-6
    for _ in range(50):
        t = rng.normal(0, 1, 3) + np.array([0, 0, 2.0])
        R = np.asarray(R1(*t), dtype=float)
        for k in range(3):
            step = h * np.eye(3)[k]
            S = R.T @ (np.asarray(R1(*(t + step)), dtype=float) - np.asarray(R1(*(t - step)), dtype=float)) / (2 * h)
            column = np.array([S[2, 1], S[0, 2], S[1, 0]])
            worst = max(worst, np.abs(column - np.asarray(J1(*t), dtype=float)[:, k]).max())
    assert worst < 1e-8, worst
