"""The hand-written numerics of nfgen/runtime/c, compiled on their own and checked against numpy
and scipy on random, ill-conditioned and degenerate inputs (issue 10: runtime files are real
source files with their own tests)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from scipy.linalg import expm

from nfgen.harness import compile_shared
from nfgen.runtime import POSE, closure, paste, routines, substitute

CODES = {"NFR_OK": "0", "NFR_ERR_NONFINITE": "1", "NFR_ERR_DEGENERATE_IMAGE": "6", "NFR_ERR_NUMERIC": "5"}

WRAPPERS = r"""
void rt_call_jacobi(double *a, double *v, int n) { rt_jacobi(a, v, n); }
void rt_call_nearest_rotation(const double *m, double *r) { rt_nearest_rotation(m, r); }
void rt_call_exp_so3(const double *w, double *e) { rt_exp_so3(w, e); }
int rt_call_solve6(double *m, const double *b, double *x) { return rt_solve6(m, b, x); }
double rt_call_reprojection(const double *y, int n, const double *body, const double *a, const double *rot,
                            const double *t, double *jtj, double *jtr)
{
    return rt_reprojection(y, n, (const double (*)[2])body, a, rot, t, jtj, jtr);
}
int rt_call_pose_from_points(const double *y, int n, const double *body_raw, const double *body,
                             const double *t_body, const double *a, const double *a_inv, double *H)
{
    return rt_pose_from_points(y, n, (const double (*)[2])body_raw, (const double (*)[3])body, t_body, a, a_inv, H);
}
"""

P = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module")
def rt(tmp_path_factory):
    out = tmp_path_factory.mktemp("runtime")
    source = out / "runtime.c"
    text = paste(sorted(routines()), "rt", CODES)
    source.write_text("#include <math.h>\n#include <stddef.h>\n#include <stdint.h>\n\n" + text + WRAPPERS)
    lib = ctypes.CDLL(str(compile_shared(source, out)))
    lib.rt_call_solve6.restype = ctypes.c_int
    lib.rt_call_reprojection.restype = ctypes.c_double
    lib.rt_call_pose_from_points.restype = ctypes.c_int
    return lib


def ptr(a):
    return a.ctypes.data_as(P)


def test_every_routine_is_declared_and_ordered():
    order = closure(routines())
    for i, name in enumerate(order):
        assert set(routines()[name].requires) <= set(order[:i])
    with pytest.raises(KeyError, match="no runtime routine"):
        closure(["no_such_routine"])
    with pytest.raises(KeyError, match="NFR_NOT_A_SETTING"):
        substitute("x = NFR_NOT_A_SETTING;", "x", {})


def jacobi(rt, a):
    n = a.shape[0]
    work, v = np.ascontiguousarray(a, dtype=float).copy(), np.zeros((n, n))
    rt.rt_call_jacobi(ptr(work), ptr(v), n)
    return np.diag(work).copy(), v


@pytest.mark.parametrize("n", [2, 4, 9])
def test_jacobi_matches_numpy_on_random_symmetric(rt, rng, n):
    for _ in range(20):
        b = rng.normal(size=(n, n))
        a = b + b.T
        w, v = jacobi(rt, a)
        np.testing.assert_allclose(np.sort(w), np.linalg.eigvalsh(a), atol=1e-12 * np.abs(a).max())
        np.testing.assert_allclose(v.T @ v, np.eye(n), atol=1e-13)
        np.testing.assert_allclose(a @ v, v * w, atol=1e-11 * np.abs(a).max())


def test_jacobi_ill_conditioned_and_degenerate(rt, rng):
    q, _ = np.linalg.qr(rng.normal(size=(9, 9)))
    eig = np.logspace(-14, 0, 9)
    w, v = jacobi(rt, q @ np.diag(eig) @ q.T)
    np.testing.assert_allclose(np.sort(w), eig, atol=1e-15)
    # the smallest eigenvector (the DLT's null vector) to the accuracy its gap allows
    assert abs(abs(v[:, np.argmin(w)] @ q[:, 0]) - 1) < 1e-6
    # repeated eigenvalues, a zero and a diagonal matrix: nothing to rotate, V stays orthogonal
    for a in (q @ np.diag([2.0] * 4 + [1.0] * 5) @ q.T, np.zeros((9, 9)), np.diag(np.arange(9.0))):
        w, v = jacobi(rt, a)
        np.testing.assert_allclose(np.sort(w), np.linalg.eigvalsh(a), atol=1e-13)
        np.testing.assert_allclose(v.T @ v, np.eye(9), atol=1e-13)


def polar_rotation(m):
    u, _, vt = np.linalg.svd(m)
    return u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt


def test_nearest_rotation_is_the_polar_factor(rt, rng):
    out = np.zeros(9)
    for scale in (1e-3, 1.0, 1e3):
        for _ in range(30):
            m = rng.normal(size=(3, 3)) * scale
            rt.rt_call_nearest_rotation(ptr(np.ascontiguousarray(m)), ptr(out))
            r = out.reshape(3, 3)
            np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
            assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
            np.testing.assert_allclose(r, polar_rotation(m), atol=1e-9)
    # a rotation is its own nearest rotation, also by a half turn (a quaternion with w = 0)
    for angle in (0.0, 1e-9, 1.0, np.pi):
        rot = expm(np.array([[0, -angle, 0], [angle, 0, 0], [0, 0, 0.0]]))
        rt.rt_call_nearest_rotation(ptr(np.ascontiguousarray(rot)), ptr(out))
        np.testing.assert_allclose(out.reshape(3, 3), rot, atol=1e-12)


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0.0]])


def test_exp_so3_matches_the_matrix_exponential(rt, rng):
    out = np.zeros(9)
    for size in (0.0, 1e-12, 1e-8, 1e-4, 0.5, 3.0, np.pi, 10.0):
        for _ in range(5):
            w = rng.normal(size=3)
            w = w / np.linalg.norm(w) * size
            rt.rt_call_exp_so3(ptr(np.ascontiguousarray(w)), ptr(out))
            np.testing.assert_allclose(out.reshape(3, 3), expm(skew(w)), atol=2e-15 * max(1.0, size))


def test_solve6_random_ill_conditioned_and_indefinite(rt, rng):
    x = np.zeros(6)
    for cond in (1.0, 1e4, 1e10):
        q, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        m = q @ np.diag(np.logspace(0, -np.log10(cond), 6)) @ q.T
        b = rng.normal(size=6)
        assert rt.rt_call_solve6(ptr(np.ascontiguousarray(m).copy()), ptr(b), ptr(x)) == 1
        # backward stable: the residual is rounding times |m| |x|
        assert np.linalg.norm(m @ x - b) <= 1e-13 * np.linalg.norm(m, 2) * np.linalg.norm(x)
        np.testing.assert_allclose(x, np.linalg.solve(m, b), rtol=1e-15 * cond * 100)
    for m in (-np.eye(6), np.zeros((6, 6)), np.diag([1, 1, 1, 1, 1, -1e-12]), np.full((6, 6), np.nan)):
        assert rt.rt_call_solve6(ptr(np.ascontiguousarray(m, dtype=float).copy()), ptr(np.ones(6)), ptr(x)) == 0


CAMERA = np.array([[800.0, 0.0, 320.0], [0.0, 790.0, 240.0], [0.0, 0.0, 1.0]])
BODY = np.array([[-0.1, -0.08], [0.12, -0.07], [0.09, 0.1], [-0.11, 0.09], [0.01, 0.02], [0.03, -0.05]])


def project(rot, t, body=BODY):
    p = rot[:, :2] @ body.T + t[:, None]
    image = CAMERA @ p
    return (image[:2] / image[2]).T.ravel()


def random_pose(rng, depth=1.0):
    w = rng.normal(size=3) * 0.5
    return expm(skew(w)), np.array([rng.normal() * 0.1, rng.normal() * 0.1, depth + rng.uniform(0, 0.5)])


def test_reprojection_cost_and_normal_equations(rt, rng):
    jtj, jtr = np.zeros(36), np.zeros(6)
    for _ in range(10):
        rot, t = random_pose(rng)
        y = project(rot, t) + rng.normal(size=2 * len(BODY))
        args = (ptr(y), len(BODY), ptr(np.ascontiguousarray(BODY)), ptr(np.ascontiguousarray(CAMERA)),
                ptr(np.ascontiguousarray(rot)), ptr(t), ptr(jtj), ptr(jtr))
        cost = rt.rt_call_reprojection(*args)
        r = project(rot, t) - y
        assert cost == pytest.approx(r @ r, rel=1e-12)
        # J by central differences in (w, dt) for rot <- exp([w]x) rot, t <- t + dt
        h, J = 1e-6, np.zeros((r.size, 6))
        for k in range(6):
            d = np.zeros(6)
            d[k] = h
            plus = project(expm(skew(d[:3])) @ rot, t + d[3:])
            minus = project(expm(skew(-d[:3])) @ rot, t - d[3:])
            J[:, k] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jtj.reshape(6, 6), J.T @ J, rtol=1e-6, atol=1e-6 * np.abs(J.T @ J).max())
        np.testing.assert_allclose(jtr, J.T @ r, rtol=1e-6, atol=1e-6 * np.abs(J.T @ r).max())
    behind = np.array([0.0, 0.0, -1.0])
    assert rt.rt_call_reprojection(ptr(y), len(BODY), ptr(np.ascontiguousarray(BODY)), ptr(np.ascontiguousarray(CAMERA)),
                                   ptr(np.eye(3).copy()), ptr(behind), ptr(jtj), ptr(jtr)) == -1.0


def pose_inputs(body):
    centre = body.mean(axis=0)
    scale = np.sqrt(2.0) / np.mean(np.linalg.norm(body - centre, axis=1))
    t_body = np.array([[scale, 0, -scale * centre[0]], [0, scale, -scale * centre[1]], [0, 0, 1.0]])
    normalised = (t_body @ np.column_stack([body, np.ones(len(body))]).T).T
    return [np.ascontiguousarray(a, dtype=float) for a in (body, normalised, t_body, CAMERA, np.linalg.inv(CAMERA))]


def pose_from_points(rt, y, body=BODY):
    H = np.zeros(16)
    arrays = pose_inputs(body)
    rc = rt.rt_call_pose_from_points(ptr(np.ascontiguousarray(y, dtype=float)), len(body), *map(ptr, arrays), ptr(H))
    return rc, H.reshape(4, 4)


@pytest.mark.parametrize("n", [4, 6])
def test_pose_from_points_recovers_the_pose(rt, rng, n):
    body = BODY[:n]
    for _ in range(20):
        rot, t = random_pose(rng)
        rc, H = pose_from_points(rt, project(rot, t, body), body)
        assert rc == 0
        np.testing.assert_allclose(H[:3, :3], rot, atol=1e-9)
        np.testing.assert_allclose(H[:3, 3], t, atol=1e-9)
        np.testing.assert_array_equal(H[3], [0, 0, 0, 1])


def test_pose_from_points_is_least_squares_under_noise(rt, rng):
    """With pixel noise the refined pose is a stationary point of the reprojection error: no
    small motion lowers it (first-order optimality, checked by differences)."""
    for _ in range(10):
        rot, t = random_pose(rng)
        y = project(rot, t) + rng.normal(size=2 * len(BODY)) * 0.5
        rc, H = pose_from_points(rt, y)
        assert rc == 0
        cost = lambda d: np.sum((project(expm(skew(d[:3])) @ H[:3, :3], H[:3, 3] + d[3:]) - y) ** 2)  # noqa: E731
        for k in range(6):
            d = np.zeros(6)
            d[k] = 1e-5
            assert abs(cost(d) - cost(-d)) / 2e-5 < 1e-3 * (1 + cost(np.zeros(6)))


def test_pose_from_points_refuses_degenerate_images(rt, rng):
    rot, t = random_pose(rng)
    y = project(rot, t)
    assert pose_from_points(rt, np.full_like(y, 100.0))[0] == 6                 # coincident
    line = np.column_stack([np.linspace(0, 100, len(BODY)), np.linspace(0, 50, len(BODY))]).ravel()
    assert pose_from_points(rt, line)[0] == 6                                   # collinear
    bad = y.copy()
    bad[0] = np.nan
    rc, H = pose_from_points(rt, bad)
    assert rc == 1 and np.all(np.isnan(H))
    shuffled = y.reshape(-1, 2)[[1, 0, 2, 3, 4, 5]].ravel()                   # no rigid motion explains it
    rc, H = pose_from_points(rt, shuffled)
    assert rc == 6 and np.all(np.isnan(H))


def test_settings_are_one_object_in_docs_and_manifest():
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    manifest = json.loads((root / "generated" / "spatial" / "spatial.json").read_text())
    assert manifest["inverse_camera_map"] == POSE.as_dict()
    docs = (root / "docs" / "spec.md").read_text()
    for key, value in POSE.as_dict().items():
        assert f"| `{key}` | {value:g} |" in docs, f"docs/spec.md's table of c^-1 settings lacks {key} = {value:g}"
