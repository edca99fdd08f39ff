"""What the calibration formats share: opening a YAML file with the spec's diagnostics, the
record they give (`Calibration`), OpenCV's matrices, the checks of K, the sensor and the lens."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from nfgen.errors import SpecError
from nfgen.spec.reader import Invalid, Reader
from nfgen.spec.source import Located, load_text, read_file

MAX_FILE_BYTES = 1_000_000
#: The one tag a calibration file may carry: cv::FileStorage's matrices.
OPENCV_MATRIX = "tag:yaml.org,2002:opencv-matrix"


@dataclass(frozen=True)
class Calibration:
    """What a calibration file says of a camera: ``A`` (3x3), ``sensor`` (width, height) [px],
    ``lens`` ((model, coefficients) in OpenCV's order, or None), and where it came from."""

    A: tuple
    sensor: tuple[int, int]
    lens: tuple[str, tuple[float, ...]] | None
    file: str
    format: str
    sha256: str
    image: str = "raw"

    def as_dict(self) -> dict:
        return {"file": self.file, "format": self.format, "image": self.image, "sha256": self.sha256}


def open_yaml_file(r: Reader, node: Located, path: str, what: str) -> tuple[Located, Reader, str, str]:
    """The YAML file named by ``node`` (relative to the spec's directory) as a `Located` tree, with
    a `Reader` whose diagnostics name that file, its name and its sha256.  cv::FileStorage's
    `%YAML:1.0` header line is read as blank (so that line numbers stay the file's own)."""
    name = r.string(node, path, max_length=400)
    file = Path(r.file).parent / name
    if not file.exists():
        r.fail(node.mark, path, f"no such {what} {file}", "give its path relative to the spec's directory")
    try:
        data = read_file(file, MAX_FILE_BYTES, f"the {what}", "give the calibration's matrices only")
        text = data.decode("utf-8")
    except SpecError as exc:
        r.diagnostics.extend(exc.diagnostics)
        raise Invalid(path) from None
    except UnicodeDecodeError:
        r.fail(node.mark, path, f"the {what} {file} is not UTF-8 text", "give the YAML file the calibration tool wrote")
    lines = text.split("\n")
    if lines and lines[0].startswith("%YAML:"):
        lines[0] = ""
    try:
        tree = load_text("\n".join(lines), str(file), mapping_tags=frozenset({OPENCV_MATRIX}))
    except SpecError as exc:
        r.diagnostics.extend(exc.diagnostics)
        raise Invalid(path) from None
    if not isinstance(tree.value, dict):
        r.fail(node.mark, path, f"the {what} {file} holds no mapping", "give the YAML file the calibration tool wrote")
    return tree, Reader(str(file)), name, hashlib.sha256(data).hexdigest()


def opencv_matrix(r: Reader, node: Located, path: str, shapes) -> list[list[float]]:
    """A matrix {rows, cols, dt, data} (cv::FileStorage's, with or without its tag; ROS's) or a
    list of rows, of one of ``shapes`` ((rows, cols) pairs)."""
    if isinstance(node.value, list) and node.value and isinstance(node.value[0].value, list):
        rows = [r.numbers(row, f"{path}[{i}]") for i, row in enumerate(node.value)]
        shape = (len(rows), len(rows[0]))
        if any(len(row) != shape[1] for row in rows):
            r.fail(node.mark, path, "the rows have different lengths", "give a rectangular matrix")
        data = [v for row in rows for v in row]
    else:
        m = r.mapping(node, path, ["rows", "cols", "data"], ["dt"])
        shape = (r.integer(m["rows"], f"{path}.rows", ge=1), r.integer(m["cols"], f"{path}.cols", ge=1))
        if "dt" in m and r.string(m["dt"], f"{path}.dt") not in ("d", "f"):
            r.fail(m["dt"].mark, f"{path}.dt", f"expected the element type d or f, got {m['dt'].value!r}",
                   "save the calibration's matrices as doubles (dt: d)")
        data = r.numbers(m["data"], f"{path}.data")
        if len(data) != shape[0] * shape[1]:
            r.fail(m["data"].mark, f"{path}.data", f"{len(data)} numbers for a {shape[0]}x{shape[1]} matrix",
                   f"give rows x cols = {shape[0] * shape[1]} numbers")
    if shape not in shapes:
        want = " or ".join(f"{a}x{b}" for a, b in shapes)
        r.fail(node.mark, path, f"expected a {want} matrix, got {shape[0]}x{shape[1]}", f"give the {want} matrix")
    return [data[i * shape[1]:(i + 1) * shape[1]] for i in range(shape[0])]


def camera_matrix(r: Reader, node: Located, path: str, K) -> tuple:
    """K checked: (fx, s, cx; 0, fy, cy; 0, 0, 1) with fx, fy > 0 and no skew (OpenCV's models have none)."""
    if K[2] != [0.0, 0.0, 1.0] or K[1][0] != 0.0:
        r.fail(node.mark, path, f"the camera matrix's rows {K[1]}, {K[2]} are not (0, fy, cy) and (0, 0, 1)",
               "give the 3x3 intrinsic matrix the calibration wrote")
    if not (K[0][0] > 0 and K[1][1] > 0):
        r.fail(node.mark, path, f"the focal lengths fx = {K[0][0]:g}, fy = {K[1][1]:g} must be positive",
               "give the camera matrix of the calibration")
    if K[0][1] != 0.0:
        r.fail(node.mark, path, f"the camera matrix has a skew {K[0][1]:g}; OpenCV's lens models have none",
               "calibrate without skew (OpenCV never estimates it), or set it to 0")
    return tuple(tuple(float(v) for v in row) for row in K)


def sensor_size(r: Reader, width: Located | None, height: Located | None, mark, path: str, fix: str) -> tuple[int, int]:
    if width is None or height is None:
        r.fail(mark, path, "the file does not give the image's size", fix)
    return (r.integer(width, f"{path}.width" if path else "image_width", ge=2, le=100_000),
            r.integer(height, f"{path}.height" if path else "image_height", ge=2, le=100_000))


def lens_of(r: Reader, node: Located, path: str, model: str, coefficients) -> tuple[str, tuple[float, ...]] | None:
    """(model, coefficients), None where every coefficient is zero (a pinhole)."""
    from nfgen.lens.models import COEFFICIENTS

    want = len(COEFFICIENTS[model])
    k = [float(v) for v in coefficients]
    if model == "plumb_bob" and len(k) == 4:
        k.append(0.0)
    if len(k) != want:
        r.fail(node.mark, path, f"the {model} model has {want} coefficients ({', '.join(COEFFICIENTS[model])}), "
               f"got {len(k)}", f"give the {want} coefficients in OpenCV's order")
    return None if not any(k) else (model, tuple(k))
