"""Every refusal: exit code 2, file:line:column, the key path, the fix, and nothing written."""

import itertools
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

from nfgen.cli import main
from support import ROOT

PLANAR = (ROOT / "specs" / "planar.yaml").read_text()


def refuse(tmp_path, capsys, text, *, command="generate"):
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    out = tmp_path / "out"
    args = [command, str(spec)] + (["--out", str(out)] if command != "validate" else [])
    rc = main(args)
    err = capsys.readouterr().err
    assert rc == 2, err
    assert not out.exists(), "a refused spec must write nothing"
    assert list(tmp_path.iterdir()) == [spec]
    assert "Traceback" not in err
    return err


def line_of(text, needle):
    for i, line in enumerate(text.splitlines(), 1):
        if needle in line:
            return i, line.index(needle) + 1
    raise AssertionError(needle)


def assert_at(err, text, needle, path, *words):
    line, _ = line_of(text, needle)
    assert re.search(rf"bad\.yaml:{line}:\d+: error: {re.escape(path)}:", err), err
    assert "fix:" in err
    for w in words:
        assert w in err, err


def refuse_edit(tmp_path, capsys, original, old, new, needle, path, words):
    """Edit one committed spec (old -> new) and check the refusal is reported at `needle`."""
    assert old in original
    text = original.replace(old, new, 1)
    assert_at(refuse(tmp_path, capsys, text), text, needle, path, *words)


CASES = [
    # (what, old, new, needle of the reported line, key path, words that must appear)
    ("unknown key", "  k: 5", "  k: 5\n  kk: 3", "kk: 3", "model_space.kk", ["unknown key"]),
    ("misspelt key gets a suggestion", "  collars:", "  colars:", "colars", "model_space.colars", ["did you mean `collars`"]),
    ("wrong type", "  k: 5", "  k: five", "k: five", "model_space.k", ["expected the NF exponent k", "string"]),
    ("k too small", "  k: 5", "  k: 4.5", "k: 4.5", "model_space.k", ["exceed (2n+3)/2 = 4.5", "Proposition 3",
                                                                      "got 4.5", "choose k > 4.5"]),
    ("k above nfgen's cap", "  k: 5", "  k: 50.5", "k: 50.5", "model_space.k",
     ["at most 50, got 50.5", "nfgen's, not the paper's", "choose k between 5 and 50"]),
    ("four collinear features", "l: [-0.2, 0.0, 0.25]", "l: [-0.2, 0.0, 0.25, 0.3]", "l: [", "features.l",
     ["exactly three collinear points, got 4", "1-D projective camera map", "Section 4.1.2", "not reachable through SE(2)"]),
    ("limit terms without limits", "  k: 5", "  k: 5\n  limit_gain: 1.0", "limit_gain", "model_space.limit_gain",
     ["unknown key"]),
    ("l not increasing", "l: [-0.2, 0.0, 0.25]", "l: [-0.2, 0.3, 0.25]", "l: [", "features.l[2]", ["increase strictly"]),
    ("FOV out of range", "alpha_max: 0.6", "alpha_max: 1.6", "alpha_max", "camera.fov.alpha_max", ["(-pi/2, pi/2)"]),
    ("FOV inverted", "alpha_min: -0.6, alpha_max: 0.6", "alpha_min: 0.6, alpha_max: -0.6", "alpha_max",
     "camera.fov.alpha_max", ["alpha_max > alpha_min"]),
    ("non-positive collar", "collars: [0.05, 0.05, 0.05, 0.05]", "collars: [0.05, 0.0, 0.05, 0.05]", "collars",
     "model_space.collars[1]", ["> 0"]),
    ("wrong number of collars", "collars: [0.05, 0.05, 0.05, 0.05]", "collars: [0.05, 0.05, 0.05]", "collars",
     "model_space.collars", ["expected 4 numbers"]),
    ("goal outside D (behind the camera)", "q: [0.0, 2.0, 0.0]", "q: [0.0, -2.0, 0.0]", "q: [", "goal.q",
     ["not inside the safe set D", "in front of the camera"]),
    ("goal outside D (in the collar)", "q: [0.0, 2.0, 0.0]", "q: [1.15, 2.0, 0.0]", "q: [", "goal.q",
     ["not inside the safe set D", "collar"]),
    ("name not a C identifier", "name: planar", "name: 2-planar", "name:", "name", ["C identifier", "rename"]),
    ("name a reserved word", "name: planar", "name: double", "name:", "name", ["reserved word"]),
    ("missing section", "controller:\n  Kd: [1.0, 1.0, 1.0]\n", "", "name:", "controller", ["missing required key"]),
    ("NaN", "  k: 5", "  k: .nan", "k: .nan", "model_space.k", ["nan"]),
    ("unknown kind", "  kind: ordered_interval", "  kind: ordered_intervals", "ordered_intervals", "model_space.kind",
     ["did you mean `ordered_interval`"]),
    ("Kd not positive", "Kd: [1.0, 1.0, 1.0]", "Kd: [1.0, -1.0, 1.0]", "Kd:", "controller.Kd[1]", ["> 0"]),
    ("Kd matrix not symmetric", "Kd: [1.0, 1.0, 1.0]", "Kd: [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]", "Kd:",
     "controller.Kd", ["symmetric"]),
    ("Kd ragged", "Kd: [1.0, 1.0, 1.0]", "Kd: [[1, 0, 0], [0, 1], [0, 0, 1]]", "Kd:", "controller.Kd[1]",
     ["expected 3 numbers"]),
    ("Kd mixing a row and numbers", "Kd: [1.0, 1.0, 1.0]", "Kd: [[-1, -1, -1], 1.0, 1.0]", "Kd:", "controller.Kd[0]",
     ["expected a number like the other entries", "got a list"]),
    ("duplicate key", "  k: 5", "  k: 5\n  k: 6", "k: 6", "model_space.k", ["duplicate key"]),
    ("python tag", "  k: 5", "  k: !!python/object:os.system x", "k: !!python", "model_space.k", ["tag"]),
]


