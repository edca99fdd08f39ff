"""`nfgen bench`: a quick run on one spec writes the contract's report, with every peer measured
against the nfgen implementation it names, and the C implementations agreeing before they are
timed.  No wall-clock time is asserted: speed figures live in benchmarks/ and the README."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from support import ROOT

pytest.importorskip("casadi")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    run = subprocess.run([sys.executable, "-m", "nfgen", "bench", str(ROOT / "specs" / "buehler.yaml"), "--quick",
                          "--json", str(out)], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert "nf_gradient" in run.stdout
    return json.loads(out.read_text())


def test_the_report_has_the_contracts_shape(report):
    assert set(report) == {"machine", "results", "codegen_seconds"}
    assert report["machine"]["cores"] >= 1 and report["machine"]["cpu"]
    assert report["codegen_seconds"]["buehler"] > 0
    for row in report["results"]:
        assert {"spec", "function", "impl", "ns_per_call", "ns_min", "ns_max", "ops"} <= set(row)
        assert 0 < row["ns_min"] <= row["ns_per_call"] <= row["ns_max"] < math.inf


def test_every_peer_is_measured_and_compared(report):
    rows = {(r["function"], r["impl"]): r for r in report["results"]}
    for fn in ("nf", "nf_gradient", "control"):
        for impl in ("nfgen-c", "casadi-c", "nfgen-python", "nfgen-python-batch", "casadi-python-function",
                     "casadi-python-map"):
            assert (fn, impl) in rows, (fn, impl)
        # CasADi's C, in both formulations of the pointer's angle (the buehler arm's: from the image
        # point whose atan2 it is, and by atan2 and the half angle's sine), computes the same
        # function as nfgen's before either is timed
        for impl in ("casadi-c", "casadi-c-angle"):
            assert rows[(fn, impl)]["max_rel_difference"] < 1e-12
            assert rows[(fn, impl)]["against"] == "nfgen-c"
            assert rows[(fn, impl)]["ratio"] == pytest.approx(
                rows[(fn, impl)]["ns_per_call"] / rows[(fn, "nfgen-c")]["ns_per_call"])
    # the box-torus gradient against the hand-written one, which agrees to rounding
    assert rows[("model_nf_gradient", "hand-c")]["max_rel_difference"] < 1e-13
    assert rows[("nf", "nfgen-c")]["ops"] > 0


def test_a_bad_spec_is_refused_before_anything_runs(tmp_path):
    out = tmp_path / "bench.json"
    run = subprocess.run([sys.executable, "-m", "nfgen", "bench", str(tmp_path / "missing.yaml"), "--json", str(out)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and "no such file" in run.stderr
    assert not out.exists()


def test_the_peer_gets_the_printers_rewrites():
    """CasADi's translation writes what nfgen's printers write: a product's reciprocals as one
    denominator (SymPy holds 1/(b c) as b^-1 c^-1) and x^(-1/2) as 1/sqrt(x), never pow; the
    values are the expressions'."""
    import casadi as ca
    import sympy as sp

    from nfgen.peers.casadi_peer import to_casadi

    a, b, c = sp.symbols("a b c", real=True)
    x = ca.SX.sym("x", 3)
    env = {a: x[0], b: x[1], c: x[2]}
    point = {a: 1.5, b: -2.0, c: 3.0}
    for expr, divisions in ((a / (b * c), 1), (3 * a / (b ** 2 * sp.sqrt(c)), 1), (1 / (a * b * c), 1),
                            (a * b - c / a, 1), (a / b + c / (a * b), 2)):
        out = to_casadi(expr, env)
        assert str(out).count("/") == divisions, (expr, str(out))
        assert "pow" not in str(out)
        value = float(ca.Function("f", [x], [out])([point[a], point[b], point[c]]))
        assert value == pytest.approx(float(expr.subs(point)), rel=1e-15)
