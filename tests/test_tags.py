"""Tags (issue 34): the corners of `features: {kind: tag}` are in ArucoDetector's order and pixel
convention -- checked on a rendered image, where the detector's corners land on the generated
camera map (distorted by OpenCV) in the same order -- and `nfgen simulate --render` closes the
loop on the detector with every corner on the sensor."""

import json
from pathlib import Path

import numpy as np
import pytest
cv2 = pytest.importorskip("cv2")

from conftest import generated_dir  # noqa: E402
from nfgen.cli import main  # noqa: E402
from nfgen.harness import load_python  # noqa: E402
from nfgen.simulate.rendering import RenderedCamera  # noqa: E402
from nfgen.simulate.problem import truth_spec  # noqa: E402
from nfgen.simulate.truth import Truth  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "specs" / "spatial_tag.yaml"


def test_the_detected_corners_are_the_generated_ones_in_order():
    py = load_python(generated_dir(SPEC) / "spatial_tag.py", "spatial_tag_tags")
    spec = truth_spec(SPEC.read_text(), SPEC)
    truth = Truth(spec)
    camera = RenderedCamera(truth, spec["features"], blur=0.7, noise=1.0)
    setup = json.loads((generated_dir(SPEC) / "spatial_tag.json").read_text())["setup"]
    A, D = np.array(setup["camera_matrix"]), np.array(setup["distortion"]["coefficients"])
    rng = np.random.default_rng(7)
    errors = []
    for _ in range(12):
        q = np.array(py.Q_GOAL) + rng.normal(0, [0.05, 0.05, 0.1, 0.2, 0.2, 1.5])
        found = camera.measure(q, rng).corners
        assert found is not None
        ideal = py.camera_map(q).reshape(-1, 2)
        x = np.c_[(ideal - A[:2, 2]) / np.diag(A)[:2], np.ones(4)].reshape(-1, 1, 3)
        expected = cv2.projectPoints(x, np.zeros(3), np.zeros(3), A, D)[0].reshape(-1, 2)
        distance = np.linalg.norm(found[:, None, :] - expected[None, :, :], axis=2)
        assert list(distance.argmin(axis=1)) == [0, 1, 2, 3]      # ArucoDetector's order is the spec's
        errors.append(distance.diagonal())
    errors = np.concatenate(errors)
    assert errors.max() < 1.5 and np.sqrt(np.mean(errors ** 2)) < 0.6    # subpixel, no 0.5 px shift


def test_the_tag_expands_to_its_corners():
    setup = json.loads((generated_dir(SPEC) / "spatial_tag.json").read_text())["setup"]
    assert setup["features"]["points"] == [[-0.04, -0.04, 0.0], [0.04, -0.04, 0.0], [0.04, 0.04, 0.0], [-0.04, 0.04, 0.0]]
    assert setup["features"]["tag"]["dictionary"] == "aruco_4x4_50" and setup["sensor"] == [640, 480]


def test_simulate_render_closes_the_loop_on_the_detector(tmp_path):
    report = tmp_path / "r.json"
    assert main(["simulate", str(SPEC), "--render", "--trials", "3", "--json", str(report)]) == 0
    data = json.loads(report.read_text())
    assert data["plant"] == "position" and data["render"] == {"blur": 0.7, "noise": 2.0}
    recs = data["controllers"]["nf"]["per_trial"]
    assert all(r["outcome"] != "visibility_lost" and r["min_fov_margin"] > 0 for r in recs)
    assert sum(r["outcome"] == "success" for r in recs) >= 2
    assert all(r["detector"]["frames"] > 0 and r["detector"]["corner_error_rms"] < 1.0 for r in recs)


@pytest.mark.parametrize("args, says", [
    (["--render", "--plant", "second"], "position command"),
    (["--blur", "0.5"], "--render only"),
    (["--render", "--noise", "0.3"], "--sensor-noise"),
])
def test_render_options_are_checked(capsys, args, says):
    assert main(["simulate", str(SPEC), *args]) == 2
    assert says in capsys.readouterr().err


def test_render_needs_a_tag(capsys):
    assert main(["simulate", str(ROOT / "specs" / "spatial.yaml"), "--render"]) == 2
    assert "renderer draws a tag" in capsys.readouterr().err