@pytest.mark.parametrize("what,old,new,needle,path,words", CASES, ids=[c[0] for c in CASES])
def test_refusal(tmp_path, capsys, what, old, new, needle, path, words):
    refuse_edit(tmp_path, capsys, PLANAR, old, new, needle, path, words)


def test_yaml_syntax_error(tmp_path, capsys):
    text = PLANAR.replace("  k: 5", "  k: [5", 1)
    err = refuse(tmp_path, capsys, text)
    assert re.search(r"bad\.yaml:\d+:\d+: error: \(top level\): YAML syntax error", err), err


def test_several_mistakes_are_all_reported(tmp_path, capsys):
    text = PLANAR.replace("  k: 5", "  k: 1").replace("name: planar", "name: Planar")
    err = refuse(tmp_path, capsys, text, command="validate")
    assert "model_space.k" in err and "name:" in err


def test_one_bad_spec_among_several_writes_nothing(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(PLANAR)
    bad = tmp_path / "bad.yaml"
    bad.write_text(PLANAR.replace("name: planar", "name: other").replace("  k: 5", "  k: 2"))
    out = tmp_path / "out"
    assert main(["generate", str(good), str(bad), "--out", str(out)]) == 2
    assert not out.exists()
    assert "bad.yaml" in capsys.readouterr().err


def test_validate_accepts_the_committed_specs(capsys):
    assert main(["validate", str(ROOT / "specs" / "planar.yaml")]) == 0
    assert "ok" in capsys.readouterr().out


def test_missing_file_and_usage(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "nope.yaml")]) == 2
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["generate"])
    assert exc.value.code == 2


