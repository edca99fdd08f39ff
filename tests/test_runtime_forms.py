"""The runtime's three forms of each routine -- nfgen/runtime/c, python and python_batch, the
sources the targets paste in -- on the same random inputs, against each other and against an
independent reference: OpenCV's IPPE for the pose, numpy's solve for Cholesky, scipy's expm for
exp([w]x), finite differences for the reprojection's Jacobian, and a line search written here."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from scipy.linalg import expm

from nfgen.harness import compile_shared
from nfgen.runtime import PYTHON_MARKER, paste, paste_python, python_order, python_routines, routines
from nfgen.runtime.python.standalone import constants
from support import ROOT, load_python

CAMERA = np.array([[800.0, 0.0, 320.0], [0.0, 790.0, 240.0], [0.0, 0.0, 1.0]])
BODY = np.array([[-0.1, -0.08], [0.12, -0.07], [0.09, 0.1], [-0.11, 0.09], [0.01, 0.02], [0.03, -0.05]])
CODES = {"NFR_OK": "0", "NFR_ERR_NONFINITE": "1", "NFR_ERR_DEGENERATE_IMAGE": "6", "NFR_ERR_NUMERIC": "5"}
P = ctypes.POINTER(ctypes.c_double)
PREDICTED = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p, P)


def forms(folder: str, body=BODY, camera=CAMERA) -> dict:
    """A namespace holding the whole Python (or python-batch) runtime pasted as a generated module
    pastes it, with the module names the templates define for ``body`` and ``camera``."""
    space = {"math": math, "np": np, **constants(body - body.mean(axis=0), camera)}
    names = python_order(sorted(python_routines(folder)), folder)
    exec(paste_python(names, folder), space)  # noqa: S102 - the project's own runtime source
    return space


@pytest.fixture(scope="module")
def c_runtime(tmp_path_factory):
    out = tmp_path_factory.mktemp("runtime_forms")
    source = out / "rt.c"
    wrappers = r"""
