"""Appendix A: the NF (36)-(37) on [-1, 1]^n x T^m, for the Buehler spec (n = 2, m = 1) and a
joint-space spec with n = 3, m = 2, against the closed form (38), finite differences, CasADi AD,
60-digit arithmetic, and the critical-point structure of Proposition 4."""

import itertools

import mpmath as mp
import numpy as np
import pytest

from nfgen.peers.casadi_peer import casadi_function, jacobian_function
from nfgen.pipeline import build_problem
from nfgen.spec import load_spec
from nfgen.symbolic import inline
from support import ROOT, limit_terms, sample_domain


@pytest.fixture(scope="module", params=["buehler", "joints_n3_m2"])
def case(request):
    py, c, manifest = request.getfixturevalue(request.param)
    spec_path = ROOT / ("specs/buehler.yaml" if request.param == "buehler" else "tests/specs/joints_n3_m2.yaml")
    return py, c, manifest, build_problem(load_spec(spec_path))


def paper(manifest):
    p = manifest["paper"]
    return np.array(p["K"]), np.array(p["kappa"]), np.array(p["z_goal"]), np.array(p["zeta_goal"]), p["n"], p["m"]


def closed_form(manifest, z):
    """(36), (37) and (38) in numpy, as Appendix A writes them."""
    K, kappa, zg, zetag, n, m = paper(manifest)
    zb, zeta = z[:n], z[n:]
    f = (zb - zg) / np.sqrt(1 - zb ** 2)
    df = (1 - zb * zg) / (1 - zb ** 2) ** 1.5
    phi_bar = 0.5 * f @ K @ f + np.sum(kappa * (1 - np.cos(zeta - zetag)))
    d_phi_bar = np.concatenate([(f @ K) * df, kappa * np.sin(zeta - zetag)])
    return phi_bar / (1 + phi_bar), d_phi_bar / (1 + phi_bar) ** 2


def random_z(manifest, rng, count, edge=0.99):
    _, _, _, _, n, m = paper(manifest)
    return [np.concatenate([rng.uniform(-edge, edge, n), rng.uniform(-10, 10, m)]) for _ in range(count)]


def hessian(grad, z, h=1e-6):
    H = np.array([(grad(z + h * e) - grad(z - h * e)) / (2 * h) for e in np.eye(z.size)])
    return (H + H.T) / 2


def test_manifest_paper_block(case):
    _, _, manifest, problem = case
    K, kappa, zg, zetag, n, m = paper(manifest)
    assert (n, m) == (len(problem.geometry.image_box), len(problem.geometry.image_angles))
    assert K.shape == (n, n) and kappa.shape == (m,) and zg.shape == (n,) and zetag.shape == (m,)
    assert manifest["dims"]["z"] == n + m
    for key in ("q_goal", "Kd", "rho"):
        assert key in manifest["paper"]


