"""The truth model's own reading of `camera.pose` (issue 33): ^wH_c from xyz + rpy, xyz +
quaternion, a 4x4 matrix or a hand-eye file, in numpy -- apart from nfgen's reader
(`nfgen.spec.validate.camera_pose`), whose exact arithmetic it does not share.  A
cv::FileStorage file is read by OpenCV itself where it is installed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from nfgen.simulate.frames import rotation


def world_from_camera(pose: dict, directory: str) -> np.ndarray:
    if "file" in pose:
        return _from_file(Path(directory) / pose["file"], pose.get("R", "R"), pose.get("t", "t"))
    if "matrix" in pose:
        return np.array(pose["matrix"], dtype=float)
    H = np.eye(4)
    H[:3, 3] = pose["xyz"]
    if "rpy" in pose:
        roll, pitch, yaw = pose["rpy"]
        H[:3, :3] = rotation("z", yaw) @ rotation("y", pitch) @ rotation("x", roll)
    else:
        x, y, z, w = np.array(pose["quaternion"], dtype=float) / np.linalg.norm(pose["quaternion"])
        H[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return H


def _from_file(path: Path, r_name: str, t_name: str) -> np.ndarray:
    text = path.read_text()
    if text.startswith("%YAML"):
        try:
            import cv2
        except ImportError:
            cv2 = None
        if cv2 is not None:
            storage = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
            R, t = storage.getNode(r_name).mat(), storage.getNode(t_name).mat()
            storage.release()
            H = np.eye(4)
            H[:3, :3], H[:3, 3] = R, t.ravel()
            return H
        text = "\n".join(text.splitlines()[1:]).replace("!!opencv-matrix", "")
    data = yaml.safe_load(text)
    if r_name in data and t_name in data:
        H = np.eye(4)
        for key, rows, cols in ((r_name, 3, 3), (t_name, 3, 1)):
            node = data[key]
            value = np.array(node["data"] if isinstance(node, dict) else node, dtype=float).reshape(rows, cols)
            if cols == 3:
                H[:3, :3] = value
            else:
                H[:3, 3] = value.ravel()
        return H
    return world_from_camera(data, str(path.parent))
