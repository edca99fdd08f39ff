"""The robots' tag variants (issue 34): the PUMA and the UR5 (eye-to-hand and eye-in-hand) with a
calibrated camera and an ArUco marker.  At configurations of D, the generated camera map put
through OpenCV's lens (cv2.projectPoints) is the truth model's raw image (its own kinematics from
the URDF, its own reading of the calibration), and the functions of the image fed those raw
pixels give the same pose and command as the functions of q."""

import json

import numpy as np
import pytest
cv2 = pytest.importorskip("cv2")

from support import ROOT, VARIANTS  # noqa: E402
from nfgen.harness import load_python, sample_domain  # noqa: E402
from nfgen.simulate.problem import truth_spec  # noqa: E402
from nfgen.simulate.truth import Truth  # noqa: E402


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_a_tag_variant_sees_what_the_truth_model_sees(name):
    directory = ROOT / "generated" / name
    py = load_python(directory / f"{name}.py", f"{name}_variant")
    setup = json.loads((directory / f"{name}.json").read_text())["setup"]
    assert setup["features"]["tag"]["size"] == 0.1 and setup["distortion"]["model"] == "plumb_bob"
    path = ROOT / "specs" / f"{name}.yaml"
    truth = Truth(truth_spec(path.read_text(), path))
    A, D = np.array(setup["camera_matrix"]), np.array(setup["distortion"]["coefficients"])
    q = sample_domain(py, 20, np.random.default_rng(5), 0.1)
    raw_truth = truth.image(q)
    for qi, want in zip(q, raw_truth):
        ideal = py.camera_map(qi).reshape(-1, 2)
        x = np.c_[(ideal - A[:2, 2]) / np.diag(A)[:2], np.ones(len(ideal))].reshape(-1, 1, 3)
        raw = cv2.projectPoints(x, np.zeros(3), np.zeros(3), A, D)[0].ravel()
        assert np.abs(raw - want).max() < 1e-6
        assert np.allclose(py.image_to_model(raw), py.model_map(qi), atol=1e-7)
        qd = np.zeros(len(qi))
        assert np.allclose(py.control_from_image(raw, qi, qd), py.control(qi, qd), rtol=1e-6, atol=1e-6)
    assert np.all(truth.margins(q).fov > 0)            # every corner on the sensor throughout D's sample
