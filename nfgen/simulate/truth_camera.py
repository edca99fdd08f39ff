"""The truth model's own reading of a calibrated camera and a tag (issue 34), apart from nfgen's
readers (`nfgen.spec.calibration`) and lens code (`nfgen.lens`): the calibration file by OpenCV's
cv::FileStorage where it is installed (else as YAML), the lens's distortion of ideal points
written out here once more in numpy, the tag's corners from OpenCV's marker convention.

A feature is in view when its raw pixel lies inside the sensor's rectangle of pixel centres,
[0, W - 1] x [0, H - 1] (or the spec's `fov` box of raw pixels).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml


def read_calibrated(camera: dict, directory: str):
    """(A, lens or None, sensor (W, H)) of a `camera.calibration` or an inline `distortion`; lens
    is (model, coefficients in OpenCV's order)."""
    if "calibration" not in camera:
        dist = camera.get("distortion")
        lens = (dist["model"], [float(v) for v in dist["coefficients"]]) if dist else None
        return None, lens, tuple(camera["sensor"]) if "sensor" in camera else None
    cal = camera["calibration"]
    options = cal if isinstance(cal, dict) else {"file": cal}
    path = Path(directory) / options["file"]
    text = path.read_text()
    if "camera_matrix" in text and "distortion_model" not in text:
        return _opencv(path, text, options)
    data = yaml.safe_load(text)
    if "distortion_model" in data:
        W, H = data["image_width"], data["image_height"]
        if options.get("image", "raw") == "rectified":
            P = np.array(data["projection_matrix"]["data"], dtype=float).reshape(3, 4)
            return P[:, :3], None, (W, H)
        K = np.array(data["camera_matrix"]["data"], dtype=float).reshape(3, 3)
        d = data["distortion_coefficients"]
        return K, _lens(data["distortion_model"], d["data"] if isinstance(d, dict) else d), (W, H)
    cam = data[options.get("camera", next(k for k in data if k.startswith("cam")))]
    fu, fv, pu, pv = cam["intrinsics"]
    model = {"radtan": "plumb_bob", "equidistant": "equidistant"}[cam["distortion_model"]]
    return np.array([[fu, 0.0, pu], [0.0, fv, pv], [0.0, 0.0, 1.0]]), _lens(model, cam["distortion_coeffs"]), \
        tuple(cam["resolution"])


def _opencv(path: Path, text: str, options: dict):
    try:
        import cv2
    except ImportError:
        cv2 = None
    if cv2 is not None:
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
        K, D = fs.getNode("camera_matrix").mat(), fs.getNode("distortion_coefficients").mat().ravel()
        W, H = int(fs.getNode("image_width").real()), int(fs.getNode("image_height").real())
        fisheye = not fs.getNode("fisheye_model").empty() and fs.getNode("fisheye_model").real() == 1
        fs.release()
    else:
        lines = text.split("\n")
        data = yaml.safe_load("\n".join(lines[1:] if lines[0].startswith("%YAML:") else lines)
                              .replace("!!opencv-matrix", ""))
        K = np.array(data["camera_matrix"]["data"], dtype=float).reshape(3, 3)
        D = np.array(data["distortion_coefficients"]["data"], dtype=float)
        W, H, fisheye = data["image_width"], data["image_height"], data.get("fisheye_model") == 1
    model = options.get("model") or ("equidistant" if fisheye else "rational_polynomial" if len(D) == 8 else "plumb_bob")
    return np.asarray(K, dtype=float), _lens(model, D), (W, H)


def _lens(model: str, k):
    k = [float(v) for v in k]
    return None if not any(k) else (model, k)


def distort(lens, A: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The raw pixels of ideal pixels uv (..., 2) under ``lens`` (OpenCV's projectPoints model)."""
    model, k = lens
    x = (uv[..., 0] - A[0, 2]) / A[0, 0]
    y = (uv[..., 1] - A[1, 2]) / A[1, 1]
    r2 = x * x + y * y
    if model == "equidistant":
        r = np.sqrt(r2)
        th = np.arctan(r)
        t2 = th * th
        thd = th * (1 + k[0] * t2 + k[1] * t2 ** 2 + k[2] * t2 ** 3 + k[3] * t2 ** 4)
        s = np.where(r > 1e-12, thd / np.where(r > 1e-12, r, 1.0), 1.0)
        xd, yd = x * s, y * s
    else:
        k = list(k) + [0.0] * (8 - len(k))
        k1, k2, p1, p2, k3, k4, k5, k6 = k
        radial = (1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3) / (1 + k4 * r2 + k5 * r2 ** 2 + k6 * r2 ** 3)
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.stack([A[0, 0] * xd + A[0, 2], A[1, 1] * yd + A[1, 2]], -1)


def tag_points(features: dict) -> np.ndarray:
    """The tag's corners on its frame's face z = 0, in ArucoDetector's order: OpenCV's marker
    frame (x right, y up, z towards the viewer) holds them at (-s/2, s/2), (s/2, s/2),
    (s/2, -s/2), (-s/2, -s/2); the feature frame is it turned half a turn about x (seen from -z)."""
    h = float(features["size"]) / 2
    opencv = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    return opencv * np.array([1.0, -1.0])


def undistort(lens, A: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The ideal pixels of raw pixels uv (..., 2): OpenCV's own undistortPoints (100 iterations,
    1e-12) where it is installed, else OpenCV's fixed-point iteration written out here (as many
    iterations) -- for the image laws, which undistort what they measure (their best form)."""
    pts = np.asarray(uv, dtype=float).reshape(-1, 2)
    model, k = lens
    try:
        import cv2
    except ImportError:
        cv2 = None
    if cv2 is not None:
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
        if model == "equidistant":
            out = cv2.fisheye.undistortPoints(pts.reshape(-1, 1, 2), A, np.array(k), R=np.eye(3), P=A, criteria=crit)
        else:
            out = cv2.undistortPoints(pts.reshape(-1, 1, 2), A, np.array(k), R=None, P=A, criteria=crit)
        return out.reshape(np.shape(uv))
    xd, yd = (pts[:, 0] - A[0, 2]) / A[0, 0], (pts[:, 1] - A[1, 2]) / A[1, 1]
    x, y = xd.copy(), yd.copy()
    for _ in range(100):          # x = x_d / radial(x) minus the tangential part, as OpenCV iterates
        ideal = np.stack([A[0, 0] * x + A[0, 2], A[1, 1] * y + A[1, 2]], -1)
        raw = distort(lens, A, ideal)
        x = x - ((raw[:, 0] - A[0, 2]) / A[0, 0] - xd)
        y = y - ((raw[:, 1] - A[1, 2]) / A[1, 1] - yd)
    return np.stack([A[0, 0] * x + A[0, 2], A[1, 1] * y + A[1, 2]], -1).reshape(np.shape(uv))
