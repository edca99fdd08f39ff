"""`controller: {Kd: critical}` (issue 35, Section 5.2): K_d tuned so that the loop linearised at
the goal is critically damped in every mode.  Checked against the plant Pinocchio builds from the
same spec (the simulator's truth plant) and Hess phi(q*) by central differences of the generated
gradient -- nothing of nfgen's exact computation -- through scipy's matrix square roots and the
eigenvalues of the linearised loop."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import sqrtm

from support import ROOT, load_python

pytest.importorskip("pinocchio")


def linearised(name):
    from nfgen.simulate.problem import load_problem
    from conftest import simulation_controller

    spec_data, files = simulation_controller(ROOT / "specs" / f"{name}.yaml")
    p = load_problem(spec_data, files, plant=True)
    M = p.plant.mass_matrix(p.q_goal)
    H = p.hessian(p.q_goal[None], 1e-5)[0]
    return p, M, H


def test_the_buehler_arms_kd_is_the_critical_one():
    p, M, H = linearised("buehler")
    manifest = json.loads((ROOT / "generated" / "buehler" / "buehler.json").read_text())
    Kd = np.array(manifest["paper"]["Kd"])
    root = np.real(sqrtm(M))
    inv = np.linalg.inv(root)
    expected = 2 * root @ np.real(sqrtm(inv @ (p.Kp * H) @ inv)) @ root - np.diag(p.plant.viscous)
    np.testing.assert_allclose(Kd, expected, rtol=1e-6, atol=1e-8)
    # every mode critically damped: the linearised loop's eigenvalues are real and come in pairs
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, p.Kp * H), -np.linalg.solve(M, Kd + np.diag(p.plant.viscous))]])
    lam = np.sort(np.linalg.eigvals(A).real)
    assert np.abs(np.linalg.eigvals(A).imag).max() < 1e-3 * np.abs(lam).max()
    np.testing.assert_allclose(lam[0::2], lam[1::2], rtol=1e-3)
    # (the spec's former diag(2, 2, 0.5) damped its modes at 0.54, 0.44 and 4.65)
    assert manifest["paper"]["Kd_rule"] == {"critical": True, "damping_ratio": 1.0, "linearised_at": "q_goal",
                                            "form": "modal (full matrix)"}


def test_a_stated_damping_ratio_is_met_in_every_mode(tmp_path):
    from nfgen.spec import load_spec
    from nfgen.pipeline import build_problem

    text = (ROOT / "specs" / "buehler.yaml").read_text().replace(
        "  Kd: critical", "  damping_ratio: 0.7\n  Kd: critical")
    (tmp_path / "b.yaml").write_text(text)
    problem = build_problem(load_spec(tmp_path / "b.yaml"))
    Kd = np.array(problem.spec.controller.Kd)
    p, M, H = linearised("buehler")
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, p.Kp * H), -np.linalg.solve(M, Kd)]])
    lam = np.linalg.eigvals(A)
    np.testing.assert_allclose(-lam.real / np.abs(lam), 0.7, rtol=1e-4)


@pytest.mark.parametrize("edit, words", [
    (lambda t: t.replace("  Kd: critical", "  Kd: criticl"), "critical"),
    (lambda t: t.replace("  Kd: critical", "  Kd: [1, 1, 1]\n  damping_ratio: 1.0"), "Kd: critical"),
    (lambda t: t.replace("  Kd: critical", "  Kd: critical\n  damping_ratio: -1"), "damping ratio"),
    (lambda t: t[:t.index("dynamics:")] + t[t.index("controller:"):].replace("  gravity_compensation: true", ""),
     "no `dynamics:`"),
])
def test_mistakes_are_refused(tmp_path, capsys, edit, words):
    from nfgen.cli import main

    (tmp_path / "b.yaml").write_text(edit((ROOT / "specs" / "buehler.yaml").read_text()))
    assert main(["validate", str(tmp_path / "b.yaml")]) == 2
    assert words in capsys.readouterr().err
