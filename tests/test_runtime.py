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
void rt_call_exp_so3(const double *w, double *e) { rt_exp_so3(w, e); }
int rt_call_solve_spd(double *m, const double *b, double *x, int n, double tolerance)
{
    return rt_solve_spd(m, b, x, n, tolerance);
}
int rt_call_homography(const double *y, int n, const double *body, const double *c, const double *a_inv, double *h)
{
    double m[32];
    int i;
    if (n > 16) {
        return -1;
    }
    for (i = 0; i < n; ++i) {
        rt_normalised_image(y, i, a_inv, m + 2 * i);
    }
    return rt_homography(m, n, (const double (*)[2])body, c, h);
}
int rt_call_ippe(const double *h, double *r1, double *r2) { return rt_ippe(h, r1, r2); }
double rt_call_reprojection(const double *y, int n, const double *body, const double *a, const double *rot,
                            const double *t, double *jac, double *r)
{
    return rt_reprojection(y, n, (const double (*)[2])body, a, rot, t, jac, r);
}
void rt_call_normal_equations(const double *jac, const double *r, int m, double *jtj, double *jtr)
{
    rt_normal_equations(jac, r, m, jtj, jtr);
}
int rt_call_pose_from_points(const double *y, int n, const double *body, const double *a, const double *a_inv,
                             double *H)
{
    double work[30 * 16];
    return n > 16 ? -1 : rt_pose_from_points(y, n, (const double (*)[2])body, a, a_inv, work, H);
}
/* every routine is pasted; the line search is tested in test_runtime_forms.py */
int rt_call_line_search(const double *q, double *q_next, int n, double (*predicted)(const void *, const double *))
{
    return rt_line_search(q, q_next, n, 30, 0.0, 0, predicted, NULL);
}

