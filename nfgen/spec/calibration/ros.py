"""A ROS `camera_info` YAML, as camera_calibration writes it:

    image_width: 640
    image_height: 480
    camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
    distortion_model: plumb_bob            # or rational_polynomial, equidistant
    distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
    rectification_matrix: {rows: 3, cols: 3, data: [...]}
    projection_matrix: {rows: 3, cols: 4, data: [fx', 0, cx', Tx, 0, fy', cy', Ty, 0, 0, 1, 0]}

With the spec's `image: raw` (the default) the features are measured in the raw image: K and
the distortion.  With `image: rectified` they are measured in image_proc's rectified image:
the projection matrix's 3x3 part and no distortion (a stereo pair's second camera, Tx or Ty
nonzero, is refused: its rectified frame is not the camera's).
"""

from __future__ import annotations

from nfgen.spec.calibration.common import camera_matrix, lens_of, opencv_matrix, sensor_size
from nfgen.spec.reader import Reader

NAME = "ros"
OPTIONS = ("image",)
MODELS = ("plumb_bob", "rational_polynomial", "equidistant")


def recognises(keys: dict) -> bool:
    return "camera_matrix" in keys and "distortion_model" in keys


def read(r: Reader, tree, options: dict, refuse_option):
    keys = tree.value
    image = options.get("image", "raw")
    if image not in ("raw", "rectified"):
        refuse_option("image", f"expected raw or rectified, got {image!r}",
                      "write `image: raw` (image_raw, the default) or `image: rectified` (image_rect)")
    sensor = sensor_size(r, keys.get("image_width"), keys.get("image_height"), tree.mark, "",
                         "add image_width and image_height (camera_calibration writes them)")
    if image == "rectified":
        if "projection_matrix" not in keys:
            r.fail(tree.mark, "projection_matrix", "a rectified image needs the projection matrix",
                   "add projection_matrix, or measure the features in the raw image (`image: raw`)")
        P = opencv_matrix(r, keys["projection_matrix"], "projection_matrix", [(3, 4)])
        if P[0][3] != 0.0 or P[1][3] != 0.0 or P[2][3] != 0.0:
            r.fail(keys["projection_matrix"].mark, "projection_matrix",
                   f"the projection has a translation ({P[0][3]:g}, {P[1][3]:g}, {P[2][3]:g}): the second camera of a "
                   "stereo pair, whose rectified frame is not its own", "use the first (left) camera's file")
        K = camera_matrix(r, keys["projection_matrix"], "projection_matrix", [row[:3] for row in P])
        return K, sensor, None, "rectified"
    K = camera_matrix(r, keys["camera_matrix"], "camera_matrix",
                      opencv_matrix(r, keys["camera_matrix"], "camera_matrix", [(3, 3)]))
    model = r.string(keys["distortion_model"], "distortion_model")
    if model not in MODELS:
        r.fail(keys["distortion_model"].mark, "distortion_model", f"unknown distortion model {model!r}",
               f"write one of {', '.join(MODELS)}")
    if "distortion_coefficients" not in keys:
        r.fail(tree.mark, "distortion_coefficients", "the file names a distortion model but gives no coefficients",
               "add distortion_coefficients (all zero for an ideal pinhole)")
    node = keys["distortion_coefficients"]
    if isinstance(node.value, list):
        k = r.numbers(node, "distortion_coefficients")
    else:
        D = opencv_matrix(r, node, "distortion_coefficients", [(1, n) for n in range(1, 15)] + [(n, 1) for n in range(1, 15)])
        k = [v for row in D for v in row]
    return K, sensor, lens_of(r, node, "distortion_coefficients", model, k), "raw"
