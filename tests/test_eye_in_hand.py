"""A camera on the arm (issue 33): `camera.mounted_on` the chain's tip, features fixed in the
world.  The generated camera map against a projection computed here (the DH PUMA's own chain,
the mount and the target as scipy rotations), its Jacobian against differences of that, the
truth model of simulate, and the refusals.  tests/rigs/ holds the spec (a PUMA-sized one,
kept out of the suite-wide tests of tests/specs/)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from conftest import generated_dir
from nfgen.cli import main
from support import ROOT, chain_world_pose, load_python, sample_domain, urdf_with_full_angles

RIG = ROOT / "tests" / "rigs" / "puma560_eye_in_hand.yaml"


@pytest.fixture(scope="module")
def rig():
    spec = yaml.safe_load(RIG.read_text())
    return spec, load_python(generated_dir(RIG) / f"{RIG.stem}.py", "eye_in_hand")


def _pose(p):
    from scipy.spatial.transform import Rotation
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = Rotation.from_euler("xyz", p["rpy"]).as_matrix(), p["xyz"]
    return H


def _projection(spec, q):
    """c(q) = A (^wH_tip(q) ^tipH_c)^-1 ^wH_f p, the arm from specs/puma560.yaml's DH table."""
    dh = yaml.safe_load((ROOT / "specs" / "puma560.yaml").read_text())
    i = spec["camera"]["intrinsics"]
    A = np.array([[i["fx"], 0.0, i["cx"]], [0.0, i["fy"], i["cy"]], [0.0, 0.0, 1.0]])
    H = np.linalg.inv(chain_world_pose(dh, q) @ _pose(spec["camera"]["pose"])) @ _pose(spec["features"]["pose"])
    out = []
    for x, y in spec["features"]["points"]:
        p = A @ (H @ np.array([x, y, 0.0, 1.0]))[:3]
        out += [p[0] / p[2], p[1] / p[2]]
    return np.array(out)


def test_the_camera_map_is_the_projection_through_the_moving_camera(rig, rng):
    spec, py = rig
    worst_y, worst_J = 0.0, 0.0
    for q in sample_domain(py, 100, rng, 0.2):
        worst_y = max(worst_y, float(np.max(np.abs(py.camera_map(q) - _projection(spec, q)))))
        h = 1e-6
        J = np.column_stack([(_projection(spec, q + h * e) - _projection(spec, q - h * e)) / (2 * h) for e in np.eye(6)])
        worst_J = max(worst_J, float(np.max(np.abs(py.camera_jacobian(q) - J)) / np.max(np.abs(J))))
    assert worst_y < 1e-9 and worst_J < 1e-6, (worst_y, worst_J)
    goal = np.array(spec["goal"]["q"])
    assert py.in_domain(goal) and py.nf(goal) < 1e-20


def test_the_truth_model_sees_what_the_generated_map_says(rig, rng):
    from nfgen.simulate.truth import Truth

    spec, py = rig
    spec = dict(spec, configuration=dict(spec["configuration"], path=str(ROOT / "specs" / "robots" / "puma560.urdf")))
    q = sample_domain(py, 50, rng, 0.2)
    truth = Truth(spec)
    assert np.max(np.abs(truth.image(q) - np.array([py.camera_map(x) for x in q]))) < 1e-7   # the URDF unsnapped
    assert truth.margins(q).visible.all()


TEXT = RIG.read_text()
MOUNT = "  mounted_on: plate"
MOUNT_LINE = next(line + "\n" for line in TEXT.splitlines() if line.startswith(MOUNT))
FRAME = "  frame: world\n"


@pytest.mark.parametrize("old, new, words", [
    (MOUNT, "  mounted_on: link3", ["chain's tip 'plate' only"]),
    ("  pose: {xyz: [-0.034354", "  extrinsics: [{trans_x: 1.0}]\n  # {xyz: [-0.034354", ["needs its `pose`"]),
    (FRAME, "", ["a pose is given for features on the body"]),
    (MOUNT_LINE, "", ["features in the world need a camera on the arm"]),
    (FRAME, "  frame: table\n", ["expected `body`", "`world`"]),
])
def test_a_mount_nfgen_cannot_carry_is_refused(tmp_path, capsys, old, new, words):
    assert old in TEXT
    path = tmp_path / "rig.yaml"
    path.write_text(TEXT.replace(old, new, 1).replace("../../specs/robots", str(ROOT / "specs" / "robots")))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words) and "fix:" in err, err


def test_the_ur5_eye_in_hand_against_pinocchio(rng, tmp_path):
    """specs/ur5_eye_in_hand.yaml: the camera on tool0 over a tag on the table.  Its generated
    camera map against the projection through Pinocchio's tool0 pose (its parser of the same
    URDF, pi/2 written in full), the mount and the target as scipy rotations, at 200 points of D."""
    pin = pytest.importorskip("pinocchio")
    spec = yaml.safe_load((ROOT / "specs" / "ur5_eye_in_hand.yaml").read_text())
    py = load_python(ROOT / "generated" / "ur5_eye_in_hand" / "ur5_eye_in_hand.py", "ur5_eih")
    model = pin.buildModelFromUrdf(str(urdf_with_full_angles(ROOT / "specs" / "robots" / "ur5.urdf", tmp_path)))
    data = model.createData()
    tool0 = model.getFrameId("tool0")
    i = spec["camera"]["intrinsics"]
    A = np.array([[i["fx"], 0.0, i["cx"]], [0.0, i["fy"], i["cy"]], [0.0, 0.0, 1.0]])
    M, F = _pose(spec["camera"]["pose"]), _pose(spec["features"]["pose"])
    worst = 0.0
    for q in sample_domain(py, 200, rng, 0.2):
        pin.framesForwardKinematics(model, data, q)
        H = np.linalg.inv(data.oMf[tool0].homogeneous @ M) @ F
        y = []
        for x, yy in spec["features"]["points"]:
            p = A @ (H @ np.array([x, yy, 0.0, 1.0]))[:3]
            y += [p[0] / p[2], p[1] / p[2]]
        worst = max(worst, float(np.max(np.abs(np.array(y) - py.camera_map(q)))))
    assert worst < 1e-9, worst


@pytest.mark.parametrize("name", ["ur5_eye_in_hand", "ur5_eye_to_hand"])
def test_the_control_from_the_image_is_the_control_from_q(name, rng):
    """Fed the image of q, control_from_image is control(q, qdot): the measured path's body Jacobian
    and the plant's gravity share no intermediate (the eye-in-hand's reversed arm once took the
    plant's frame names, and its gravity term was the wrong arm's)."""
    py = load_python(ROOT / "generated" / name / f"{name}.py", f"{name}_image_control")
    for q in sample_domain(py, 20, rng, 0.1):
        qd = rng.normal(size=len(q))
        want = py.control(q, qd)
        assert np.abs(py.control_from_image(py.camera_map(q), q, qd) - want).max() <= 1e-9 * (1 + np.abs(want).max())
