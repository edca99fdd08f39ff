"""`configuration: {kind: urdf}` (issue 33): the URDF PUMA against the DH PUMA, Pinocchio's own
reading of the same file, and hostile URDFs refused with their line and nothing written."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
import yaml

from nfgen.cli import main
from support import ROOT, camera_from_world, load_python, sample_domain, urdf_with_full_angles

URDF = ROOT / "specs" / "robots" / "puma560.urdf"
SPEC = ROOT / "specs" / "puma560_urdf.yaml"


@pytest.fixture(scope="module")
def modules():
    dh = load_python(ROOT / "generated" / "puma560" / "puma560.py", "puma_dh")
    urdf = load_python(ROOT / "generated" / "puma560_urdf" / "puma560_urdf.py", "puma_urdf")
    return dh, urdf


def test_the_urdf_puma_is_the_dh_puma(modules, rng):
    """specs/puma560_urdf.yaml reads the arm, its limits and its inertials from the URDF; every
    generated function equals specs/puma560.yaml's to 1e-12 at 200 points of D."""
    dh, urdf = modules
    worst = {}
    for q in sample_domain(dh, 200, rng, 0.2):
        qd = rng.normal(size=6)
        assert urdf.in_domain(q)
        for fn, args in [("camera_map", (q,)), ("camera_jacobian", (q,)), ("nf", (q,)), ("nf_gradient", (q,)),
                         ("mass_matrix", (q,)), ("gravity_torque", (q,)), ("coriolis", (q, qd)),
                         ("control", (q, qd))]:
            a, b = np.asarray(getattr(dh, fn)(*args)), np.asarray(getattr(urdf, fn)(*args))
            worst[fn] = max(worst.get(fn, 0.0), float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a)))))
    assert all(w < 1e-12 for w in worst.values()), worst
    far = np.array([1.5, 0.7, -3.0, 0.0, 0.8, 0.0])          # q1 beyond the URDF's limit 1.0
    assert not urdf.in_domain(far) and not dh.in_domain(far)


def test_against_pinocchio_from_the_same_file(modules, rng, tmp_path):
    """Pinocchio's parser on the URDF: the plate's pose through the spec's camera gives the
    generated camera_map, and CRBA + the drives' armature, RNEA's gravity and Coriolis give
    mass_matrix, gravity_torque and coriolis, to 1e-12 at 200 configurations of D."""
    pin = pytest.importorskip("pinocchio")
    _, urdf = modules
    spec = yaml.safe_load(SPEC.read_text())
    model = pin.buildModelFromUrdf(str(urdf_with_full_angles(URDF, tmp_path)))
    data = model.createData()
    drives = spec["dynamics"]["per_joint"]
    for jid in range(1, model.njoints):
        d = drives[model.names[jid]]
        model.armature[model.joints[jid].idx_v] = d["gear_ratio"] ** 2 * d["motor_inertia"]
    plate = model.getFrameId("plate")
    cam = spec["camera"]
    i = cam["intrinsics"]
    A = np.array([[i["fx"], 0.0, i["cx"]], [0.0, i["fy"], i["cy"]], [0.0, 0.0, 1.0]])
    cHw = camera_from_world(cam["extrinsics"]["look_at"])
    worst = {"camera_map": 0.0, "mass_matrix": 0.0, "gravity_torque": 0.0, "coriolis": 0.0}
    for q in sample_domain(urdf, 200, rng, 0.2):
        qd = rng.normal(size=6)
        qp = np.concatenate([q[:5], [math.cos(q[5]), math.sin(q[5])]])       # q6 is continuous
        pin.framesForwardKinematics(model, data, qp)
        H = cHw @ data.oMf[plate].homogeneous
        y = []
        for x, yy in spec["features"]["points"]:
            p = A @ (H @ np.array([x, yy, 0.0, 1.0]))[:3]
            y += [p[0] / p[2], p[1] / p[2]]
        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, qp)
        c = pin.nonLinearEffects(model, data, qp, qd) - g
        for name, ref, got in (("camera_map", np.array(y), urdf.camera_map(q)), ("mass_matrix", M, urdf.mass_matrix(q)),
                               ("gravity_torque", g, urdf.gravity_torque(q)), ("coriolis", c, urdf.coriolis(q, qd))):
            worst[name] = max(worst[name], float(np.max(np.abs(ref - got)) / max(1.0, float(np.max(np.abs(ref))))))
    assert all(w < 1e-12 for w in worst.values()), worst