int rt_pose(const double *y, int n, const double *body, const double *a, const double *a_inv, double *H)
{
    double work[30 * 16];
    return n > 16 ? -1 : rt_pose_from_points(y, n, (const double (*)[2])body, a, a_inv, work, H);
}
int rt_solve(double *m, const double *b, double *x, int n, double tolerance) { return rt_solve_spd(m, b, x, n, tolerance); }
void rt_exp(const double *w, double *e) { rt_exp_so3(w, e); }
int rt_search(const double *q, double *q_next, int n, int halvings, double phi_measured, int recovering,
              double (*predicted)(const void *, const double *), const void *context)
{
    return rt_line_search(q, q_next, n, halvings, phi_measured, recovering, predicted, context);
}
int rt_undistort(int equidistant, const double *raw, const double *camera, const double *k, double bound,
                 double *ideal)
{
    return equidistant ? rt_undistort_equidistant(raw, camera, k, bound, 20, 1e-15, 1e-9, ideal)
                       : rt_undistort_rational(raw, camera, k, bound, 20, 1e-15, 1e-9, ideal);
}
"""
    source.write_text("#include <math.h>\n#include <stddef.h>\n#include <stdint.h>\n\n"
                      + paste(sorted(routines()), "rt", CODES) + wrappers)
    lib = ctypes.CDLL(str(compile_shared(source, out)))
    lib.rt_pose.restype = lib.rt_solve.restype = lib.rt_search.restype = ctypes.c_int
    lib.rt_solve.argtypes = [P, P, P, ctypes.c_int, ctypes.c_double]
    lib.rt_search.argtypes = [P, P, ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_int, PREDICTED, ctypes.c_void_p]
    return lib


def ptr(a):
    return np.ascontiguousarray(a, dtype=float).ctypes.data_as(P)


def random_pose(rng, depth=1.0):
    w = rng.normal(size=3) * 0.3
    rot = expm(np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]))
    return rot, np.array([rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), depth + rng.uniform(0, 0.5)])


def project(rot, t, body=BODY):
    p = rot[:, :2] @ (body - body.mean(axis=0)).T + t[:, None]
    uv = CAMERA @ p
    return (uv[:2] / uv[2]).T.ravel()


def test_every_python_runtime_file_imports_alone_and_matches_a_c_file():
    import importlib

    for folder in ("python", "python_batch"):
        table = python_routines(folder)
        assert set(table) <= set(routines()), set(table) - set(routines())     # named like the C files
        for name in table:
            module = importlib.import_module(f"nfgen.runtime.{folder}.{name}")
            text = (ROOT / "nfgen" / "runtime" / folder / f"{name}.py").read_text()
            assert PYTHON_MARKER in text and module.__doc__


def test_the_generated_module_holds_the_pasted_runtime_and_the_same_constants():
    """The committed spatial module pastes the runtime verbatim, and its module-level constants are
    `standalone.constants` of its own body and camera."""
    text = (ROOT / "generated" / "spatial" / "spatial.py").read_text()
    assert paste_python(python_order(["pose_from_points"], "python"), "python") in text
    module = load_python(ROOT / "generated" / "spatial" / "spatial.py", "spatial_forms")
    mine = constants(module._BODY, module._A)
    for key, value in mine.items():
        if hasattr(module, key):
            np.testing.assert_allclose(np.asarray(getattr(module, key), dtype=float), np.asarray(value, dtype=float),
                                       rtol=1e-15, atol=1e-15, err_msg=key)


def test_pose_from_points_three_forms_and_opencv(c_runtime, rng):
    cv2 = pytest.importorskip("cv2")
    scalar, batch = forms("python"), forms("python_batch")
    centred = BODY - BODY.mean(axis=0)
    images, poses = [], []
    for _ in range(40):
        rot, t = random_pose(rng)
        images.append(project(rot, t) + rng.normal(size=2 * len(BODY)) * 0.3)
        poses.append((rot, t))
    stacked = batch["_stacked_pose_from_points"](np.array(images).reshape(len(images), -1, 2))
    flips = 0
    for y, (rot, t), Hb in zip(images, poses, stacked):
        Hs = scalar["_pose_from_points"](y.reshape(-1, 2))
        Hc = np.zeros(16)
        assert c_runtime.rt_pose(ptr(y), len(BODY), ptr(centred), ptr(CAMERA), ptr(np.linalg.inv(CAMERA)), ptr(Hc)) == 0
        Hc = Hc.reshape(4, 4)
        np.testing.assert_allclose(Hs, Hc, atol=1e-9)
        np.testing.assert_allclose(Hb, Hc, atol=1e-8)       # the batched sums round otherwise
        # OpenCV's IPPE on the same pixels, refined by its own iterative minimiser: the same
        # least-squares pose where it picks the same branch of the planar ambiguity
        obj = np.column_stack([centred, np.zeros(len(BODY))])
        ok, rvec, tvec = cv2.solvePnP(obj, y.reshape(-1, 1, 2), CAMERA, None, flags=cv2.SOLVEPNP_IPPE)
        assert ok
        rvec, tvec = cv2.solvePnPRefineLM(obj, y.reshape(-1, 1, 2), CAMERA, None, rvec, tvec,
                                          (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-14))
        R_cv = cv2.Rodrigues(rvec)[0]
        if np.abs(R_cv - Hc[:3, :3]).max() > 1e-3:
            flips += 1
            continue
        # nfgen's Gauss-Newton stops once the step left is below PoseSettings.converged (1e-6), so
        # the two least-squares poses agree to about that, not to rounding
        np.testing.assert_allclose(Hc[:3, :3], R_cv, atol=1e-5)
        np.testing.assert_allclose(Hc[:3, 3], tvec.ravel(), atol=1e-5)
        assert np.abs(Hc[:3, :3] - rot).max() < 0.2     # near the truth: a 0.2 m plate's tilt is weakly observed
    assert flips <= 2, flips


@pytest.mark.parametrize("n", [3, 6, 8])
def test_solve_spd_three_forms_and_numpy(c_runtime, rng, n):
    scalar, batch = forms("python"), forms("python_batch")
    solve = scalar[f"_solve_spd{n}"]
    Ms, bs = [], []
    for cond in (1.0, 1e3, 1e8):
        q, _ = np.linalg.qr(rng.normal(size=(n, n)))
        Ms.append(q @ np.diag(np.logspace(0, -np.log10(cond), n)) @ q.T)
        bs.append(rng.normal(size=n))
    Ms.append(-np.eye(n))                                   # indefinite: every form refuses
    bs.append(np.ones(n))
    xb, solved = batch["_stacked_spd_solve"](np.array(Ms), np.array(bs))
    for k, (M, b) in enumerate(zip(Ms, bs)):
        x = np.zeros(n)
        ok = c_runtime.rt_solve(ptr(M.copy()), ptr(b), x.ctypes.data_as(P), n, 0.0)
        got = solve(M.ravel().tolist(), b.tolist(), 0.0)
        assert bool(ok) == (got is not None) == bool(solved[k])
        if ok:
            ref = np.linalg.solve(M, b)
            cond = np.linalg.cond(M)
            for form in (x, np.array(got), xb[k]):
                np.testing.assert_allclose(form, ref, rtol=1e-13 * cond, atol=1e-13 * cond * np.abs(ref).max())


def test_exp_so3_three_forms_and_expm(c_runtime, rng):
    scalar, batch = forms("python"), forms("python_batch")
    ws = np.vstack([rng.normal(size=(20, 3)), [[0.0, 0.0, 0.0], [1e-9, 0.0, 0.0], [math.pi, 0.0, 0.0]]])
    stacked = batch["_stacked_exp_so3"](ws)
    for w, Eb in zip(ws, stacked):
        ref = expm(np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]))
        Ec = np.zeros(9)
        c_runtime.rt_exp(ptr(w), Ec.ctypes.data_as(P))
        for form in (scalar["_exp_so3"](*w.tolist()), Ec.reshape(3, 3), Eb):
            np.testing.assert_allclose(form, ref, atol=1e-14)


def test_reprojection_scalar_and_batch_against_finite_differences(rng):
    scalar, batch = forms("python"), forms("python_batch")
    for _ in range(10):
        rot, t = random_pose(rng)
        y = project(rot, t) + rng.normal(size=2 * len(BODY))
        cost, J, r = scalar["_reprojection"](y.reshape(-1, 2).tolist(), rot, t)
        costs, parts = batch["_stacked_reprojection"](y.reshape(1, -1, 2), rot[None], t[None])
        np.testing.assert_allclose(costs[0], cost, rtol=1e-13)
        np.testing.assert_allclose(batch["_stacked_jacobian"](parts)[0], J, rtol=1e-12, atol=1e-9)
        assert cost == pytest.approx(float(r @ r), rel=1e-14)
        for k in range(6):                                  # J against central differences of r
            d = np.zeros(6)
            d[k] = 1e-6
            step = lambda s: scalar["_reprojection"](y.reshape(-1, 2).tolist(),  # noqa: E731
                                                     expm(np.array([[0, -s[2], s[1]], [s[2], 0, -s[0]], [-s[1], s[0], 0]])) @ rot,
                                                     t + s[3:])[2]
            np.testing.assert_allclose((step(d) - step(-d)) / 2e-6, J[:, k], rtol=1e-5, atol=1e-3)


def line_search_reference(q, q_next, halvings, phi_measured, recovering, predicted):
    """The rule of Section 5.3's line search, written apart from the runtime."""
    q, step = np.array(q), np.array(q_next) - np.array(q)
    for k in range(halvings):
        candidate = q + step * 0.5 ** k
        phi = predicted(candidate)
        if math.isfinite(phi) and (recovering or phi < phi_measured):
            return 1, candidate
    return 0, q


