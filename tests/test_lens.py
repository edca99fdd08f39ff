"""Lens distortion (issue 34) against OpenCV: the generated undistort_points of each of the three
models in all three forms agrees with cv2.undistortPoints (tight criteria) over the whole
sensor, the ideal image box distorts inside the sensor (and not by a margin: grown by 0.05 px
it leaks), and the functions of the image take raw pixels."""

from pathlib import Path

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from conftest import generated_dir  # noqa: E402
from nfgen.harness import CModule, compile_shared, load_python, manifest_of  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RIGS = {"plumb_bob": ROOT / "specs" / "spatial_tag.yaml",
        "rational_polynomial": ROOT / "tests" / "rigs" / "spatial_tag_rational.yaml",
        "equidistant": ROOT / "tests" / "rigs" / "spatial_tag_fisheye.yaml"}
CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)


@pytest.fixture(scope="module", params=sorted(RIGS))
def rig(request, build_dir):
    out = generated_dir(RIGS[request.param])
    manifest = manifest_of(out)
    name = manifest["name"]
    py = load_python(out / f"{name}.py", f"{name}_lens")
    batch = load_python(out / f"{name}_batch.py", f"{name}_lens_batch") if (out / f"{name}_batch.py").exists() else None
    c = CModule(compile_shared(out / f"{name}.c", build_dir), manifest)
    setup = manifest["setup"]
    A = np.array(setup["camera_matrix"])
    D = np.array(setup["distortion"]["coefficients"])
    assert setup["distortion"]["model"] == request.param
    return request.param, py, batch, c, setup, A, D


def opencv_undistort(model, pts, A, D):
    pts = np.asarray(pts, dtype=float).reshape(-1, 1, 2)
    if model == "equidistant":
        return cv2.fisheye.undistortPoints(pts, A, D, R=np.eye(3), P=A, criteria=CRITERIA).reshape(-1, 2)
    return cv2.undistortPoints(pts, A, D, R=None, P=A, criteria=CRITERIA).reshape(-1, 2)


def opencv_distort(model, ideal, A, D):
    x = np.c_[(ideal - A[:2, 2]) / np.diag(A)[:2], np.ones(len(ideal))].reshape(-1, 1, 3)
    if model == "equidistant":
        return cv2.fisheye.projectPoints(x, np.zeros(3), np.zeros(3), A, D)[0].reshape(-1, 2)
    return cv2.projectPoints(x, np.zeros(3), np.zeros(3), A, D)[0].reshape(-1, 2)


def sensor_grid(setup):
    W, H = setup["sensor"]
    u, v = np.meshgrid(np.linspace(0, W - 1, 41), np.linspace(0, H - 1, 31))
    return np.stack([u.ravel(), v.ravel()], 1)


def test_undistort_points_agrees_with_opencv_over_the_whole_sensor(rig):
    model, py, batch, c, setup, A, D = rig
    pts = sensor_grid(setup)
    pts = pts[: len(pts) // 4 * 4]
    ref = opencv_undistort(model, pts, A, D)
    ys = pts.reshape(-1, 8)
    scalar = np.array([py.undistort_points(y) for y in ys]).reshape(-1, 2)
    assert np.abs(scalar - ref).max() < 1e-9
    if batch is not None:
        assert np.abs(batch.undistort_points(ys).reshape(-1, 2) - ref).max() < 1e-9
    for y, want in zip(ys, ref.reshape(-1, 8)):
        rc, out = c.call("undistort_points", y)
        assert rc == 0 and np.abs(out - want).max() < 1e-9


def test_undistort_points_refuses_what_it_cannot_invert(rig):
    model, py, batch, c, setup, A, D = rig
    far = np.array([1e7, 1e7] * 4)
    assert np.all(np.isnan(py.undistort_points(far)))
    rc, out = c.call("undistort_points", far)
    assert rc == c.errors["UNDISTORT"] and np.all(np.isnan(out))
    rc, _ = c.call("undistort_points", np.array([np.nan] + [100.0] * 7))
    assert rc == c.errors["NONFINITE"]


def test_the_ideal_box_distorts_inside_the_sensor_and_is_tight(rig):
    model, py, batch, c, setup, A, D = rig
    u0, v0, u1, v1 = setup["ideal_image_box"]
    W, H = setup["sensor"]
    t = np.linspace(0.0, 1.0, 40001)
    boundary = np.concatenate([np.c_[u0 + (u1 - u0) * t, np.full_like(t, v0)], np.c_[u0 + (u1 - u0) * t, np.full_like(t, v1)],
                               np.c_[np.full_like(t, u0), v0 + (v1 - v0) * t], np.c_[np.full_like(t, u1), v0 + (v1 - v0) * t]])
    raw = opencv_distort(model, boundary, A, D)
    assert raw[:, 0].min() >= 0 and raw[:, 1].min() >= 0
    assert raw[:, 0].max() <= W - 1 and raw[:, 1].max() <= H - 1
    # each side touches the sensor's edge within 1e-3 px (the box is the largest of its construction)
    assert -1e-3 < raw[:, 0].min() and raw[:, 0].max() > W - 1 - 1e-3
    assert -1e-3 < raw[:, 1].min() and raw[:, 1].max() > H - 1 - 1e-3
    grown = np.concatenate([boundary[: 2 * len(t)] + [0, -0.05], boundary[2 * len(t):] + [-0.05, 0]])
    leaked = opencv_distort(model, grown, A, D)
    assert leaked[:, 0].min() < 0 or leaked[:, 1].min() < 0


def test_the_functions_of_the_image_take_raw_pixels(rig):
    model, py, batch, c, setup, A, D = rig
    q = np.array(py.Q_GOAL if hasattr(py, "Q_GOAL") else [0.05, -0.03, 1.0, 0.2, -0.1, 0.4])
    ideal = py.camera_map(q)
    raw = opencv_distort(model, ideal.reshape(-1, 2), A, D).ravel()
    assert np.abs(raw - ideal).max() > 0.01                 # the lens moves the corners
    assert np.allclose(py.image_to_model(raw), py.model_map(q), atol=1e-8)
    assert np.allclose(py.pose_from_image(raw), py.model_to_pose(py.model_map(q)), atol=1e-9)
    rc, u = c.call("control_from_image", raw, q, np.zeros(6))
    assert rc == 0 and np.allclose(u, py.control(q, np.zeros(6)), atol=1e-8)
