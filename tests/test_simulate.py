"""`nfgen simulate` (issue 13): closed loops of the generated controller against classic IBVS,
judged by the truth model of nfgen/simulate/truth.py.

The truth model is first checked against the generated camera map and the spec's own points (it
must be right to judge anything).  Then:

- the nf controller never loses a feature and converges from starts in D (first order) and in E
  (second order) on every committed spec;
- at the measure-zero set the theory allows (a rotation of exactly 180 degrees about the optical
  axis) it is reported as stalled or timed out, not as a success;
- on the same seeded starts the classic laws fail at least once;
- figure-1 shows the three outcomes, the optical-axis rotation IBVS's retreat;
- detuned starts with eta > Kp lose the guarantee in some trials (Table 1);
- the JSON matches docs/simulate.schema.json, the PNGs are written, the same seed gives the same
  JSON, and a sweep through a Dask LocalCluster gives the records of one in-process run;
- examples/c_loop builds with gcc and runs the generated controller against the generated plant.
"""

from __future__ import annotations

import json
import shutil
import subprocess

import jsonschema
import numpy as np
import pytest
import yaml

from conftest import simulation_controller
from support import ROOT, have, load_python, project_points, sample_domain

from nfgen.cli import main
from nfgen.simulate.laws import make_law
from nfgen.simulate.problem import load_problem
from nfgen.simulate.runner import Options, run
from nfgen.simulate.truth import Truth

# scipy, Pinocchio, Dask's distributed and jsonschema are in the `test` extra: imported, not skipped
import distributed  # noqa: F401,E402
import pinocchio  # noqa: F401,E402
import scipy  # noqa: F401,E402

NAMES = ("planar", "buehler", "spatial", "puma560")
SCHEMA = json.loads((ROOT / "docs" / "simulate.schema.json").read_text())


def controller(name):
    return simulation_controller(ROOT / "specs" / f"{name}.yaml")


def problem_of(name, plant=False):
    return load_problem(*controller(name), plant=plant)


def counts(report, law):
    c = report["controllers"][law]
    return {k: c[k] for k in ("succeeded", "visibility_lost", "stalled", "timeout")}


def validate(report):
    jsonschema.validate(report, SCHEMA)


# -- the truth model ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_truth_projects_what_the_generated_camera_map_does(name, rng):
    """The truth model's image of 200 configurations of D equals the generated camera_map (an
    independent derivation of the same projection), every one of them is visible, and where D is
    bounded by image collars the truth sees every feature clear of its collar."""
    py = load_python(ROOT / "generated" / name / f"{name}.py", f"{name}_truth")
    truth = Truth.from_file(ROOT / "specs" / f"{name}.yaml")
    q = sample_domain(py, 200, rng, 0.3 if name != "planar" else np.array([0.5, 0.8, 0.4]))
    y = truth.image(q)
    expected = np.array([py.camera_map(qi) for qi in q])
    scale = 1.0 if name == "planar" else 1000.0
    assert np.max(np.abs(truth.image_error(y, expected))) < 1e-9 * scale
    m = truth.margins(q)
    assert m.visible.all()
    if m.collar is not None:
        assert m.collar.min() > -1e-9


def test_truth_projects_the_specs_own_points_on_the_arm():
    """For the PUMA the truth model agrees with tests/support.project_points (the spec's points
    through the DH table and look_at, computed in the test helpers)."""
    spec = yaml.safe_load((ROOT / "specs" / "puma560.yaml").read_text())
    truth = Truth(spec)
    q = np.array([[0.1, 0.8, -3.0, 0.2, 0.7, 0.3], [-0.3, 0.6, -3.3, -0.4, 1.0, -2.0]])
    for qi, y in zip(q, truth.image(q)):
        assert np.allclose(y, project_points(spec, qi), atol=1e-9)


def test_truth_sees_a_feature_leave_and_the_plate_turn_away():
    """Margins change sign where the features leave the image and where the plate turns edge-on."""
    p = problem_of("spatial")
    q = np.array([p.q_goal] * 3)
    q[1, 0] = 0.8                      # far to the side: out of the image
    q[2, 4] = 1.7                      # turned by more than pi/2 about the body's y axis: facing away
    m = p.truth.margins(q)
    assert m.visible[0] and m.fov[1] < 0 and m.facing[2] < 0


