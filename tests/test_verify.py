"""`nfgen verify` (issue 14): every committed spec meets the paper's hypotheses on its sample, and
crafted specs that pass validation but break one are caught, with the hypothesis named and the
configuration that breaks it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import simulation_controller
from support import ROOT

from nfgen.cli import main
from nfgen.verify import table, verify

NAMES = ("planar", "buehler", "spatial", "puma560")
CRAFTED = ROOT / "tests" / "specs" / "verify"


def failing(report):
    return {c["hypothesis"]: c for c in report["checks"] if not c["passed"]}


@pytest.mark.parametrize("name", NAMES)
def test_committed_specs_meet_every_hypothesis(name):
    """All checks pass; the sample reaches within 1e-8 of dD; the critical points found are the goal
    and the 2^m - 1 saddles of Proposition 4 (none on the planar ordered interval), each saddle of
    index 1 with phi = 1/2 there (the torus factor's maximum)."""
    report = verify(*simulation_controller(ROOT / "specs" / f"{name}.yaml"), samples=600, seed=1)
    assert report["passed"], table(report)
    cov = report["coverage"]
    assert cov["samples"] >= 600 and cov["min_distance_to_boundary"] < 1e-8
    (crit,) = [c for c in report["checks"] if c["hypothesis"].startswith("phi Morse")]
    kinds = sorted(p["kind"] for p in crit["detail"]["critical_points"])
    assert kinds == (["goal"] if name == "planar" else ["goal", "saddle (index 1)"])
    for p in crit["detail"]["critical_points"]:
        if p["kind"] != "goal":
            assert p["phi"] == pytest.approx(0.5, abs=1e-6)
    print(table(report))


def test_a_domain_reaching_the_wrist_singularity_fails_local_diffeomorphism(tmp_path, capsys):
    """The PUMA with q5 in [5e-5, 1.6] passes validation (limits holding q5 = 0 itself are refused,
    test_validation), but verify finds D(f o h) nearly losing rank at the edge q5 = 5e-5: exit 1,
    the hypothesis and the configuration named."""
    spec = CRAFTED / "puma_wrist_near.yaml"
    assert main(["validate", str(spec)]) == 0
    out = tmp_path / "v.json"
    assert main(["verify", str(spec), "--samples", "600", "--json", str(out)]) == 1
    report = json.loads(out.read_text())
    assert not report["passed"]
    bad = failing(report["specs"][0])
    local = bad["g o c a local diffeomorphism on D"]
    assert local["detail"]["ratio"] < 1e-4
    assert abs(local["worst_q"][4]) < 1e-3                      # next to q5 = 0, the wrist singularity
    assert "FAIL" in capsys.readouterr().out


def test_a_domain_across_the_elbow_fold_fails_local_diffeomorphism(tmp_path):
    """The PUMA with its elbow free to stretch inside D: the map folds over at q3 = -4.666 and verify's
    search down the smallest singular value finds the fold (sigma_min < 1e-6 of its median)."""
    out = tmp_path / "v.json"
    assert main(["verify", str(CRAFTED / "puma_elbow_fold.yaml"), "--samples", "600", "--json", str(out)]) == 1
    bad = failing(json.loads(out.read_text())["specs"][0])
    local = bad["g o c a local diffeomorphism on D"]
    assert local["detail"]["ratio"] < 1e-6
    assert local["worst_q"][2] == pytest.approx(-4.666, abs=0.01)


def test_an_arm_without_limits_fails_injectivity(tmp_path):
    """Without its limits the Buehler arm shows the same pointer from a second branch: verify finds
    a second preimage in D (and the critical points it brings), exit 1."""
    out = tmp_path / "v.json"
    assert main(["verify", str(CRAFTED / "buehler_no_limits.yaml"), "--samples", "600", "--json", str(out)]) == 1
    bad = failing(json.loads(out.read_text())["specs"][0])
    one = bad["g o c one-to-one on D"]
    qa, qb = np.array(one["worst_q"]), np.array(one["detail"]["second_preimage"])
    assert np.max(np.abs(np.arctan2(np.sin(qa - qb), np.cos(qa - qb)))) > 1.0
    assert "phi Morse, only minimum q*, saddles as predicted" in bad


def test_same_seed_same_report_and_invalid_input(tmp_path, capsys):
    spec = str(ROOT / "specs" / "buehler.yaml")
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["verify", spec, "--samples", "300", "--seed", "3", "--json", str(a)]) == 0
    assert main(["verify", spec, "--samples", "300", "--seed", "3", "--json", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "specs" / "buehler.yaml").read_text().replace("kappa: [0.5]", "kappa: [-0.5]"))
    out = tmp_path / "c.json"
    assert main(["verify", str(bad), "--json", str(out)]) == 2
    assert "kappa" in capsys.readouterr().err and not out.exists()
    assert main(["verify", spec, "--samples", "10"]) == 2