def test_the_snaps_and_the_urdf_bytes_are_in_the_manifest(tmp_path):
    import json

    manifest = json.loads((ROOT / "generated" / "puma560_urdf" / "puma560_urdf.json").read_text())
    source, = manifest["sources"]
    assert source["file"] == "robots/puma560.urdf" and len(source["snaps"]) == 5
    assert {"joint": "q2", "what": "origin rpy[0]", "read": 1.57079632679, "as": "pi/2"} in source["snaps"]
    # an edited URDF is another spec: its hash changes, and so does the spec's
    from nfgen.spec import load_spec
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    before = load_spec(tmp_path / "specs" / "puma560_urdf.yaml").sha256
    urdf = tmp_path / "specs" / "robots" / "puma560.urdf"
    urdf.write_text(urdf.read_text().replace('<mass value="0.82"/>', '<mass value="0.83"/>'))
    assert load_spec(tmp_path / "specs" / "puma560_urdf.yaml").sha256 != before


# -- hostile URDFs ------------------------------------------------------------------------------

JOINT_Q3 = '''  <joint name="q3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>'''

HOSTILE = [
    ("a missing link", '<child link="link3"/>', '<child link="link33"/>', "link33", "does not define"),
    ("NaN in an origin", '<origin xyz="0.4318 0 0" rpy="0 0 0"/>', '<origin xyz="nan 0 0" rpy="0 0 0"/>',
     "xyz", "not finite"),
    ("a zero axis", JOINT_Q3, JOINT_Q3.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'), "axis", "zero"),
    ("an axis off the frame's axes", JOINT_Q3, JOINT_Q3.replace('<axis xyz="0 0 1"/>', '<axis xyz="0.6 0.8 0"/>'),
     "q3", "not along x, y or z"),
    ("a mimic joint", JOINT_Q3, JOINT_Q3 + '\n    <mimic joint="q2"/>', "mimic", "mimic joint"),
    ("a closed chain", '</robot>', '''  <joint name="loop" type="fixed">
    <parent link="link1"/>
    <child link="link3"/>
  </joint>
</robot>''', "link3", "closed chain"),
    ("an entity bomb", '<?xml version="1.0"?>', '''<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>''', "DOCTYPE", "never expanded"),
    ("a xacro macro", '<link name="plate"/>', '<xacro:arm prefix="left_"/>\n  <link name="plate"/>', "xacro", "xacro"),
    ("a xacro property", '<mass value="0.82"/>', '<mass value="${wrist_mass}"/>', "xacro", "xacro"),
    ("a floating joint", '<joint name="q3" type="revolute">', '<joint name="q3" type="floating">', "floating",
     "not one nfgen reads"),
    ("not XML", "</robot>", "</robo>", "XML", "well-formed"),
]


@pytest.mark.parametrize("what, old, new, needle, words", HOSTILE, ids=[h[0] for h in HOSTILE])
def test_a_hostile_urdf_is_refused(tmp_path, capsys, what, old, new, needle, words):
    text = URDF.read_text()
    assert old in text
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    (tmp_path / "specs" / "robots" / "puma560.urdf").write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    assert main(["generate", str(tmp_path / "specs" / "puma560_urdf.yaml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "puma560.urdf:" in err and needle in err and words in err and "fix:" in err, err
    assert "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("edit, words", [
    (("tip: plate", "tip: wrist"), ["no link 'wrist'", "configuration.tip"]),
    (("base: base_link", "base: link6"), ["no joint moves between 'link6' and 'plate'"]),
    (("base: base_link\n  tip: plate", "base: link4\n  tip: link2"), ["not on one chain"]),
    (("file: robots/puma560.urdf", "file: robots/missing.urdf"), ["no such URDF file"]),
    (("file: robots/puma560.urdf", "file: robots/puma560.urdf.xacro"), ["xacro"]),
    (("    q3: {motor_inertia", "    q9: {motor_inertia"), ["dynamics.per_joint", "q9"]),
])
def test_a_spec_naming_what_the_urdf_lacks_is_refused(tmp_path, capsys, edit, words):
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    (tmp_path / "specs" / "robots" / "puma560.urdf.xacro").write_text(URDF.read_text())
    spec = tmp_path / "specs" / "puma560_urdf.yaml"
    assert edit[0] in spec.read_text()
    spec.write_text(spec.read_text().replace(*edit))
    assert main(["validate", str(spec)]) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words) and "fix:" in err and "Traceback" not in err, err


def test_a_huge_urdf_is_refused_before_it_is_parsed(tmp_path, capsys):
    from nfgen.spec import urdf

    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    path = tmp_path / "specs" / "robots" / "puma560.urdf"
    path.write_bytes(URDF.read_bytes() + b"<!--" + b" " * urdf.MAX_BYTES + b"-->")
    assert main(["validate", str(tmp_path / "specs" / "puma560_urdf.yaml")]) == 2
    assert "larger than" in capsys.readouterr().err


# -- the UR5 (ur_description's URDF) against Pinocchio -------------------------------------------

UR5 = ROOT / "specs" / "robots" / "ur5.urdf"


def test_the_ur5_against_pinocchio_from_the_same_file(rng, tmp_path):
    """specs/ur5_eye_to_hand.yaml's generated camera map (forward kinematics through the camera),
    camera Jacobian (the geometric Jacobian, chained here through the projection by hand) and mass
    matrix and gravity torque against Pinocchio's parser of the same URDF (pi/2 written in full:
    nfgen snaps ur_description's 1.57079632679), at 200 configurations of D, to 1e-12."""
    pin = pytest.importorskip("pinocchio")
    spec = yaml.safe_load((ROOT / "specs" / "ur5_eye_to_hand.yaml").read_text())
    py = load_python(ROOT / "generated" / "ur5_eye_to_hand" / "ur5_eye_to_hand.py", "ur5_gen")
    model = pin.buildModelFromUrdf(str(urdf_with_full_angles(UR5, tmp_path)))
    data = model.createData()
    tool0 = model.getFrameId("tool0")
    i = spec["camera"]["intrinsics"]
    A = np.array([[i["fx"], 0.0, i["cx"]], [0.0, i["fy"], i["cy"]], [0.0, 0.0, 1.0]])
    cHw = camera_from_world(spec["camera"]["extrinsics"]["look_at"])
    flip = np.diag([1.0, -1.0, -1.0])                                 # the spec's tool: rot_x(pi)
    points = [flip @ np.array([x, y, 0.0]) for x, y in spec["features"]["points"]]
    worst = {"camera_map": 0.0, "camera_jacobian": 0.0, "mass_matrix": 0.0, "gravity_torque": 0.0}
    for q in sample_domain(py, 200, rng, 0.2):
        pin.framesForwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        oMf = data.oMf[tool0]
        J = pin.getFrameJacobian(model, data, tool0, pin.LOCAL_WORLD_ALIGNED)       # (v of the origin, w) in world axes
        y, dy = [], []
        for p in points:
            world = oMf.rotation @ p + oMf.translation
            dworld = J[:3] - np.cross(world - oMf.translation, J[3:].T).T          # v + w x (P - o)
            P, dP = cHw[:3, :3] @ world + cHw[:3, 3], cHw[:3, :3] @ dworld
            h, dh = A @ P, A @ dP
            y += [h[0] / h[2], h[1] / h[2]]
            dy += [(dh[0] * h[2] - h[0] * dh[2]) / h[2] ** 2, (dh[1] * h[2] - h[1] * dh[2]) / h[2] ** 2]
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        for name, ref, got in (("camera_map", np.array(y), py.camera_map(q)), ("camera_jacobian", np.array(dy),
                               py.camera_jacobian(q)), ("mass_matrix", M, py.mass_matrix(q)),
                               ("gravity_torque", g, py.gravity_torque(q))):
            worst[name] = max(worst[name], float(np.max(np.abs(ref - got)) / max(1.0, float(np.max(np.abs(ref))))))
    assert all(w < 1e-12 for w in worst.values()), worst
