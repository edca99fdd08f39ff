"""The sensor and the lens of a perspective camera (issue 34): from `calibration: FILE`
(`nfgen.spec.calibration`), or typed in as `sensor: [width, height]` and
`distortion: {model, coefficients}`; and the field of view they leave, the ideal image box of
`nfgen.lens.ideal_box` (docs/spec.md, "Calibrated cameras and lens distortion").

A feature is on the sensor when its raw pixel coordinates lie within the centres of the outermost
pixels, [0, W - 1] x [0, H - 1] (pixel centres at integers, OpenCV's convention).
"""

from __future__ import annotations

from nfgen.lens.ideal_box import LensError, ideal_image_box
from nfgen.lens.models import COEFFICIENTS
from nfgen.spec.calibration import read_calibration
from nfgen.spec.calibration.common import lens_of
from nfgen.spec.model import Lens
from nfgen.spec.reader import Reader
from nfgen.spec.source import Located


def read_sensor_and_lens(r: Reader, m: dict, intrinsics):
    """(A, sensor, (model, k) or None, calibration or None) from the camera's mapping ``m``;
    ``intrinsics`` reads `camera.intrinsics` where there is no calibration file."""
    if "calibration" in m:
        for key in ("intrinsics", "distortion", "sensor"):
            if key in m:
                r.fail(m[key].mark, f"camera.{key}", f"`{key}` is given twice: here and by the calibration file",
                       f"remove `{key}` (the calibration file's is used), or the calibration")
        cal = read_calibration(r, m["calibration"])
        return cal.A, cal.sensor, cal.lens, cal
    if "intrinsics" not in m:
        r.fail(m["kind"].mark, "camera.intrinsics", "a pinhole camera needs `intrinsics` or a `calibration` file",
               "add `intrinsics: {fx, fy, cx, cy}`, or `calibration: FILE` (OpenCV, ROS or Kalibr YAML)")
    A = intrinsics(m["intrinsics"])
    sensor = None
    if "sensor" in m:
        w, h = r.list_of(m["sensor"], "camera.sensor", lambda n, p: r.integer(n, p, ge=2, le=100_000), length=2,
                         what="[width, height] in pixels")
        sensor = (w, h)
    lens = None
    if "distortion" in m:
        d = r.mapping(m["distortion"], "camera.distortion", ["model", "coefficients"])
        model = r.string(d["model"], "camera.distortion.model")
        if model not in COEFFICIENTS:
            r.fail(d["model"].mark, "camera.distortion.model", f"unknown lens model {model!r}",
                   f"write one of {', '.join(COEFFICIENTS)}")
        k = r.numbers(d["coefficients"], "camera.distortion.coefficients")
        lens = lens_of(r, d["coefficients"], "camera.distortion.coefficients", model, k)
        if A[0][1] != 0.0:
            r.fail(m["intrinsics"].mark, "camera.intrinsics", "OpenCV's lens models have no skew",
                   "set skew: 0")
        if sensor is None and "fov" not in m:
            r.fail(m["distortion"].mark, "camera.sensor", "a distorted camera needs its sensor's size",
                   "add `sensor: [width, height]` in pixels (or a `fov` box of raw pixels)")
    return A, sensor, lens, None


def sensor_box(r: Reader, m: dict, sensor) -> tuple[float, float, float, float] | None:
    """The raw pixel rectangle of the field of view: `fov`'s y_min/y_max (inside the sensor where
    its size is known), else the whole sensor [0, W - 1] x [0, H - 1]; None without either."""
    if "fov" not in m:
        return None if sensor is None else (0.0, 0.0, float(sensor[0] - 1), float(sensor[1] - 1))
    fov = m["fov"]
    if isinstance(fov.value, dict) and "alpha" in fov.value:
        return None
    f = r.mapping(fov, "camera.fov", ["y_min", "y_max"])
    lo = r.numbers(f["y_min"], "camera.fov.y_min", length=2)
    hi = r.numbers(f["y_max"], "camera.fov.y_max", length=2)
    if sensor is not None and not (0 <= lo[0] < hi[0] <= sensor[0] - 1 and 0 <= lo[1] < hi[1] <= sensor[1] - 1):
        r.fail(fov.mark, "camera.fov", f"the field of view {lo} .. {hi} is not inside the sensor [0, 0] .. "
               f"[{sensor[0] - 1}, {sensor[1] - 1}] (pixel centres)", "leave `fov` out (the whole sensor) or shrink it")
    return (lo[0], lo[1], hi[0], hi[1])


def ideal_box(r: Reader, node: Located, A, lens, box) -> tuple[tuple[float, float], tuple[float, float], Lens]:
    """The ideal image box (y_min, y_max) whose distortion lies inside the raw ``box``, and the Lens."""
    model, k = lens
    try:
        found = ideal_image_box(A, model, k, box)
    except LensError as exc:
        r.fail(node.mark, "camera", f"{exc}",
               "check the calibration (a polynomial fitted to the middle of the image folds over near its corners), "
               "or restrict the field of view with `fov: {y_min: [u, v], y_max: [u, v]}` in raw pixels")
    u0, v0, u1, v1 = found.box
    return (u0, v0), (u1, v1), Lens(model=model, coefficients=tuple(k), sensor_box=tuple(box), bound=found.bound)
