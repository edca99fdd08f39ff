"""The manifest's `setup` and `nfgen validate --explain` (issue 33): what nfgen understood of
each committed spec, held against the spec's own numbers computed here."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from nfgen.cli import main
from support import ALL_SPECS, ROOT, camera_from_world


@pytest.mark.parametrize("path", ALL_SPECS, ids=[p.stem for p in ALL_SPECS])
def test_the_setup_says_what_the_spec_says(path):
    spec = yaml.safe_load(path.read_text())
    setup = json.loads((ROOT / "generated" / path.stem / f"{path.stem}.json").read_text())["setup"]
    cam = spec.get("camera")
    if cam and cam["kind"] == "pinhole" and "calibration" in cam:   # read by OpenCV itself
        cv2 = pytest.importorskip("cv2")
        fs = cv2.FileStorage(str(path.parent / cam["calibration"]), cv2.FILE_STORAGE_READ)
        assert setup["camera_matrix"] == fs.getNode("camera_matrix").mat().tolist()
        assert setup["distortion"]["coefficients"] == fs.getNode("distortion_coefficients").mat().ravel().tolist()
        assert setup["sensor"] == [int(fs.getNode("image_width").real()), int(fs.getNode("image_height").real())]
        fs.release()
    elif cam and cam["kind"] == "pinhole":
        i = cam["intrinsics"]
        assert setup["camera_matrix"] == [[i["fx"], i.get("skew", 0.0), i["cx"]], [0.0, i["fy"], i["cy"]],
                                          [0.0, 0.0, 1.0]]
        box = cam["fov"]
        assert setup["sensor"] == [box["y_max"][0] - box["y_min"][0], box["y_max"][1] - box["y_min"][1]]
        if "look_at" in cam.get("extrinsics", {}):
            world_from_camera = np.linalg.inv(camera_from_world(cam["extrinsics"]["look_at"]))
            np.testing.assert_allclose(setup["camera_mount"]["pose"], world_from_camera, atol=1e-12)
    features = spec.get("features", {})
    expected = {"coplanar_points": lambda f: [[x, y, 0.0] for x, y in f["points"]],
                "pointer": lambda f: [list(map(float, f["position"]))],
                "collinear_points": lambda f: [[float(v), 0.0, 0.0] for v in f["l"]],
                # a tag: OpenCV's marker corners (x right, y up) seen from -z, (x, -y)
                "tag": lambda f: [[x * f["size"] / 2, -y * f["size"] / 2, 0.0] for x, y in ((-1, 1), (1, 1), (1, -1), (-1, -1))]}
    if features.get("frame") == "world":          # eye-in-hand: the target's points in the world
        from scipy.spatial.transform import Rotation
        R = Rotation.from_euler("xyz", features["pose"]["rpy"]).as_matrix()
        points = features["points"] if "points" in features else [p[:2] for p in expected["tag"](features)]
        world = [list(R @ [x, y, 0.0] + np.array(features["pose"]["xyz"])) for x, y in points]
        assert setup["features"]["frame"] == "world"
        np.testing.assert_allclose(setup["features"]["points"], world, atol=1e-15)
        assert setup["camera_mount"]["link"] == spec["camera"]["mounted_on"]
    elif features:
        assert setup["features"]["points"] == expected[features["kind"]](features)
    else:
        assert setup["features"] is None
    if spec["configuration"]["kind"] in ("chain", "urdf"):
        names = [j["name"] for j in setup["chain"]["joints"]]
        assert names == (spec["configuration"].get("joints") or names) and len(names) == len(spec["goal"]["q"])


def test_validate_explain_prints_the_setup(capsys):
    assert main(["validate", str(ROOT / "specs" / "puma560_urdf.yaml"), "--explain"]) == 0
    out = capsys.readouterr().out
    assert "camera_matrix:" in out and "frame: plate" in out and "as: pi/2" in out and "urdf: robots/puma560.urdf" in out
    explained = yaml.safe_load("\n".join(line[2:] for line in out.splitlines()[1:]))
    manifest = json.loads((ROOT / "generated" / "puma560_urdf" / "puma560_urdf.json").read_text())
    assert explained == manifest["setup"]
