"""`camera.calibration` (issue 34): the camera matrix, the sensor and the lens of a calibrated
camera, read from the file a calibration tool wrote, one module per format:

- `opencv`: cv::FileStorage YAML as `calibrateCamera` tools write it (OpenCV 4's `%YAML:1.0`
  header or OpenCV 5's `%YAML 1.2`; `!!opencv-matrix` the only tag);
- `ros`: a ROS `camera_info` YAML (camera_calibration's output), raw or rectified image;
- `kalibr`: a Kalibr camchain (`cam0: {intrinsics, distortion_model, ...}`).

    calibration: cameras/webcam.yaml                  # the format is recognised from its keys
    calibration: {file: camchain.yaml, camera: cam1}  # Kalibr: which camera (default: the only one)
    calibration: {file: left.yaml, image: rectified}  # ROS: the features are measured in the
                                                      # rectified image (P, no distortion)
    calibration: {file: fisheye.yaml, model: equidistant}   # OpenCV: four coefficients are
                                                      # plumb_bob's unless the file says fisheye

Every mistake is refused with the calibration file's own line and key.
"""

from __future__ import annotations

from nfgen.spec.calibration import kalibr, opencv, ros
from nfgen.spec.calibration.common import Calibration, open_yaml_file
from nfgen.spec.reader import Invalid, Reader
from nfgen.spec.source import Located

FORMATS = (ros, kalibr, opencv)


def read_calibration(r: Reader, node: Located, path: str = "camera.calibration") -> Calibration:
    options = {}
    if isinstance(node.value, dict):
        m = r.mapping(node, path, ["file"], ["image", "camera", "model"])
        options = {k: m[k] for k in ("image", "camera", "model") if k in m}
        file_node = m["file"]
    else:
        file_node = node
    tree, inner, name, sha = open_yaml_file(r, file_node, f"{path}.file" if options or isinstance(node.value, dict)
                                            else path, "calibration file")
    keys = tree.value
    formats = [f for f in FORMATS if f.recognises(keys)]
    if not formats:
        r.fail(file_node.mark, path, f"{name} is no calibration nfgen knows: expected OpenCV's camera_matrix and "
               "distortion_coefficients, ROS's camera_matrix and distortion_model, or Kalibr's cam0.intrinsics",
               "give the YAML file that calibrateCamera, ROS camera_calibration or Kalibr wrote")
    fmt = formats[0]
    for key, value in options.items():
        if key not in fmt.OPTIONS:
            r.fail(value.mark, f"{path}.{key}", f"`{key}` does not apply to a {fmt.NAME} calibration file",
                   f"remove `{key}` (it applies to {', '.join(f.NAME for f in FORMATS if key in f.OPTIONS)})")
    try:
        A, sensor, lens, image = fmt.read(inner, tree, {k: r.string(v, f"{path}.{k}") for k, v in options.items()},
                                          lambda key, message, fix: r.fail(options[key].mark, f"{path}.{key}", message, fix))
    except Invalid:
        r.diagnostics.extend(inner.diagnostics)
        raise
    return Calibration(A=A, sensor=sensor, lens=lens, file=name, format=fmt.NAME, sha256=sha, image=image)


__all__ = ["Calibration", "FORMATS", "read_calibration"]