def test_nf_and_gradient_are_36_to_38(case, rng):
    py, c, manifest, _ = case
    for z in random_z(manifest, rng, 200):
        value, grad = closed_form(manifest, z)
        assert py.model_nf(z) == pytest.approx(value, rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(py.model_nf_gradient(z), grad, rtol=1e-10, atol=1e-14)
        rc, out = c.call("model_nf_gradient", z)
        assert rc == 0
        np.testing.assert_allclose(out, grad, rtol=1e-10, atol=1e-14)


def test_hand_written_peer_is_38(case, rng, build_dir):
    """The bench's hand-written gradient (root-free for a diagonal K, as buehler's; with a root per
    coordinate for joints_n3_m2's coupled K) against the closed form (38), inside and at 1e-12 of
    the faces, and refusing a point on a face."""
    import ctypes

    from nfgen.harness import compile_shared
    from nfgen.peers.hand_box_torus import hand_gradient_c

    _, _, manifest, _ = case
    K, kappa, zg, zetag, n, m = paper(manifest)
    source = build_dir / f"hand_{manifest['name']}.c"
    source.write_text("#include <math.h>\n" + hand_gradient_c("hand", n, m, K.tolist(), kappa.tolist(),
                                                                  list(zg) + list(zetag))
                      + "int hand_entry(const double *z, double *grad) { return hand(z, grad); }\n")
    entry = ctypes.CDLL(str(compile_shared(source, build_dir))).hand_entry
    entry.restype = ctypes.c_int
    grad = np.zeros(n + m)
    points = random_z(manifest, rng, 100) + random_z(manifest, rng, 20, edge=1 - 1e-12)
    for z in points:
        assert entry(np.ascontiguousarray(z).ctypes.data_as(ctypes.c_void_p), grad.ctypes.data_as(ctypes.c_void_p)) == 0
        np.testing.assert_allclose(grad, closed_form(manifest, z)[1], rtol=1e-10, atol=1e-14)
    face = np.concatenate([np.ones(n), np.zeros(m)])
    assert entry(face.ctypes.data_as(ctypes.c_void_p), grad.ctypes.data_as(ctypes.c_void_p)) == 1


def test_gradient_against_finite_differences_and_casadi(case, rng):
    py, _, manifest, problem = case
    model = problem.model
    phi = casadi_function("phi", [("z", model.z)], [inline(model.nf, model.model_bindings)])
    grad_ad = jacobian_function(phi)
    for z in random_z(manifest, rng, 50, edge=0.9):
        fd = np.array([(py.model_nf(z + 1e-6 * e) - py.model_nf(z - 1e-6 * e)) / 2e-6 for e in np.eye(z.size)])
        np.testing.assert_allclose(py.model_nf_gradient(z), fd, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(py.model_nf_gradient(z), np.array(grad_ad(z)).ravel(), rtol=1e-11, atol=1e-15)


def test_periodic_in_every_angle(case, rng):
    py, _, manifest, _ = case
    n, m = manifest["paper"]["n"], manifest["paper"]["m"]
    for z in random_z(manifest, rng, 30):
        for j, turns in itertools.product(range(m), (-7, 1, 50)):
            shifted = z.copy()
            shifted[n + j] += 2 * np.pi * turns
            assert py.model_nf(shifted) == pytest.approx(py.model_nf(z), rel=1e-12, abs=1e-14)
            np.testing.assert_allclose(py.model_nf_gradient(shifted), py.model_nf_gradient(z), rtol=1e-9, atol=1e-12)


def exact_nf(manifest, z):
    """(36)-(37) in 60-digit arithmetic from the same double inputs."""
    mp.mp.dps = 60
    K, kappa, zg, zetag, n, m = paper(manifest)
    zb = [mp.mpf(float(v)) for v in z[:n]]
    f = [(zb[i] - mp.mpf(float(zg[i]))) / mp.sqrt(1 - zb[i] ** 2) for i in range(n)]
    phi_bar = sum(mp.mpf(0.5) * f[i] * mp.mpf(float(K[i, j])) * f[j] for i in range(n) for j in range(n))
    phi_bar += sum(mp.mpf(float(kappa[j])) * (1 - mp.cos(mp.mpf(float(z[n + j])) - mp.mpf(float(zetag[j]))))
                   for j in range(m))
    return phi_bar / (1 + phi_bar)


def test_within_1e_12_of_the_box_faces(case, rng):
    """z_i = +-(1 - 1e-12): phi~ is (37) to 1e-12 (1 - phi~ to 1e-6 relative), the gradient finite."""
    py, c, manifest, _ = case
    n = manifest["paper"]["n"]
    for z in random_z(manifest, rng, 20, edge=0.8):
        for i, side in itertools.product(range(n), (-1, 1)):
            zz = z.copy()
            zz[i] = side * (1 - 1e-12)
            value = py.model_nf(zz)
            exact = exact_nf(manifest, zz)
            assert value == pytest.approx(float(exact), rel=1e-12)
            assert 1 - value == pytest.approx(float(1 - exact), rel=1e-6)
            grad = py.model_nf_gradient(zz)
            assert np.all(np.isfinite(grad))
            np.testing.assert_allclose(grad, closed_form(manifest, zz)[1], rtol=1e-8)
            assert c.call("model_nf_gradient", zz)[0] == 0
            zz[i] = side * 1.0
            assert np.isnan(py.model_nf(zz)) and c.call("model_nf", zz)[0] == manifest["errors"]["OUTSIDE_MODEL"]


def test_critical_points_of_proposition_4(case):
    """Dphi~ = 0 at all 2^m points (z*, zeta* + sum_{i in G} pi e_i); the goal is a nondegenerate
    minimum and the 2^m - 1 others are nondegenerate saddles of index |G| (Morse)."""
    py, _, manifest, _ = case
    K, kappa, zg, zetag, n, m = paper(manifest)
    for subset in itertools.product((0, 1), repeat=m):
        z = np.concatenate([zg, zetag + np.pi * np.array(subset, dtype=float)])
        assert np.linalg.norm(py.model_nf_gradient(z)) < 1e-14
        eig = np.linalg.eigvalsh(hessian(py.model_nf_gradient, z))
        assert np.all(np.abs(eig) > 1e-6), eig
        assert int(np.sum(eig < 0)) == sum(subset)
        if not any(subset):
            assert py.model_nf(z) == 0.0
            assert eig.min() > 0


def test_no_other_critical_point(case, rng):
    """Root finding of Dphi~ from random starts lands only on the 2^m points of Proposition 4."""
    from scipy.optimize import root

    py, _, manifest, _ = case
    K, kappa, zg, zetag, n, m = paper(manifest)
    found = 0
    for z0 in random_z(manifest, rng, 40, edge=0.9):
        sol = root(py.model_nf_gradient, z0, jac=lambda z: hessian(py.model_nf_gradient, z, 1e-7), method="hybr")
        if not sol.success or np.any(np.abs(sol.x[:n]) >= 0.999) or np.linalg.norm(py.model_nf_gradient(sol.x)) > 1e-10:
            continue
        found += 1
        np.testing.assert_allclose(sol.x[:n], zg, atol=1e-7)
        offsets = np.mod(sol.x[n:] - zetag + np.pi / 2, np.pi) - np.pi / 2  # multiples of pi
        np.testing.assert_allclose(offsets, 0, atol=1e-7)
    assert found >= 10


def test_nf_gradient_in_q_against_casadi_and_finite_differences(case, rng):
    py, c, manifest, problem = case
    g = problem.geometry
    model = problem.model
    z_of_q = [inline(e, model.image_bindings).xreplace(dict(zip(model.y, g.camera_map))) for e in model.image_to_model]
    phi_bar_q = inline(model.phi_bar, model.model_bindings).xreplace(dict(zip(model.z, z_of_q)))
    phi_bar_q += limit_terms(g.q, manifest)
    phi_q = phi_bar_q / (1 + phi_bar_q)                       # (37), the limits as more box coordinates
    grad_ad = jacobian_function(casadi_function("phi", [("q", g.q)], [phi_q]))
    
    for q in sample_domain(py, 40, rng, 0.2):
        grad = py.nf_gradient(q)
        np.testing.assert_allclose(grad, np.array(grad_ad(q)).ravel(), rtol=1e-9, atol=1e-12)
        fd = np.array([(py.nf(q + 1e-6 * e) - py.nf(q - 1e-6 * e)) / 2e-6 for e in np.eye(q.size)])
        np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-8)
        rc, out = c.call("nf_gradient", q)
        assert rc == 0
        np.testing.assert_allclose(out, grad, rtol=1e-12, atol=1e-15)


def test_circle_terms_keep_their_relative_accuracy_at_the_goal_and_opposite_it():
    """The functions of q read sin^2(d/2) and sin(d) / 2 of d = zeta - zeta* from the point (C, S)
    whose atan2 zeta is (`box_torus.circle_terms`), as the Python target prints them: against
    60-digit arithmetic of the same point, for d from 1e-12 to pi - 1e-12 and points of any length,
    within what an error of 1e-15 in the angle itself allows (as atan2 and a half angle would: the
    goal is a rounded double), and no cancellation beyond it (1 - cos d in floats would lose every
    digit of sin^2(d/2) below d = 1e-8)."""
    import math

    import sympy as sp

    from nfgen.model_space.box_torus import circle_terms

    from nfgen.printing.python import PythonPrinter

    goal = 0.5353981633974483
    C, S = sp.symbols("C S", real=True)
    sq, sc = sp.symbols("sq sc", real=True)
    # each binding as the Python target prints it (its order of operations is what rounds)
    printer = PythonPrinter()
    terms, _ = circle_terms(0, (C, S), goal, sq, sc)
    program = [(str(b), compile(printer.doprint(e), str(b), "eval")) for b, e in terms]
    mp.mp.dps = 60
    worst = 0.0
    for d in (1e-12, 1e-9, 1e-6, 1e-3, 0.5, 1.5, 3.0, math.pi - 1e-6, math.pi - 1e-12, -1e-9, -2.0):
        for length in (1e-3, 1.0, 750.0):
            c, s = length * math.cos(goal + d), length * math.sin(goal + d)
            values = {"C": c, "S": s, "math": math}
            for name, code in program:
                values[name] = eval(code, {}, values)  # noqa: S307 - our own printed expressions
            # the reference: the same double point, its angle and the terms in 60 digits
            delta = mp.atan2(mp.mpf(s), mp.mpf(c)) - mp.mpf(goal)
            exact_sq, exact_sc = mp.sin(delta / 2) ** 2, mp.sin(delta) / 2
            allowed = 1e-14 + 1e-15 / min(abs(d), math.pi - abs(d))
            worst = max(worst, abs(values["sq"] - exact_sq) / abs(exact_sq) / allowed,
                        abs(values["sc"] - exact_sc) / abs(exact_sc) / allowed)
    assert worst < 1.0, worst