def test_ibvs_interaction_matrix_is_the_camera_jacobian_with_the_true_depth():
    """L(x, Z) J_s with the true depth equals Dc by central differences of the truth (1e-6); with the
    goal's depth it differs away from the goal."""
    p = problem_of("spatial")
    law = make_law("ibvs", p)
    q = np.array([p.q_goal + [0.05, -0.03, 0.2, 0.2, -0.1, 1.0]])
    y = p.truth.image(q)
    J = p.truth.jacobian(q)
    assert np.max(np.abs(law.jacobian(q, y) - J)) < 1e-6 * np.max(np.abs(J))
    goal_depth = make_law("ibvs", p, ibvs_depth="goal")
    assert np.max(np.abs(goal_depth.jacobian(q, y) - J)) > 1e-2 * np.max(np.abs(J))


def test_potential_4_gradient_and_its_value_at_the_goal():
    """D_y phi~ of (4) against central differences, and phi~ = (3) to first order at the goal."""
    p = problem_of("spatial")
    law = make_law("potential-4", p)
    y = p.truth.image(np.array([p.q_goal + [0.02, 0.01, 0.1, 0.1, 0.1, 0.3]]))
    h = 1e-4
    fd = np.array([(law.value(y + h * e) - law.value(y - h * e))[0] / (2 * h) for e in np.eye(y.shape[1])])
    g = law.direction(y)[0]
    assert np.max(np.abs(g - fd)) < 1e-6 * np.max(np.abs(g))
    dy = 1e-3 * np.ones_like(y)
    assert law.value(p.y_goal[None] + dy)[0] == pytest.approx(0.5 * np.sum(dy ** 2), rel=1e-3)


# -- the guarantee: starts in D and in E ----------------------------------------------------------


@pytest.mark.parametrize("name,trials", [("planar", 6), ("buehler", 16), ("spatial", 12), ("puma560", 3)])
def test_nf_first_order_keeps_every_feature_and_converges(name, trials):
    """From uniform and near-edge starts in D the flow (12) never loses a feature (the truth
    monitor) and reaches the goal within the pixel and pose tolerances."""
    report, _ = run(*controller(name), Options(controllers=("nf",), trials=trials, seed=7, starts="mixed"))
    validate(report)
    c = counts(report, "nf")
    assert c["visibility_lost"] == 0
    assert c["succeeded"] == trials, c
    recs = report["controllers"]["nf"]["per_trial"]
    assert {r["start_set"] for r in recs} == {"uniform", "near-edge"}
    assert all(r["min_fov_margin"] > 0 for r in recs)
    if name == "buehler":                       # near-edge starts begin a few pixels inside the collar's edge
        assert min(r["min_collar_margin"] for r in recs) < 10.0
        assert all(r["min_collar_margin"] > 0 for r in recs)


@pytest.mark.parametrize("name,trials", [("planar", 2), ("buehler", 6), ("spatial", 2), ("puma560", 3)])
def test_nf_second_order_from_E_keeps_every_feature_and_converges(name, trials):
    """On Pinocchio's plant, from starts in E flung at the edge of D (eta0 = Kp (phi + 0.5 (1 - phi)))
    the controller (13) never loses a feature and converges (the planar body's slowest mode
    decays at 0.002/s: it takes some 1,500 s of simulated time)."""
    report, _ = run(*controller(name), Options(plant="second", controllers=("nf",), trials=trials, seed=3,
                                               starts="near-edge", kinetic=0.5))
    validate(report)
    recs = report["controllers"]["nf"]["per_trial"]
    assert all(r["in_E"] for r in recs)
    assert counts(report, "nf")["visibility_lost"] == 0
    assert counts(report, "nf")["succeeded"] == trials, [(r["outcome"], r["time"]) for r in recs]


def test_a_rotation_of_exactly_180_degrees_is_reported_not_hidden():
    """On the optical axis at 180 degrees the start lies on a saddle's stable manifold: nf neither
    succeeds nor loses a feature there (stalled or timeout), while at 179 degrees it converges."""
    from nfgen.simulate.scenarios import rotated_starts
    p = problem_of("spatial")
    q0 = rotated_starts(p, [180.0, 179.0])
    report, _ = run(*controller("spatial"), Options(controllers=("nf",), q0=q0.tolist(), t_end=120.0))
    a, b = report["controllers"]["nf"]["per_trial"]
    assert a["outcome"] in ("stalled", "timeout")
    assert b["outcome"] == "success"