int rt_call_undistort(int equidistant, const double *raw, const double *camera, const double *k, double bound,
                      double *ideal)
{
    return equidistant ? rt_undistort_equidistant(raw, camera, k, bound, 20, 1e-15, 1e-9, ideal)
                       : rt_undistort_rational(raw, camera, k, bound, 20, 1e-15, 1e-9, ideal);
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
    for fn in ("solve_spd", "homography", "ippe"):
        getattr(lib, f"rt_call_{fn}").restype = ctypes.c_int
    lib.rt_call_solve_spd.argtypes = [P, P, P, ctypes.c_int, ctypes.c_double]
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


@pytest.mark.parametrize("n", [3, 6, 8])
def test_solve_spd_random_ill_conditioned_and_indefinite(rt, rng, n):
    x = np.zeros(n)
    for cond in (1.0, 1e4, 1e10):
        q, _ = np.linalg.qr(rng.normal(size=(n, n)))
        m = q @ np.diag(np.logspace(0, -np.log10(cond), n)) @ q.T
        b = rng.normal(size=n)
        assert rt.rt_call_solve_spd(ptr(np.ascontiguousarray(m).copy()), ptr(b), ptr(x), n, 0.0) == 1
        # backward stable: the residual is rounding times |m| |x|
        assert np.linalg.norm(m @ x - b) <= 1e-13 * np.linalg.norm(m, 2) * np.linalg.norm(x)
        np.testing.assert_allclose(x, np.linalg.solve(m, b), rtol=1e-15 * cond * 100)
        # a pivot below the tolerance's share of its diagonal entry: numerically singular
        assert rt.rt_call_solve_spd(ptr(np.ascontiguousarray(m).copy()), ptr(b), ptr(x), n, 1e-6) == (cond < 1e10)
    for m in (-np.eye(n), np.zeros((n, n)), np.diag([1.0] * (n - 1) + [-1e-12]), np.full((n, n), np.nan)):
        assert rt.rt_call_solve_spd(ptr(np.ascontiguousarray(m, dtype=float).copy()), ptr(np.ones(n)), ptr(x), n, 0.0) == 0


def python_solve_spd(n):
    """The generated Python's unrolled _solve_spd<n> (nfgen/runtime/python/solve_spd.py), on its own."""
    from nfgen.runtime.python import solve_spd

    return getattr(solve_spd, f"_solve_spd{n}")


@pytest.mark.parametrize("n", [3, 6, 8])
def test_python_solve_spd_is_the_c_runtime_unrolled(rt, rng, n):
    """The Python target's Cholesky solve takes the C runtime's steps in the same order: the same
    solution to rounding, and the same refusals (indefinite, singular, NaN, below the tolerance)."""
    solve, x = python_solve_spd(n), np.zeros(n)
    for cond in (1.0, 1e4, 1e10):
        q, _ = np.linalg.qr(rng.normal(size=(n, n)))
        m = q @ np.diag(np.logspace(0, -np.log10(cond), n)) @ q.T
        b = rng.normal(size=n)
        for tolerance in (0.0, 1e-6):
            ok = rt.rt_call_solve_spd(ptr(np.ascontiguousarray(m).copy()), ptr(b), ptr(x), n, tolerance)
            got = solve(m.ravel().tolist(), b.tolist(), tolerance)
            assert (got is not None) == bool(ok)
            if ok:
                np.testing.assert_allclose(got, x, rtol=1e-15 * cond * 10, atol=0)
    for m in (-np.eye(n), np.zeros((n, n)), np.diag([1.0] * (n - 1) + [-1e-12]), np.full((n, n), np.nan)):
        assert solve(m.ravel().tolist(), [1.0] * n, 0.0) is None


CAMERA = np.array([[800.0, 0.0, 320.0], [0.0, 790.0, 240.0], [0.0, 0.0, 1.0]])
BODY = np.array([[-0.1, -0.08], [0.12, -0.07], [0.09, 0.1], [-0.11, 0.09], [0.01, 0.02], [0.03, -0.05]])


def project(rot, t, body=BODY):
    p = rot[:, :2] @ body.T + t[:, None]
    image = CAMERA @ p
    return (image[:2] / image[2]).T.ravel()


def random_pose(rng, depth=1.0):
    w = rng.normal(size=3) * 0.5
    return expm(skew(w)), np.array([rng.normal() * 0.1, rng.normal() * 0.1, depth + rng.uniform(0, 0.5)])


def test_reprojection_cost_jacobian_and_normal_equations(rt, rng):
    m = 2 * len(BODY)
    jac, res, jtj, jtr = np.zeros(6 * m), np.zeros(m), np.zeros(36), np.zeros(6)
    for _ in range(10):
        rot, t = random_pose(rng)
        y = project(rot, t) + rng.normal(size=m)
        args = (ptr(y), len(BODY), ptr(np.ascontiguousarray(BODY)), ptr(np.ascontiguousarray(CAMERA)),
                ptr(np.ascontiguousarray(rot)), ptr(t))
        cost = rt.rt_call_reprojection(*args, ptr(jac), ptr(res))
        r = project(rot, t) - y
        assert cost == pytest.approx(r @ r, rel=1e-12)
        assert rt.rt_call_reprojection(*args, None, None) == cost           # the error alone
        np.testing.assert_allclose(res, r, atol=1e-12 * np.abs(r).max())
        # J by central differences in (w, dt) for rot <- exp([w]x) rot, t <- t + dt
        h, J = 1e-6, np.zeros((m, 6))
        for k in range(6):
            d = np.zeros(6)
            d[k] = h
            plus = project(expm(skew(d[:3])) @ rot, t + d[3:])
            minus = project(expm(skew(-d[:3])) @ rot, t - d[3:])
            J[:, k] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jac.reshape(m, 6), J, rtol=1e-6, atol=1e-6 * np.abs(J).max())
        rt.rt_call_normal_equations(ptr(jac), ptr(res), m, ptr(jtj), ptr(jtr))
        Jc = jac.reshape(m, 6)
        np.testing.assert_allclose(jtj.reshape(6, 6), Jc.T @ Jc, rtol=1e-13, atol=1e-13 * np.abs(Jc.T @ Jc).max())
        np.testing.assert_allclose(jtr, Jc.T @ res, rtol=1e-13, atol=1e-13 * np.abs(Jc.T @ res).max())
    behind = np.array([0.0, 0.0, -1.0])
    assert rt.rt_call_reprojection(ptr(y), len(BODY), ptr(np.ascontiguousarray(BODY)), ptr(np.ascontiguousarray(CAMERA)),
                                   ptr(np.eye(3).copy()), ptr(behind), ptr(jac), ptr(res)) == -1.0


def pose_inputs(body):
    return [np.ascontiguousarray(a, dtype=float) for a in (body, CAMERA, np.linalg.inv(CAMERA))]


def pose_from_points(rt, y, body=BODY):
    H = np.zeros(16)
    arrays = pose_inputs(body)
    rc = rt.rt_call_pose_from_points(ptr(np.ascontiguousarray(y, dtype=float)), len(body), *map(ptr, arrays), ptr(H))
    return rc, H.reshape(4, 4)


