"""OpenCV's cv::FileStorage calibration YAML, as calibrateCamera tools write it:

    %YAML:1.0                       # OpenCV 4 (OpenCV 5 writes `%YAML 1.2`)
    ---
    image_width: 640
    image_height: 480
    camera_matrix: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
    distortion_coefficients: !!opencv-matrix {rows: 5, cols: 1, dt: d, data: [k1, k2, p1, p2, k3]}

4 or 5 coefficients are plumb_bob's, 8 the rational model's; a fisheye calibration (four
coefficients, `fisheye_model: 1` as OpenCV's camera_calibration sample writes, or the spec's
`model: equidistant`) the equidistant model's.  12 and 14 coefficients (thin prism, tilted
sensor) are refused.
"""

from __future__ import annotations

from nfgen.spec.calibration.common import OPENCV_MATRIX, camera_matrix, lens_of, opencv_matrix, sensor_size
from nfgen.spec.reader import Reader

NAME = "opencv"
OPTIONS = ("model",)
MODELS = {4: "plumb_bob", 5: "plumb_bob", 8: "rational_polynomial"}


def recognises(keys: dict) -> bool:
    return "camera_matrix" in keys and "distortion_model" not in keys


def read(r: Reader, tree, options: dict, refuse_option):
    keys = tree.value
    for key, node in keys.items():
        if node.tag not in (None, OPENCV_MATRIX):   # pragma: no cover (load_text allows no other)
            r.fail(node.mark, key, f"the tag {node.tag} is not cv::FileStorage's", "use !!opencv-matrix")
    K = camera_matrix(r, keys["camera_matrix"], "camera_matrix",
                      opencv_matrix(r, keys["camera_matrix"], "camera_matrix", [(3, 3)]))
    sensor = sensor_size(r, keys.get("image_width"), keys.get("image_height"), tree.mark, "",
                         "add image_width and image_height (calibrateCamera's imageSize) to the file")
    if "distortion_coefficients" not in keys:
        r.fail(tree.mark, "distortion_coefficients", "the file has a camera_matrix but no distortion_coefficients",
               "add the distortion coefficients the calibration estimated (all zero for an ideal pinhole)")
    node = keys["distortion_coefficients"]
    D = opencv_matrix(r, node, "distortion_coefficients", [(n, 1) for n in (4, 5, 8, 12, 14)]
                      + [(1, n) for n in (4, 5, 8, 12, 14)])
    k = [v for row in D for v in row]
    if len(k) in (12, 14):
        r.fail(node.mark, "distortion_coefficients", f"{len(k)} coefficients: the thin-prism and tilted-sensor "
               "models are not supported", "calibrate with the rational model (CALIB_RATIONAL_MODEL, 8 coefficients) "
               "or plumb_bob (5)")
    fisheye = "fisheye_model" in keys and keys["fisheye_model"].value in (1, True)
    model = options.get("model")
    if model is not None and model not in ("plumb_bob", "rational_polynomial", "equidistant"):
        refuse_option("model", f"unknown lens model {model!r}", "write plumb_bob, rational_polynomial or equidistant")
    model = model or ("equidistant" if fisheye else MODELS[len(k)])
    if model == "equidistant" and len(k) != 4:
        r.fail(node.mark, "distortion_coefficients", f"a fisheye (equidistant) calibration has 4 coefficients, got "
               f"{len(k)}", "give the four coefficients of cv::fisheye::calibrate")
    return K, sensor, lens_of(r, node, "distortion_coefficients", model, k), "raw"