def test_nf_position_command_with_noise_converges():
    """The position command of Section 5.3 with 0.3 px noise reaches the goal within 30 iterations
    from every start (Table 2: 198 of 203), with the final RMS error near the noise."""
    report, _ = run(*controller("spatial"), Options(plant="position", controllers=("nf",), trials=16, seed=2,
                                                    noise=0.3))
    validate(report)
    assert counts(report, "nf")["succeeded"] == 16
    assert all(r["steps"] <= 30 for r in report["controllers"]["nf"]["per_trial"])


# -- the classic laws on the same starts ------------------------------------------------------------


def test_classic_laws_fail_where_nf_does_not():
    """On the same 8 seeded starts of the free body nf succeeds every time within 30 s, IBVS fails at
    least once (a spurious minimum or a self-occlusion) and potential-4 fails at least once."""
    report, _ = run(*controller("spatial"), Options(controllers=("nf", "ibvs", "potential-4"), trials=8, seed=3,
                                                    t_end=30.0))
    validate(report)
    assert counts(report, "nf")["succeeded"] == 8
    assert counts(report, "ibvs")["succeeded"] < 8
    assert counts(report, "potential-4")["succeeded"] < 8
    q0 = {law: [r["q0"] for r in c["per_trial"]] for law, c in report["controllers"].items()}
    assert q0["nf"] == q0["ibvs"] == q0["potential-4"]


def test_ibvs_retreats_on_a_rotation_about_the_optical_axis_and_nf_does_not():
    """At 170 degrees about the optical axis IBVS pulls the plate more than a metre away from the
    camera (the retreat of Chaumette's conundrum) and nf moves it by less than 1 cm."""
    from nfgen.simulate.scenarios import rotated_starts
    p = problem_of("spatial")
    q0 = rotated_starts(p, [170.0])
    report, _ = run(*controller("spatial"), Options(controllers=("nf",), q0=q0.tolist()))
    nf = report["controllers"]["nf"]["per_trial"][0]
    report, _ = run(*controller("spatial"), Options(controllers=("ibvs",), q0=q0.tolist(), t_end=20.0))
    ibvs = report["controllers"]["ibvs"]["per_trial"][0]
    assert nf["outcome"] == "success" and nf["max_retreat"] < 0.01
    assert ibvs["max_retreat"] > 1.0


def test_detuned_starts_outside_E_leave_d_and_the_recovery_brings_them_back():
    """Table 1's detuned case: gains x 0.25 and starts with eta0 = Kp (1 + 2 (1 - phi)) > Kp thrown at
    the edge, outside E: some leave D (past a collar: the guarantee of Proposition 2 is gone), and
    safe_control's recovery law brings them back without losing a feature (issue 35; with no
    command outside D, 16 of Table 1's 32 were lost); the tuned starts (in E) never leave D."""
    base = dict(plant="second", controllers=("nf",), trials=8, seed=5, starts="near-edge", t_end=3.0)
    detuned, _ = run(*controller("buehler"), Options(**base, kinetic=3.0, gain_scale=(0.25, 0.25)))
    tuned, _ = run(*controller("buehler"), Options(**base, kinetic=0.5))
    recs = detuned["controllers"]["nf"]["per_trial"]
    assert all(not r["in_E"] for r in recs)
    assert any(r["min_collar_margin"] < 0 for r in recs)              # out of D, into a collar
    assert counts(detuned, "nf")["visibility_lost"] == 0
    assert counts(tuned, "nf")["visibility_lost"] == 0
    assert all(r["min_collar_margin"] > 0 for r in tuned["controllers"]["nf"]["per_trial"])


# -- the command ----------------------------------------------------------------------------------


