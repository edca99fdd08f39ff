"""`nfgen simulate` attacked (issue 32): its outputs, its options, a diverging trial, a seeded fuzz
of its command line.  (tests/README.md lists what is attacked where.)"""

from __future__ import annotations

import numpy as np
import pytest

from cli_sandbox import PATHS, Sandbox, cache_derivations, command_lines, fuzz, refused, run

PLANAR, BUEHLER = "specs/planar.yaml", "specs/buehler.yaml"


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    return Sandbox.build(tmp_path_factory.mktemp("simulate") / "box")


@pytest.fixture(autouse=True)
def cached(monkeypatch):
    cache_derivations(monkeypatch)


# -- the reproductions of the issue -------------------------------------------------------------

@pytest.mark.parametrize("argv, words", [
    ([PLANAR, "--trials", "2", "--starts", "uniform", "--plot", "gen"], ["gen", "planar.c"]),
    ([BUEHLER, "--trials", "2", "--plot", "plots"], ["plots", "planar"]),          # another spec's figures
    ([PLANAR, "--trials", "2", "--plot", "notes"], ["todo.txt"]),
    ([PLANAR, "--trials", "2", "--json", PLANAR], ["input"]),
    ([PLANAR, "--trials", "2", "--json", "link.json"], ["symbolic link"]),
    ([PLANAR, "--trials", "2", "--json", "notes"], ["directory"]),
    ([PLANAR, "--trials", "2", "--json", "empty/r.json", "--plot", "empty"], ["inside the --plot"]),
    ([PLANAR, "--seed", "-1"], ["--seed"]),
    ([PLANAR, "--trials", "1000000000"], ["--trials"]),
    ([PLANAR, "--scheduler", "notaurl"], ["--scheduler"]),
    ([PLANAR, "--noise", "inf", "--plant", "position"], ["--noise"]),
    ([PLANAR, "--noise", "0.5"], ["--noise", "position"]),
    ([PLANAR, "--detune", "2"], ["--detune", "second"]),
    ([PLANAR, "--kinetic", "0.5"], ["--kinetic", "second"]),
    ([PLANAR, "--plant", "position", "--t-end", "2.5"], ["--t-end", "iteration"]),
    ([BUEHLER, "--plant", "second", "--kinetic", "1e300", "--trials", "2"], ["--kinetic"]),
    ([PLANAR, "--workers", "0"], ["--workers"]),
], ids=lambda v: " ".join(v) if isinstance(v, list) and v and v[0].startswith("specs") else None)
def test_the_issues_reproductions_are_refused(box, capsys, argv, words):
    refused(box, capsys, ["simulate", *argv], words)


def test_one_trial_of_mixed_starts_runs(box, capsys):
    """`--trials 1` with the default `--starts mixed` raised ValueError in starts.py."""
    outcome = run(box, ["simulate", PLANAR, "--trials", "1", "--t-end", "2", "--json", "new.json"], capsys)
    assert outcome.code == 0, outcome.err
    import json
    report = json.loads((box.root / "new.json").read_text())
    assert sum(c["succeeded"] + c["visibility_lost"] + c["stalled"] + c["timeout"] + c["diverged"]
               for c in report["controllers"].values()) == len(report["controllers"])
    box.reset()