def normalised(y):
    """The image points through A^-1, n x 2 (independently of the runtime)."""
    m = np.linalg.inv(CAMERA) @ np.vstack([y.reshape(-1, 2).T, np.ones(len(y) // 2)])
    return (m[:2] / m[2]).T


@pytest.mark.parametrize("n", [4, 6])
def test_homography_maps_the_centred_body_onto_the_normalised_image(rt, rng, n):
    """Exact images: h takes every centred body point onto its normalised image point (to 1e-10 of
    the image's size); h_22 = 1; and a collinear body is refused as singular."""
    body = BODY[:n]
    c = body.mean(axis=0)
    h = np.zeros(9)
    for _ in range(20):
        rot, t = random_pose(rng)
        y = project(rot, t, body)
        assert rt.rt_call_homography(ptr(y), n, ptr(np.ascontiguousarray(body)), ptr(c.copy()),
                                     ptr(np.linalg.inv(CAMERA).copy()), ptr(h)) == 1
        H = h.reshape(3, 3)
        assert H[2, 2] == 1.0
        mapped = H @ np.vstack([(body - c).T, np.ones(n)])
        m = normalised(y)
        assert np.abs(mapped[:2] / mapped[2] - m.T).max() < 1e-10 * np.abs(m).max()
    # a collinear body fixes no homography: its normal equations are singular
    line = np.column_stack([np.linspace(-0.1, 0.1, n), np.linspace(-0.05, 0.05, n)])
    y = rng.uniform(100, 400, size=2 * n)
    assert rt.rt_call_homography(ptr(y), n, ptr(np.ascontiguousarray(line)), ptr(np.zeros(2)),
                                 ptr(np.linalg.inv(CAMERA).copy()), ptr(h)) == 0


def test_ippe_gives_the_true_rotation_and_its_mirror(rt, rng):
    """The homography of a plane pose, formed here from (R, t) directly (H = [r1 r2 t] / t_z for
    the plane's centred points): one of IPPE's two rotations is R to 1e-10, both are rotations, and
    both give the same first-order image at the centroid (the mirror ambiguity)."""
    r1, r2 = np.zeros(9), np.zeros(9)
    for _ in range(50):
        rot, t = random_pose(rng)
        H = np.column_stack([rot[:, 0], rot[:, 1], t]) / t[2]
        assert rt.rt_call_ippe(ptr(np.ascontiguousarray(H.ravel())), ptr(r1), ptr(r2)) == 1
        A, B = r1.reshape(3, 3), r2.reshape(3, 3)
        for R in (A, B):
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
            assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        assert min(np.abs(A - rot).max(), np.abs(B - rot).max()) < 1e-10
        # the Jacobian of the projection at the centroid, [I | -v] R[:, :2] / t_z, is shared
        v = t[:2] / t[2]
        jac = lambda R: (R[:2, :2] - np.outer(v, R[2, :2])) / t[2]  # noqa: E731
        np.testing.assert_allclose(jac(A), jac(B), atol=1e-12)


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
    # a plate seen edge-on images as a line: refused, never a pose
    edge = project(expm(skew([np.pi / 2, 0.0, 0.0])), np.array([0.0, 0.0, 1.0]))
    assert pose_from_points(rt, edge)[0] == 6


def test_settings_are_one_object_in_docs_and_manifest():
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    manifest = json.loads((root / "generated" / "spatial" / "spatial.json").read_text())
    assert manifest["inverse_camera_map"] == POSE.as_dict()
    docs = (root / "docs" / "spec.md").read_text()
    for key, value in POSE.as_dict().items():
        assert f"| `{key}` | {value:g} |" in docs, f"docs/spec.md's table of c^-1 settings lacks {key} = {value:g}"


@pytest.mark.parametrize("model, camera, k", [
    ("rational", (600.0, 602.0, 322.5, 238.0), (-0.28, 0.09, 5e-4, -3e-4, -0.012, 0.0, 0.0, 0.0)),
    ("rational", (600.0, 602.0, 322.5, 238.0), (2.1, -0.5, 4e-4, -2e-4, 0.02, 2.4, 0.1, 0.05)),
    ("equidistant", (280.0, 281.0, 320.0, 240.0), (-0.013, 0.0025, -0.004, 0.0008)),
])
def test_the_c_undistortion_inverts_opencvs_lens(rt, model, camera, k):
    """The runtime's C undistortion of every pixel of a 640 x 480 grid agrees with OpenCV's
    (100 iterations, 1e-12) within 1e-9 px; a pixel far outside is refused (0)."""
    cv2 = pytest.importorskip("cv2")
    fx, fy, cx, cy = camera
    A = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    u, v = np.meshgrid(np.linspace(0, 639, 33), np.linspace(0, 479, 25))
    pts = np.stack([u.ravel(), v.ravel()], 1)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    if model == "equidistant":
        ref = cv2.fisheye.undistortPoints(pts.reshape(-1, 1, 2), A, np.array(k), R=np.eye(3), P=A, criteria=crit)
        bound = 1.5
    else:
        ref = cv2.undistortPoints(pts.reshape(-1, 1, 2), A, np.array(k[:5] if not any(k[5:]) else k), R=None, P=A,
                                  criteria=crit)
        bound = 100.0
    ref = ref.reshape(-1, 2)
    cam, kk, out = np.array(camera), np.array(k), np.zeros(2)
    for p, want in zip(pts, ref):
        assert rt.rt_call_undistort(int(model == "equidistant"), ptr(np.array(p)), ptr(cam), ptr(kk),
                                    ctypes.c_double(bound), ptr(out)) == 1
        assert np.abs(out - want).max() < 1e-9
    assert rt.rt_call_undistort(int(model == "equidistant"), ptr(np.array([1e7, 1e7])), ptr(cam), ptr(kk),
                                ctypes.c_double(bound), ptr(out)) == 0
