"""`camera.pose` (issue 33): the camera's pose in the world, inline (xyz + rpy, xyz + quaternion,
a 4x4 matrix) or from a hand-eye file (a 4x4 matrix in YAML, or OpenCV's cv::FileStorage R and
t), against scipy's rotations and OpenCV's own writer; and the refusals."""

from __future__ import annotations

import numpy as np
import pytest

from nfgen.cli import main
from nfgen.spec import load_spec
from support import ROOT, camera_from_world

PUMA = (ROOT / "specs" / "puma560.yaml").read_text()
LOOK_AT = "    look_at: {eye: [1.7, -0.12, 0.02], target: [0.0, -0.15, -0.01], up: [0.0, 0.0, 1.0]}\n"
EXTRINSICS = "  extrinsics:\n" + LOOK_AT


def _spec(tmp_path, pose_yaml: str):
    assert EXTRINSICS in PUMA
    path = tmp_path / "rig.yaml"
    path.write_text(PUMA.replace(EXTRINSICS, "  pose: " + pose_yaml + "\n"))
    return path


def _world_from_camera():
    return np.linalg.inv(camera_from_world({"eye": [1.7, -0.12, 0.02], "target": [0.0, -0.15, -0.01],
                                            "up": [0.0, 0.0, 1.0]}))


def _extrinsics(path):
    return np.array(load_spec(path).camera.extrinsics)


def test_a_matrix_gives_the_camera_that_look_at_gives(tmp_path):
    H = _world_from_camera()
    path = _spec(tmp_path, "{matrix: " + str([list(map(float, row)) for row in H]) + "}")
    np.testing.assert_allclose(_extrinsics(path), np.array(load_spec(ROOT / "specs" / "puma560.yaml").camera.extrinsics),
                               atol=1e-15)
    assert load_spec(path).setup["camera_mount"]["pose"] == [list(map(float, row)) for row in H]


@pytest.mark.parametrize("form", ["rpy", "quaternion"])
def test_rpy_and_quaternions_against_scipy(tmp_path, rng, form):
    from scipy.spatial.transform import Rotation

    for _ in range(5):
        rpy, xyz = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        rotation = Rotation.from_euler("xyz", rpy)            # extrinsic x, then y, then z: Rz Ry Rx
        value = [float(v) for v in (rpy if form == "rpy" else rotation.as_quat())]       # [x, y, z, w]
        path = _spec(tmp_path, f"{{xyz: {[float(v) for v in xyz]}, {form}: {value}}}")
        H = np.eye(4)
        H[:3, :3], H[:3, 3] = rotation.as_matrix(), xyz
        np.testing.assert_allclose(_extrinsics(path), np.linalg.inv(H), atol=1e-14)


def test_a_hand_eye_file_written_by_opencv(tmp_path):
    cv2 = pytest.importorskip("cv2")
    H = _world_from_camera()
    storage = cv2.FileStorage(str(tmp_path / "handeye.yaml"), cv2.FILE_STORAGE_WRITE)
    storage.write("R_cam2base", H[:3, :3])
    storage.write("t_cam2base", H[:3, 3:])
    storage.release()
    assert (tmp_path / "handeye.yaml").read_text().startswith(("%YAML:1.0", "%YAML 1.2"))   # OpenCV 4, 5
    path = _spec(tmp_path, "{file: handeye.yaml, R: R_cam2base, t: t_cam2base}")
    read = cv2.FileStorage(str(tmp_path / "handeye.yaml"), cv2.FILE_STORAGE_READ)
    R, t = read.getNode("R_cam2base").mat(), read.getNode("t_cam2base").mat()
    assert load_spec(path).setup["camera_mount"]["pose"] == [list(R[i]) + [t[i, 0]] for i in range(3)] + [[0, 0, 0, 1]]
    np.testing.assert_allclose(_extrinsics(path), np.linalg.inv(H), atol=1e-15)


def test_a_hand_eye_file_holding_a_matrix(tmp_path):
    H = _world_from_camera()
    (tmp_path / "mount.yaml").write_text("matrix: " + str([list(map(float, row)) for row in H]) + "\n")
    np.testing.assert_allclose(_extrinsics(_spec(tmp_path, "{file: mount.yaml}")), np.linalg.inv(H), atol=1e-15)


@pytest.mark.parametrize("pose, words", [
    ("{matrix: [[1, 0, 0, 1.7], [0, 1, 0, 0], [0, 0.5, 1, 0], [0, 0, 0, 1]]}", ["not one", "orthonormal"]),
    ("{matrix: [[1, 0, 0, 1.7], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}", ["last row"]),
    ("{matrix: [[-1, 0, 0, 1.7], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}", ["det R"]),
    ("{xyz: [1, 0, 0], quaternion: [0, 0, 0, 0]}", ["zero"]),
    ("{xyz: [1, 0, 0]}", ["one of `rpy` or `quaternion`"]),
    ("{file: nowhere.yaml}", ["no such hand-eye file"]),
])
def test_a_bad_pose_is_refused(tmp_path, capsys, pose, words):
    path = _spec(tmp_path, pose)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words) and "camera.pose" in err and "fix:" in err, err


def test_both_extrinsics_and_pose_are_refused(tmp_path, capsys):
    path = tmp_path / "both.yaml"
    path.write_text(PUMA.replace(EXTRINSICS, EXTRINSICS + "  pose: {xyz: [1, 0, 0], rpy: [0, 0, 0]}\n"))
    assert main(["validate", str(path)]) == 2
    assert "not both" in capsys.readouterr().err


def test_a_hand_eye_file_of_the_wrong_shape_is_refused_at_its_line(tmp_path, capsys):
    (tmp_path / "handeye.yaml").write_text("%YAML:1.0\n---\nR: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                           "   data: [1., 0., 0., 0., 1., 0., 0., 0., 1.]\n"
                                           "t: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [0., 0., 1.]\n")
    assert main(["validate", str(_spec(tmp_path, "{file: handeye.yaml}"))]) == 2
    err = capsys.readouterr().err
    assert "handeye.yaml:" in err and "3x1" in err, err


@pytest.mark.parametrize("form", ["matrix", "file"])
def test_the_truth_model_reads_the_pose_itself(tmp_path, form):
    """simulate's truth (nfgen/simulate/truth_pose.py, numpy and OpenCV's own reader) sees through
    a posed camera what it sees through the look_at camera of specs/puma560.yaml."""
    import yaml
    from nfgen.simulate.truth import Truth

    H = _world_from_camera()
    if form == "file":
        cv2 = pytest.importorskip("cv2")
        storage = cv2.FileStorage(str(tmp_path / "handeye.yaml"), cv2.FILE_STORAGE_WRITE)
        storage.write("R", H[:3, :3])
        storage.write("t", H[:3, 3:])
        storage.release()
        pose = "{file: handeye.yaml}"
    else:
        pose = "{matrix: " + str([list(map(float, row)) for row in H]) + "}"
    posed = yaml.safe_load(_spec(tmp_path, pose).read_text())
    posed["_directory"] = str(tmp_path)
    q = np.array([[0.1, 0.8, -3.0, 0.2, 0.7, 0.3], [-0.3, 0.6, -3.3, -0.4, 1.0, -2.0]])
    np.testing.assert_allclose(Truth(posed).image(q), Truth(yaml.safe_load(PUMA)).image(q), atol=1e-9)
