"""A Kalibr camchain YAML:

    cam0:
      camera_model: pinhole
      intrinsics: [fu, fv, pu, pv]
      distortion_model: radtan          # OpenCV's plumb_bob (k1, k2, r1, r2); or equidistant
      distortion_coeffs: [k1, k2, r1, r2]
      resolution: [752, 480]

The spec's `camera: cam1` picks another camera of the chain (default: the only one).  Kalibr's
omnidirectional and double-sphere models are refused (OpenCV has no undistortion for them here).
"""

from __future__ import annotations

import re

from nfgen.spec.calibration.common import camera_matrix, lens_of, sensor_size
from nfgen.spec.reader import Reader

NAME = "kalibr"
OPTIONS = ("camera",)
MODELS = {"radtan": "plumb_bob", "equidistant": "equidistant"}
CAMERA = re.compile(r"cam[0-9]+\Z")


def recognises(keys: dict) -> bool:
    return any(CAMERA.match(k) and isinstance(v.value, dict) and "intrinsics" in v.value for k, v in keys.items())


def read(r: Reader, tree, options: dict, refuse_option):
    cams = [k for k in tree.value if CAMERA.match(k)]
    name = options.get("camera")
    if name is None:
        if len(cams) != 1:
            missing = f"the camchain has {len(cams)} cameras ({', '.join(cams)})"
            r.fail(tree.mark, "", missing, "say which in the spec: `calibration: {file: ..., camera: cam0}`")
        name = cams[0]
    elif name not in cams:
        refuse_option("camera", f"the camchain has no camera {name!r} (it has {', '.join(cams)})", "name one of them")
    m = r.mapping(tree.value[name], name, ["intrinsics", "distortion_model", "distortion_coeffs", "resolution"],
                  ["camera_model", "T_cam_imu", "T_cn_cnm1", "cam_overlaps", "rostopic", "timeshift_cam_imu"])
    model = r.string(m["camera_model"], f"{name}.camera_model") if "camera_model" in m else "pinhole"
    if model != "pinhole":
        r.fail(m["camera_model"].mark, f"{name}.camera_model", f"the camera model {model!r} is not supported",
               "calibrate with Kalibr's pinhole model (pinhole-radtan or pinhole-equi)")
    fu, fv, pu, pv = r.numbers(m["intrinsics"], f"{name}.intrinsics", length=4)
    K = camera_matrix(r, m["intrinsics"], f"{name}.intrinsics", [[fu, 0.0, pu], [0.0, fv, pv], [0.0, 0.0, 1.0]])
    res = m["resolution"]
    if not (isinstance(res.value, list) and len(res.value) == 2):
        r.fail(res.mark, f"{name}.resolution", "expected [width, height]", "give the image's size in pixels")
    sensor = sensor_size(r, res.value[0], res.value[1], res.mark, f"{name}.resolution", "give [width, height]")
    kind = r.string(m["distortion_model"], f"{name}.distortion_model")
    if kind not in MODELS:
        r.fail(m["distortion_model"].mark, f"{name}.distortion_model", f"unknown distortion model {kind!r}",
               "write radtan or equidistant")
    k = r.numbers(m["distortion_coeffs"], f"{name}.distortion_coeffs", length=4)
    return K, sensor, lens_of(r, m["distortion_coeffs"], f"{name}.distortion_coeffs", MODELS[kind], k), "raw"