def test_cli_process_prints_no_traceback(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text(PLANAR.replace("  k: 5", "  k: 3"))
    result = subprocess.run([sys.executable, "-m", "nfgen", "generate", str(spec), "--out", str(tmp_path / "o")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and "model_space.k" in result.stderr
    assert not (tmp_path / "o").exists()


BUEHLER = (ROOT / "specs" / "buehler.yaml").read_text()
BUEHLER_CASES = [
    ("K not SPD", "K: [[1.0, 0.0], [0.0, 1.0]]", "K: [[1.0, 2.0], [2.0, 1.0]]", "K:", "model_space.K",
     ["positive definite"]),
    ("K not symmetric", "K: [[1.0, 0.0], [0.0, 1.0]]", "K: [[1.0, 0.5], [0.0, 1.0]]", "K:", "model_space.K",
     ["symmetric"]),
    ("kappa not positive", "kappa: [0.5]", "kappa: [0.0]", "kappa:", "model_space.kappa[0]", ["> 0"]),
    ("kappa empty", "kappa: [0.5]", "kappa: []", "kappa:", "model_space.kappa", ["expected 1 numbers, got 0"]),
    ("absurd magnitude", "fx: 1400.0", "fx: 1.0e+30", "fx:", "camera.intrinsics.fx", ["magnitude at most"]),
    ("infinity", "varrho: 0.5", "varrho: .inf", "varrho: .inf", "parameters.varrho", ["inf"]),
    ("empty list", "joints: [q1, q2, q3]", "joints: []", "joints:", "configuration.joints", ["got 0"]),
    ("unknown joint in a transform", "    - rot_x: q2", "    - rot_x: q7", "rot_x: q7",
     "configuration.transforms[2].rot_x", ["unknown name 'q7'"]),
    ("misspelt transform", "    - rot_x: q2", "    - rotx: q2", "rotx", "configuration.transforms[2].rotx",
     ["did you mean `rot_x`"]),
    ("joint that moves nothing", "joints: [q1, q2, q3]", "joints: [q1, q2, q3, q4]", "joints:",
     "configuration.joints", ["moves no transform"]),
    ("limits inverted", "q1: [-1.2, 1.2]", "q1: [1.2, -1.2]", "q1: [", "configuration.limits.q1", ["lower < upper"]),
    ("both FOV forms", "fov: {y_min: [0.0, 0.0], y_max: [528.0, 512.0]}",
     "fov: {alpha: [-0.1, 0.1, -0.1, 0.1], y_min: [0.0, 0.0], y_max: [528.0, 512.0]}", "fov:", "camera.fov",
     ["not both"]),
    ("image corners inverted", "y_max: [528.0, 512.0]", "y_max: [528.0, -512.0]", "fov:", "camera.fov.y_max",
     ["y_max > y_min"]),
    ("pointer along the normal", "direction: [0.0, 1.0, 0.0]", "direction: [0.0, 0.0, 2.0]", "direction:",
     "features.direction", ["along the normal"]),
    ("collar too wide", "collars: [20.0, 20.0]", "collars: [20.0, -1.0]", "collars:", "model_space.collars[1]", ["> 0"]),
    ("wrong model space", "kind: box_torus", "kind: ordered_interval", "ordered_interval", "model_space.kind",
     ["uses the `box_torus` model space"]),
    ("goal outside the limits", "q: [0.0, -1.0, 0.5]", "q: [0.0, 0.5, 0.5]", "q: [", "goal.q",
     ["not inside the safe set D", "upper limit"]),
    ("goal out of view", "q: [0.0, -1.0, 0.5]", "q: [0.9, -1.0, 0.5]", "q: [", "goal.q", ["not inside the safe set D"]),
]


@pytest.mark.parametrize("what,old,new,needle,path,words", BUEHLER_CASES, ids=[c[0] for c in BUEHLER_CASES])
def test_refusal_of_example_2_specs(tmp_path, capsys, what, old, new, needle, path, words):
    refuse_edit(tmp_path, capsys, BUEHLER, old, new, needle, path, words)


SPATIAL = (ROOT / "specs" / "spatial.yaml").read_text()
PUMA = (ROOT / "specs" / "puma560.yaml").read_text()
def enclosing_radius(points) -> float:
    """The radius of the smallest circle holding the points (footnote 9), by brute force over the
    circles through two or three of them: written here, independently of nfgen."""
    P = np.asarray(points, dtype=float)
    best = np.inf
    for i, j in itertools.combinations(range(len(P)), 2):
        c, r = (P[i] + P[j]) / 2, np.linalg.norm(P[i] - P[j]) / 2
        if np.all(np.linalg.norm(P - c, axis=1) <= r * (1 + 1e-12)):
            best = min(best, r)
    for i, j, k in itertools.combinations(range(len(P)), 3):
        a, b, c3 = P[i], P[j], P[k]
        d = 2 * (a[0] * (b[1] - c3[1]) + b[0] * (c3[1] - a[1]) + c3[0] * (a[1] - b[1]))
        if abs(d) < 1e-300:
            continue
        ux = ((a @ a) * (b[1] - c3[1]) + (b @ b) * (c3[1] - a[1]) + (c3 @ c3) * (a[1] - b[1])) / d
        uy = ((a @ a) * (c3[0] - b[0]) + (b @ b) * (a[0] - c3[0]) + (c3 @ c3) * (b[0] - a[0])) / d
        c, r = np.array([ux, uy]), np.linalg.norm(a - [ux, uy])
        if np.all(np.linalg.norm(P - c, axis=1) <= r * (1 + 1e-12)):
            best = min(best, r)
    return best


POINTS = "points: [[-0.06, -0.04], [0.06, -0.04], [0.05, 0.05], [-0.05, 0.04]]"
SPATIAL_RHO = enclosing_radius(yaml.safe_load(SPATIAL)["features"]["points"])
SPATIAL_CASES = [
    ("fewer than 4 points", POINTS, "points: [[-0.06, -0.04], [0.06, -0.04], [0.05, 0.05]]", "points:",
     "features.points", ["expected 4 to 32 points", "got 3"]),
    ("collinear triple named", POINTS, "points: [[-0.06, -0.04], [0.06, -0.04], [0.05, 0.05], [0.0, -0.04]]",
     "points:", "features.points", ["points 0, 1 and 3 are collinear", "move point 3 off the line"]),
    ("coincident points", POINTS, "points: [[-0.06, -0.04], [0.06, -0.04], [0.05, 0.05], [0.05, 0.05]]",
     "points:", "features.points[3]", ["points 2 and 3 coincide"]),
    ("depths inverted", "delta_max: 1.5", "delta_max: 0.5", "delta_max", "model_space.workspace.delta_max",
     ["delta_max > delta_min = 0.5"]),
    ("theta_max at pi/2", "theta_max: 1.0", "theta_max: 1.5707963267948966", "theta_max",
     "model_space.workspace.theta_max", ["below pi/2", "< 1.5708"]),
    ("empty W_(delta,rho)", "delta_min: 0.5", "delta_min: 0.01", "delta_min", "model_space.workspace.delta_min",
     ["W_(delta,rho) is empty", f"rho = {SPATIAL_RHO:.4g}", "beyond depth"]),
    ("misspelt workspace key", "theta_max: 1.0", "theta_mx: 1.0", "theta_mx", "model_space.workspace.theta_mx",
     ["did you mean `theta_max`"]),
    ("collars instead of a workspace", "workspace: {delta_min: 0.5, delta_max: 1.5, theta_max: 1.0}",
     "collars: [1.0, 1.0]", "collars:", "model_space.collars", ["unknown key"]),
    ("goal beyond the far plane", "q: [0.05, -0.03, 1.0,", "q: [0.05, -0.03, 2.0,", "q: [", "goal.q",
     ["not inside the safe set D", "x_3 (the depth, between delta_min and delta_max) < 1"]),
    ("goal tilted past theta_max", "q: [0.05, -0.03, 1.0, 0.2,", "q: [0.05, -0.03, 1.0, 1.2,", "q: [", "goal.q",
     ["not inside the safe set D", "x_4 = phi / theta_max"]),
    ("non-positive step", "  Kd: 1.0", "  Kd: 1.0\n  step: -0.05", "step:", "controller.step", ["step size alpha >= 1e-06"]),
    ("step that cannot settle", "  Kd: 1.0", "  Kd: 1.0\n  step: 2.5", "step:", "controller.step",
     ["cannot settle at the goal", "Hess phi(q*)", "below 2"]),
    ("limit gain on a free body", "  kappa: [0.5]", "  kappa: [0.5]\n  limit_gain: 2.0", "limit_gain",
     "model_space.limit_gain", ["only a chain with `limits`", "remove `limit_gain`"]),
    ("K of the wrong size", "K: [1.0, 1.0, 1.0, 0.5, 0.5]", "K: [1.0, 1.0, 1.0]", "K:", "model_space.K", ["5"]),
    ("two torus gains", "kappa: [0.5]", "kappa: [0.5, 0.5]", "kappa:", "model_space.kappa", ["expected 1 numbers"]),
]


@pytest.mark.parametrize("what,old,new,needle,path,words", SPATIAL_CASES, ids=[c[0] for c in SPATIAL_CASES])
def test_refusal_of_example_3_specs(tmp_path, capsys, what, old, new, needle, path, words):
    refuse_edit(tmp_path, capsys, SPATIAL, old, new, needle, path, words)


def test_a_chain_with_more_joints_than_model_coordinates_is_refused(tmp_path, capsys):
    """A fourth joint on the Buehler arm (q in R^4, z in R^3): g o c cannot be a diffeomorphism."""
    text = BUEHLER.replace("joints: [q1, q2, q3]", "joints: [q1, q2, q3, q4]").replace(
        "    - rot_z: q3\n", "    - rot_z: q3\n    - rot_x: q4\n").replace(
        "q: [0.0, -1.0, 0.5]", "q: [0.0, -1.0, 0.5, 0.0]").replace("Kd: [2.0, 2.0, 0.5]", "Kd: [2.0, 2.0, 0.5, 0.5]")
    assert "rot_x: q4" in text
    assert_at(refuse(tmp_path, capsys, text), text, "joints:", "configuration.joints",
              "4 coordinates", "(u, v, theta) has 3", "dim Q must equal dim Z = 3", "fix 1 joint(s)")


def test_a_plate_on_four_joints_is_refused(tmp_path, capsys):
    """A SCARA-like chain of four joints carrying a plate: 4 coordinates against the 6 of the pose."""
    text = PUMA.replace("joints: [q1, q2, q3, q4, q5, q6]", "joints: [q1, q2, q3, q4]").replace(
        "theta: q5", "theta: 0.3").replace("theta: q6", "theta: 0.0").replace("    q5: [0.2, 1.6]\n", "").replace(
        "q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, 0.7853981633974483, 0.0]",
        "q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0]")
    assert_at(refuse(tmp_path, capsys, text), text, "joints:", "configuration.joints",
              "4 coordinates", "has 6 coordinates", "give the chain 6 joints")


def test_an_ill_conditioned_goal_is_warned_about(capsys):
    """The goal next to the wrist singularity generates, with a warning that says what it costs."""
    assert main(["validate", str(ROOT / "tests" / "specs" / "puma_wrist.yaml")]) == 0
    err = capsys.readouterr().err
    assert re.search(r"puma_wrist\.yaml:\d+:\d+: warning: goal\.q: Hess phi\(q\*\) is ill-conditioned", err), err
    assert "condition number 6.39e+04" in err and "steps per e-fold" in err and "fix:" in err
    assert main(["validate", *map(str, sorted((ROOT / "specs").glob("*.yaml")))]) == 0
    assert "warning" not in capsys.readouterr().err       # the committed goals are well conditioned


PUMA_CASES = [
    ("goal outside the joint limits", "q5: [0.2, 1.6]", "q5: [0.9, 1.6]", "q: [", "goal.q",
     ["not inside the safe set D", "joint q5 above its lower limit 0.9"]),
    ("goal that puts the plate out of the workspace", "eye: [1.7, -0.12, 0.02]", "eye: [3.7, -0.12, 0.02]", "q: [",
     "goal.q", ["not inside the safe set D", "x_3 (the depth"]),
    ("a DH row with a missing key", "dh: {theta: q6, d: 0.0, a: 0.0, alpha: 0.0}", "dh: {theta: q6, d: 0.0, a: 0.0}",
     "dh: {theta: q6", "configuration.transforms[5].dh.alpha", ["missing required key"]),
    ("wrist limits holding the singularity q5 = 0", "q5: [0.2, 1.6]", "q5: [-0.6, 1.6]", "q5: [-0.6",
     "configuration.limits.q5", ["the axes of q4 and q6 line up where q5 = 0,", "wrist singularity", "singular angles (-3.142, 0,",
      "q5: [0.2, 2.94]"]),
    ("wrist limits reaching the singularity at q5 = 2 pi", "q5: [0.2, 1.6]", "q5: [0.2, 6.5]", "q5: [0.2, 6.5",
     "configuration.limits.q5", ["line up where q5 = 3.14159", "inside its limits"]),
    ("two wrist joints about one axis", "dh: {theta: q5, d: 0.0, a: 0.0, alpha: -1.5707963267948966}",
     "dh: {theta: q5, d: 0.0, a: 0.0, alpha: 0.0}", "joints: [q1", "configuration.joints",
     ["the axes of q5 and q6 are one line", "never has full rank"]),
    ("a wrist with no limits at all", "    q5: [0.2, 1.6]\n", "", "q1: [-1.0, 1.0]", "configuration.limits.q5",
     ["inside its circle (it has no limits)"]),
]


@pytest.mark.parametrize("what,old,new,needle,path,words", PUMA_CASES, ids=[c[0] for c in PUMA_CASES])
def test_refusal_of_the_puma_spec(tmp_path, capsys, what, old, new, needle, path, words):
    refuse_edit(tmp_path, capsys, PUMA, old, new, needle, path, words)


# -- dynamics (issue 12) ------------------------------------------------------------------------

BUEHLER_TEXT = (ROOT / "specs" / "buehler.yaml").read_text()
PUMA_TEXT = (ROOT / "specs" / "puma560.yaml").read_text()
Q2_LINK = "    q2: {mass: 2.0, com: [0.0, 0.0, 0.25], inertia: [0.0417, 0.0417, 0.002, 0.0, 0.0, 0.0]}"

DYNAMICS_CASES = [
    (BUEHLER_TEXT, "negative mass", Q2_LINK, Q2_LINK.replace("mass: 2.0", "mass: -2.0"), "mass: -2.0",
     "dynamics.links.q2.mass", ["expected a mass [kg] >= 0"]),
    (BUEHLER_TEXT, "inertia not positive definite", Q2_LINK, Q2_LINK.replace("0.0417, 0.0417", "0.0417, -0.0417"),
     "-0.0417", "dynamics.links.q2.inertia", ["not positive definite", "principal moments"]),
    (BUEHLER_TEXT, "triangle inequality", Q2_LINK, Q2_LINK.replace("0.0417, 0.0417, 0.002", "0.01, 0.01, 0.05"),
     "0.01, 0.01, 0.05", "dynamics.links.q2.inertia", ["triangle inequality", "consistent: false"]),
    (BUEHLER_TEXT, "a massless link has no centre of mass", Q2_LINK, Q2_LINK.replace("mass: 2.0", "mass: 0.0"),
     "com: [0.0, 0.0, 0.25]", "dynamics.links.q2.com", ["massless link"]),
    (BUEHLER_TEXT, "a joint without its link", Q2_LINK + "\n", "", "q1: {mass: 5.0", "dynamics.links.q2",
     ["missing required key"]),
    (BUEHLER_TEXT, "gravity compensation without gravity", "  gravity: [0.0, 0.0, -9.81]\n", "",
     "gravity_compensation: true", "controller.gravity_compensation", ["no `dynamics.gravity`"]),
    (BUEHLER_TEXT, "Kp not positive", "  Kp: 2.0", "  Kp: 0.0", "Kp: 0.0", "controller.Kp", ["positive potential gain"]),
    (PUMA_TEXT, "the published link 3 without consistent: false", ", consistent: false}", "}",
     "inertia: [0.066, 0.086, 0.0125", "dynamics.links.q3.inertia", ["0.0125 + 0.066 < 0.086", "no rigid body"]),
]


@pytest.mark.parametrize("original, what, old, new, needle, path, words", DYNAMICS_CASES,
                         ids=[c[1] for c in DYNAMICS_CASES])
def test_dynamics_refusals(tmp_path, capsys, original, what, old, new, needle, path, words):
    refuse_edit(tmp_path, capsys, original, old, new, needle, path, words)


def test_joint_space_dynamics_needs_a_mass_matrix(tmp_path, capsys):
    text = (ROOT / "tests" / "specs" / "joints_n3_m2.yaml").read_text() + "dynamics:\n  links: {}\n"
    err = refuse(tmp_path, capsys, text)
    assert "dynamics.mass_matrix: missing required key" in err and "dynamics.links: unknown key" in err
    n = len(yaml.safe_load(text)["goal"]["q"])
    ok = text.replace("  links: {}\n", f"  mass_matrix: {[1.0 + i for i in range(n)]}\n")
    spec = tmp_path / "ok.yaml"
    spec.write_text(ok)
    assert main(["validate", str(spec)]) == 0


def test_an_ill_conditioned_inertia_in_e_notation_is_accepted(tmp_path, capsys):
    """Issue 32: ``[1e6, 1e-6, 1e6, 0, 0, 0]`` is positive definite (decided exactly, not by
    LAPACK near a tolerance); and ``1e6`` is a number, as YAML 1.2 reads it, not a string."""
    link = "inertia: [0.05, 0.05, 0.08, 0.0, 0.0, 0.0]"
    assert link in BUEHLER_TEXT
    spec = tmp_path / "ill.yaml"
    spec.write_text(BUEHLER_TEXT.replace(link, "inertia: [1e6, 1e-6, 1e6, 0, 0, 0]"))
    assert main(["validate", str(spec)]) == 0, capsys.readouterr().err
    spec.unlink()
    err = refuse(tmp_path, capsys, BUEHLER_TEXT.replace(link, "inertia: [1e6, 1e-6, 1e6, 0, 1E+6, 0]"))
    assert "not positive definite" in err and "dynamics.links.q1.inertia" in err