def test_its_own_figures_are_replaced_and_an_earlier_report_overwritten(box, capsys):
    outcome = run(box, ["simulate", PLANAR, "--controller", "nf", "--trials", "1", "--t-end", "1",
                        "--plot", "plots", "--json", "existing.json"], capsys)
    assert outcome.code == 0, outcome.err
    names = {p.name for p in (box.root / "plots").iterdir()}
    assert "plots.json" in names and "summary.png" in names
    assert (box.root / "plots" / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"    # a real one now
    assert '"controllers"' in (box.root / "existing.json").read_text()
    assert (box.root / "victim.txt").read_text().startswith("a file of the user's")
    box.reset()


def test_a_trial_that_cannot_finish_ends_as_diverged(monkeypatch):
    """A trial past its wall time (or with an overflowing state) is its own outcome, `diverged`,
    with the reason, and the sweep goes on: the second-order plant at a huge kinetic energy used
    to stay in solve_ivp for ever."""
    from support import ROOT
    from nfgen.simulate import engine
    from nfgen.simulate.problem import generate_controller
    from nfgen.simulate.runner import Options, run as run_sweep

    monkeypatch.setattr(engine, "TRIAL_SECONDS", 0.0)
    data, files = generate_controller(ROOT / PLANAR)
    report, _ = run_sweep(data, files, Options(plant="first", controllers=("nf",), trials=2, seed=0,
                                               starts="uniform", t_end=5.0))
    c = report["controllers"]["nf"]
    assert c["diverged"] == 2 and all(t["outcome"] == "diverged" for t in c["per_trial"])
    assert all("wall" in t["reason"] for t in c["per_trial"]), c["per_trial"]


def test_an_overflowing_state_ends_as_diverged(monkeypatch):
    from support import ROOT
    from nfgen.simulate import engine
    from nfgen.simulate.problem import generate_controller
    from nfgen.simulate.runner import Options, run as run_sweep

    monkeypatch.setattr(engine, "STATE_BOUND", 1e-3)        # every state "overflows" at once
    data, files = generate_controller(ROOT / PLANAR)
    report, _ = run_sweep(data, files, Options(plant="first", controllers=("nf",), trials=1, seed=0,
                                               starts="uniform", t_end=5.0))
    trial = report["controllers"]["nf"]["per_trial"][0]
    assert trial["outcome"] == "diverged" and "overflowed" in trial["reason"], trial


# -- the fuzz -----------------------------------------------------------------------------------

POOLS = {             # option: (good values, bad values)
    "SPEC": ([[PLANAR]] * 3 + [[BUEHLER]], [["specs/missing.yaml"], ["victim.txt"], [PLANAR, BUEHLER]]),
    "--plant": (["first", "first", "position", "second"], ["third"]),
    "--trials": ([1, 2], [0, -1, 1_000_000_000, "x", "1e3", 1_000_001]),
    "--t-end": ([0.5, 1, 2], [3.5, 0, -1, "inf", "nan", 1e12]),
    "--seed": ([0, 7], [-1, 2 ** 64, "abc"]),
    "--starts": (["uniform", "near-edge", "mixed"], ["edge"]),
    "--noise": ([0, 0.5], ["inf", "nan", -1, 1e5]),
    "--kinetic": ([0.5, 2], [1e300, -1, "nan"]),
    "--detune": ([1, 0.5], [0, 1e300, "nan"]),
    "--torque-limit": ([10], [0, -5, "inf"]),
    "--ibvs-depth": (["true", "goal"], ["x"]),
    "--controller": (["nf", "ibvs", "potential-4"], ["pid"]),
    "--scenario": ([], ["nosuch"]),
    "--json": PATHS,
    "--plot": PATHS,
    "--workers": ([1, 2], [0, 65, -3]),
    "--scheduler": ([], ["notaurl", "tcp://", "http://x:1", "tcp://host:port"]),
}


@pytest.mark.parametrize("chunk", range(8))
def test_fuzz_of_the_command_line(box, capsys, chunk):
    """400 seeded command lines (8 x 50): each answers (0, or 2 with a message), within 60 s, with
    no traceback and no file lost outside its named outputs."""
    rng = np.random.default_rng([32, 1, chunk])
    lines = command_lines(rng, POOLS, 50, always=("--trials", "--t-end"), p=0.2)
    failures, ran = fuzz(box, "simulate", lines, capsys)
    assert not failures, failures[:5]
    assert ran >= 2, f"only {ran} of 50 command lines reached a sweep: the fuzz must reach the work too"


def test_a_start_that_is_no_state_ends_as_diverged_not_a_crash(monkeypatch):
    """A NaN start (a near-edge start beyond a non-star-shaped D's first exit gave one) made
    solve_ivp raise through the whole sweep; now that trial ends `diverged` with its reason."""
    import numpy as np
    from support import ROOT
    from nfgen.simulate.problem import generate_controller
    from nfgen.simulate.runner import Options, run as run_sweep

    data, files = generate_controller(ROOT / BUEHLER)            # second order: solve_ivp per trial
    goal = [float(v) for v in __import__("yaml").safe_load((ROOT / BUEHLER).read_text())["goal"]["q"]]
    q0 = [[goal[0] + 0.05] + goal[1:]] * 2
    qdot0 = [[float("nan"), 0.0, 0.0], [0.0, 0.0, 0.0]]       # a start outside D gave a NaN velocity
    report, _ = run_sweep(data, files, Options(plant="second", controllers=("nf",), trials=2, seed=0,
                                               starts="uniform", t_end=2.0, q0=q0, qdot0=qdot0))
    first, second = report["controllers"]["nf"]["per_trial"]
    assert first["outcome"] == "diverged" and "not finite" in first["reason"], first
    assert second["outcome"] != "diverged" and np.isfinite(second["time"])