def test_figure_1_scenario_writes_the_three_outcomes(tmp_path, capsys):
    """`--scenario figure-1`: nf succeeds, ibvs loses the plate to a self-occlusion, potential-4
    stalls; the JSON validates and the PNGs are non-empty PNG files."""
    out, plots = tmp_path / "f1.json", tmp_path / "plots"
    assert main(["simulate", str(ROOT / "specs" / "spatial.yaml"), "--scenario", "figure-1",
                 "--json", str(out), "--plot", str(plots)]) == 0
    report = json.loads(out.read_text())
    validate(report)
    outcome = {row["controller"]: (row["outcome"], row["lost_by"]) for row in report["table"]}
    assert outcome == {"nf": ("success", None), "ibvs": ("visibility_lost", "facing"),
                       "potential-4": ("stalled", None)}
    pngs = sorted(p.name for p in plots.glob("*.png"))
    assert "figure-1.png" in pngs and "summary.png" in pngs
    for p in plots.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000
    assert "self-occlusion" in capsys.readouterr().out


def test_same_seed_same_json_and_workers_agree(tmp_path):
    """Two runs with one seed write byte-identical JSON; two worker processes give the records of
    one process (to 1e-9: a batch split differently may round differently)."""
    spec = str(ROOT / "specs" / "buehler.yaml")
    args = ["simulate", spec, "--controller", "nf", "--trials", "4", "--seed", "4"]
    a, b, c = (tmp_path / f"{k}.json" for k in "abc")
    assert main(args + ["--json", str(a)]) == 0
    assert main(args + ["--json", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert main(args + ["--json", str(c), "--workers", "2"]) == 0
    ra, rc = json.loads(a.read_text()), json.loads(c.read_text())
    validate(ra)
    for law in ("nf",):
        for x, y in zip(ra["controllers"][law]["per_trial"], rc["controllers"][law]["per_trial"]):
            assert x["outcome"] == y["outcome"] and x["q0"] == y["q0"]
            assert x["time"] == pytest.approx(y["time"], rel=1e-9, abs=1e-9)


def test_a_sweep_through_a_dask_local_cluster(tmp_path):
    """A small sweep sent to a LocalCluster on the loopback interface returns the records of the
    same sweep in this process."""
    o = Options(controllers=("nf",), trials=4, seed=9, chunk=2)
    local, _ = run(*controller("buehler"), o)
    cluster, _ = run(*controller("buehler"), o, workers=2, scheduler="local")
    for x, y in zip(local["controllers"]["nf"]["per_trial"], cluster["controllers"]["nf"]["per_trial"]):
        assert x["q0"] == y["q0"] and x["outcome"] == y["outcome"] == "success"
        assert x["time"] == pytest.approx(y["time"], rel=1e-9)


@pytest.mark.parametrize("argv,needle", [
    (["specs/buehler.yaml", "--controller", "potential-4"], "needs coplanar points"),
    (["specs/buehler.yaml", "--controller", "pid"], "unknown controller"),
    (["specs/spatial.yaml", "--noise", "0.3"], "--plant position"),
    (["specs/buehler.yaml", "--trials", "0"], "expected between 1 and 1,000,000 trials"),
    (["specs/buehler.yaml", "--scenario", "figure-1"], "free body"),
    (["specs/spatial.yaml", "--scenario", "table-1"], "arm with `dynamics:`"),
    (["tests/specs/joints_n3_m2.yaml"], "no camera"),
    # a scenario refuses the options it does not read (issue 35), rather than ignore them
    (["specs/buehler.yaml", "--scenario", "table-1", "--noise", "0.3"], "--noise has no meaning here"),
    (["specs/buehler.yaml", "--scenario", "table-1", "--plant", "first"], "--plant has no meaning here"),
    (["specs/spatial.yaml", "--scenario", "figure-1", "--trials", "5"], "--trials has no meaning here"),
    (["specs/puma560.yaml", "--scenario", "table-2", "--kinetic", "2"], "--kinetic has no meaning here"),
])
def test_refusals_exit_2_and_write_nothing(argv, needle, tmp_path, capsys):
    out = tmp_path / "r.json"
    argv = [str(ROOT / argv[0])] + argv[1:]
    assert main(["simulate", *argv, "--json", str(out), "--plot", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert needle in err and "fix:" in err
    assert not out.exists() and not (tmp_path / "p").exists()


def test_second_order_needs_dynamics(tmp_path, capsys):
    from support import without_dynamics
    spec = tmp_path / "nodyn.yaml"
    spec.write_text(without_dynamics((ROOT / "specs" / "buehler.yaml").read_text()))
    assert main(["simulate", str(spec), "--plant", "second"]) == 2
    err = capsys.readouterr().err
    assert "no `dynamics:` section" in err and "fix:" in err


def test_second_order_run_writes_its_figures(tmp_path):
    """A second-order run's figures: the image plane with the NF's level sets, and eta against time."""
    plots = tmp_path / "plots"
    assert main(["simulate", str(ROOT / "specs" / "buehler.yaml"), "--plant", "second", "--controller", "nf",
                 "--controller", "ibvs", "--trials", "2", "--t-end", "3", "--plot", str(plots)]) == 0
    names = {p.name for p in plots.iterdir()}
    assert {"summary.png", "image_nf.png", "time_nf.png", "image_ibvs.png", "time_ibvs.png", "plots.json"} <= names
    assert json.loads((plots / "plots.json").read_text())["plots"] == sorted(names - {"plots.json"})


def test_plot_directory_with_other_files_is_refused(tmp_path, capsys):
    """--plot never deletes a user's files: a directory holding other files is refused (exit 2),
    an earlier --plot output is replaced."""
    plots = tmp_path / "plots"
    plots.mkdir()
    (plots / "notes.txt").write_text("mine")
    args = ["simulate", str(ROOT / "specs" / "buehler.yaml"), "--controller", "nf", "--trials", "2"]
    assert main(args + ["--plot", str(plots)]) == 2
    assert "notes.txt" in capsys.readouterr().err and (plots / "notes.txt").read_text() == "mine"
    fresh = tmp_path / "fresh"
    assert main(args + ["--plot", str(fresh)]) == 0
    assert main(args + ["--plot", str(fresh)]) == 0             # its own earlier output: replaced
    assert {"plots.json", "summary.png"} <= {p.name for p in fresh.iterdir()}


# -- the standalone C loop ----------------------------------------------------------------------


@pytest.mark.skipif(not have("gcc") or not have("make"), reason="needs gcc and make")
def test_c_loop_example_builds_runs_and_refuses_outside_E(tmp_path):
    """examples/c_loop: its Makefile builds a warning-free C99 program around the generated
    Buehler code; from its start in E the arm converges (|q - q*| < 1e-6, under 1e-4 px), and a
    start outside E or outside D is refused with exit 3."""
    src = tmp_path / "c_loop"
    shutil.copytree(ROOT / "examples" / "c_loop", src)
    gen = ROOT / "generated" / "buehler"
    subprocess.run(["make", "-s", f"GENERATED={gen}"], cwd=src, check=True, capture_output=True, text=True)
    ok = subprocess.run(["./c_loop"], cwd=src, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout
    err = float(ok.stdout.split("max |q - q*| = ")[1].split()[0])
    pix = float(ok.stdout.split("pixel error = ")[1].split()[0])
    assert err < 1e-6 and pix < 1e-4
    fast = subprocess.run(["./c_loop", "0.434", "-1.162", "-1.215", "2", "-1", "-5"], cwd=src, capture_output=True, text=True)
    assert fast.returncode == 3 and "outside E" in fast.stdout
    outside = subprocess.run(["./c_loop", "0.6", "-1.6", "2", "0", "0", "0"], cwd=src, capture_output=True, text=True)
    assert outside.returncode == 3 and "outside D" in outside.stdout


def test_a_ray_stops_at_its_first_exit_from_d():
    """D need not be star-shaped about q* (an eye-in-hand rig's is not): the edge of a start, and
    of verify's rays, is where the ray first leaves D, not any crossing a bisection lands on
    (a start at 97 % of the way to a later crossing lay outside D, and its velocity was NaN)."""
    from types import SimpleNamespace
    from nfgen.simulate.starts import edge_distance

    def in_domain(q):          # along x: D is |x| < 1 and 2 < |x| < 9 (two pieces on the ray)
        x = np.abs(q[:, 0])
        return (x < 1.0) | ((x > 2.0) & (x < 9.0))

    problem = SimpleNamespace(batch=SimpleNamespace(in_domain=in_domain))
    s = edge_distance(problem, np.zeros(2), np.array([1.0, 0.0]), 10.0)
    assert abs(s - 1.0) < 1e-9, s
