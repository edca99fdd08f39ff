"""`camera.pose` (issue 33): the camera frame's pose in the world, as a hand-eye calibration
gives it, instead of `extrinsics` (^cH_w, the world seen from the camera).

    pose: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}        # URDF's fixed-axis rpy
    pose: {xyz: [x, y, z], quaternion: [qx, qy, qz, qw]}   # ROS's order
    pose: {matrix: [[...], [...], [...], [0, 0, 0, 1]]}
    pose: {file: handeye.yaml}       # a `matrix:` or `xyz`/`rpy`/`quaternion` keys, or OpenCV's
                                     # cv::FileStorage YAML with R (3x3) and t (3x1)
    pose: {file: handeye.yaml, R: R_cam2base, t: t_cam2base}   # other node names

The rotation of rpy and of a quaternion is computed at 50 digits and rounded once; a matrix
read as it is must be a rotation to 1e-9 (R^T R = I, det R = 1).  ^cH_w is then [R^T | -R^T t],
exactly, so the generated code is the same on every machine.
"""

from __future__ import annotations

import mpmath

from nfgen import exact
from nfgen.errors import SpecError
from nfgen.spec.calibration.common import open_yaml_file, opencv_matrix
from nfgen.spec.reader import Invalid, Reader
from nfgen.spec.source import Located

#: How far from a rotation a given matrix may be (calibration output is orthonormal to ~1e-15).
ROTATION_TOLERANCE = 1e-9


def read_camera_pose(r: Reader, node: Located, path: str = "camera.pose") -> tuple:
    """^wH_c as a 4x4 tuple of floats, from any of the forms above."""
    m = r.mapping(node, path, [], ["xyz", "rpy", "quaternion", "matrix", "file", "R", "t"])
    if "file" in m:
        if set(m) - {"file", "R", "t"}:
            r.fail(node.mark, path, "give `file` alone (with the names of its `R` and `t` nodes if they differ)",
                   "remove the inline pose, or the file")
        return _from_file(r, m, path)
    if "matrix" in m:
        if len(m) != 1:
            r.fail(node.mark, path, "give `matrix` alone", "remove `xyz`, `rpy` or `quaternion`")
        rows = [r.numbers(row, f"{path}.matrix[{i}]", length=4) for i, row in
                enumerate(r.list_of(m["matrix"], f"{path}.matrix", lambda n, p: n, length=4))]
        if rows[3] != [0.0, 0.0, 0.0, 1.0]:
            r.fail(m["matrix"].mark, f"{path}.matrix", f"the last row is {rows[3]}, not [0, 0, 0, 1]",
                   "give a rigid transform: [[R | t], [0, 0, 0, 1]]")
        return _pose(r, m["matrix"], f"{path}.matrix", [row[:3] for row in rows[:3]], [row[3] for row in rows[:3]])
    if "xyz" not in m or ("rpy" in m) == ("quaternion" in m) or set(m) - {"xyz", "rpy", "quaternion"}:
        r.fail(node.mark, path, "expected `xyz` with one of `rpy` or `quaternion`, or `matrix`, or `file`",
               "write e.g. `pose: {xyz: [1.2, 0.0, 0.8], rpy: [3.14159, 0.0, 1.5708]}`")
    xyz = r.numbers(m["xyz"], f"{path}.xyz", length=3)
    if "rpy" in m:
        rotation = exact.rotation_rpy(r.numbers(m["rpy"], f"{path}.rpy", length=3))
    else:
        q = r.numbers(m["quaternion"], f"{path}.quaternion", length=4)
        if not sum(v * v for v in q) > 1e-12:
            r.fail(m["quaternion"].mark, f"{path}.quaternion", f"the quaternion {q} is zero",
                   "give a unit quaternion [qx, qy, qz, qw]")
        rotation = _quaternion(q)
    return _rigid(rotation, xyz)


def _rigid(rotation, xyz) -> tuple:
    return tuple(tuple(float(rotation[i][j]) for j in range(3)) + (float(xyz[i]),) for i in range(3)) + \
        ((0.0, 0.0, 0.0, 1.0),)


def _quaternion(q) -> list:
    with mpmath.workdps(exact.DIGITS):
        x, y, z, w = (mpmath.mpf(v) for v in q)
        n = mpmath.sqrt(x * x + y * y + z * z + w * w)
        x, y, z, w = x / n, y / n, z / n, w / n
        return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def _pose(r: Reader, node: Located, path: str, R, t) -> tuple:
    """A rotation given whole: checked, kept as written."""
    gram = [[sum(R[k][i] * R[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    off = max(abs(gram[i][j] - (1.0 if i == j else 0.0)) for i in range(3) for j in range(3))
    det = (
        R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
        + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]))
    if not (off <= ROTATION_TOLERANCE and det > 0):
        r.fail(node.mark, path, f"the rotation is not one (|R^T R - I| = {off:.2g}, det R = {det:.6g})",
               "give an orthonormal R with det R = 1 (re-orthonormalize the calibration's output, e.g. by an SVD)")
    return _rigid(R, t)


def _from_file(r: Reader, m: dict, path: str) -> tuple:
    tree, inner, _, _ = open_yaml_file(r, m["file"], f"{path}.file", "hand-eye file")
    try:
        keys = tree.value
        names = {"R": "R", "t": "t"}
        for k in ("R", "t"):
            if k in m:
                names[k] = r.string(m[k], f"{path}.{k}")
        if names["R"] in keys and names["t"] in keys:
            R = opencv_matrix(inner, keys[names["R"]], names["R"], [(3, 3)])
            t = opencv_matrix(inner, keys[names["t"]], names["t"], [(3, 1)])
            return _pose(inner, keys[names["R"]], names["R"], R, [v for row in t for v in row])
        return read_camera_pose(inner, tree, "(hand-eye file)")
    except Invalid:
        raise SpecError(r.diagnostics + inner.diagnostics) from None