@pytest.mark.parametrize("recovering", [0, 1])
def test_line_search_against_the_rule(c_runtime, rng, recovering):
    """The C runtime's line search halves, accepts and holds as the rule says, on a bowl whose
    lower part is NaN outside a ball (D) and a measured phi that some halvings undercut."""
    for _ in range(50):
        n = int(rng.integers(1, 7))
        q = rng.normal(size=n)
        q_next = q + rng.normal(size=n) * rng.choice([0.1, 1.0, 10.0])
        radius = rng.uniform(0.5, 3.0)
        phi_measured = float(rng.uniform(0.0, 5.0))

        def bowl(x):
            return float(np.sum(x * x)) if np.sum(x * x) < radius ** 2 else math.nan

        def predicted(_, p):
            return bowl(np.ctypeslib.as_array(p, shape=(n,)))

        out = np.array(q_next)
        rc = c_runtime.rt_search(ptr(q), out.ctypes.data_as(P), n, 30, phi_measured, recovering,
                                 PREDICTED(predicted), None)
        want_rc, want = line_search_reference(q, q_next, 30, phi_measured, recovering, bowl)
        assert rc == want_rc
        np.testing.assert_allclose(out, want, rtol=0, atol=1e-13 * (1 + np.abs(want).max()))


@pytest.mark.parametrize("model, camera, k", [
    ("rational_polynomial", (600.0, 602.0, 322.5, 238.0), (2.1, -0.5, 4e-4, -2e-4, 0.02, 2.4, 0.1, 0.05)),
    ("equidistant", (280.0, 281.0, 320.0, 240.0), (-0.013, 0.0025, -0.004, 0.0008)),
])
def test_undistortion_three_forms_and_opencv(c_runtime, rng, model, camera, k):
    """The three forms of undistort_rational / undistort_equidistant on random raw pixels of a
    640 x 480 sensor agree with each other to 1e-12 px and with OpenCV (100 iterations, 1e-12)
    to 1e-9 px."""
    cv2 = pytest.importorskip("cv2")
    name = "undistort_equidistant" if model == "equidistant" else "undistort_rational"
    scalar, batch = forms("python")[f"_{name}"], forms("python_batch")[f"_{name}"]
    bound = 1.5 if model == "equidistant" else 100.0
    fx, fy, cx, cy = camera
    A = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    pts = rng.uniform([0, 0], [639, 479], size=(200, 2))
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    if model == "equidistant":
        ref = cv2.fisheye.undistortPoints(pts.reshape(-1, 1, 2), A, np.array(k), R=np.eye(3), P=A, criteria=crit)
    else:
        ref = cv2.undistortPoints(pts.reshape(-1, 1, 2), A, np.array(k), R=None, P=A, criteria=crit)
    ref = ref.reshape(-1, 2)
    u, v, ok = batch(pts[:, 0], pts[:, 1], camera, k, bound, 20, 1e-15, 1e-9)
    assert ok.all() and np.abs(np.stack([u, v], 1) - ref).max() < 1e-9
    out = np.zeros(2)
    for p, want, bu, bv in zip(pts, ref, u, v):
        one = scalar(float(p[0]), float(p[1]), camera, k, bound, 20, 1e-15, 1e-9)
        assert one is not None and abs(one[0] - bu) < 1e-12 and abs(one[1] - bv) < 1e-12
        assert c_runtime.rt_undistort(int(model == "equidistant"), ptr(p), ptr(camera), ptr(k),
                                      ctypes.c_double(bound), out.ctypes.data_as(P)) == 1
        assert abs(out[0] - bu) < 1e-12 and abs(out[1] - bv) < 1e-12
