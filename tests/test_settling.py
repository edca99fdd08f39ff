"""The loop's predicted settling at the goal (issue 35, item 5): the manifest's slowest local rate
equals the linearised loop's slowest eigenvalue computed apart (Pinocchio's M(q*), a
finite-difference Hess phi(q*), numpy), and a slow goal -- near a singularity, or past the spec's
horizon -- draws a warning before anything runs."""

import json

import numpy as np
import pytest

from nfgen.cli import main
from support import ROOT

pytest.importorskip("pinocchio")


def test_the_predicted_rates_are_the_linearised_loops():
    from conftest import simulation_controller
    from nfgen.simulate.problem import load_problem

    manifest = json.loads((ROOT / "generated" / "buehler" / "buehler.json").read_text())
    pred = manifest["paper"]["settling"]
    p = load_problem(*simulation_controller(ROOT / "specs" / "buehler.yaml"), plant=True)
    M, H = p.plant.mass_matrix(p.q_goal), p.hessian(p.q_goal[None], 1e-5)[0]
    assert pred["first_order"]["slowest_rate"] == pytest.approx(np.linalg.eigvalsh(H)[0], rel=1e-5)   # metric I
    n = len(M)
    Kd = np.array(manifest["paper"]["Kd"])
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, p.Kp * H), -np.linalg.solve(M, Kd)]])
    sigma = np.min(-np.linalg.eigvals(A).real)
    second = pred["second_order"]
    assert second["slowest_rate"] == pytest.approx(sigma, rel=1e-3)     # a double root: sqrt(FD error) apart
    assert second["slowest_mode"].startswith("double real root")
    # 5 % of a critically damped mode from rest: (1 + s t) exp(-s t) = 0.05
    t = second["settling_time_5pct"]
    assert (1 + sigma * t) * np.exp(-sigma * t) == pytest.approx(0.05, rel=2e-3)


def test_a_goal_near_the_wrist_singularity_is_flagged(tmp_path, capsys):
    text = (ROOT / "specs" / "puma560.yaml").read_text()
    text = text.replace("q5: [0.2, 1.6]", "q5: [0.02, 1.6]").replace(
        "q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, 0.7853981633974483, 0.0]",
        "q: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, 0.05, 0.0]")
    assert "0.05, 0.0]" in text
    (tmp_path / "near.yaml").write_text(text)
    assert main(["validate", str(tmp_path / "near.yaml")]) == 0
    err = capsys.readouterr().err
    assert "settles to 5 % in" in err and "beyond the threshold of 60 s" in err


def test_a_horizon_shorter_than_the_prediction_warns_in_validate_and_verify(tmp_path, capsys):
    text = (ROOT / "specs" / "buehler.yaml").read_text().replace("  Kd: critical", "  horizon: 0.5\n  Kd: critical")
    (tmp_path / "b.yaml").write_text(text)
    assert main(["validate", str(tmp_path / "b.yaml")]) == 0
    assert "beyond the horizon of 0.5 s" in capsys.readouterr().err
    assert main(["verify", str(tmp_path / "b.yaml"), "--samples", "200"]) == 0      # a warning, not a failure
    out = capsys.readouterr().out
    assert "settles at q* in time (linearised)" in out and "warn" in out and "beyond 0.5 s" in out
