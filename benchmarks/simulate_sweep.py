"""A 1,000-trial first-order sweep of the Buehler spec (issue 13's speed target: under a minute on
the 2-core machine), and the same integrator driven by the scalar module in a Python loop.

Both sides run the same batched Heun integrator of nfgen/simulate/engine.py with the same truth
monitor; only the evaluation of the field (12) differs: the python-batch target once per step
on every active trial, or the scalar `gradient_step` called row by row.  The scalar side runs on
a subset of the starts (it is the slow one) and is reported per trial; the two agree on the
outcome of every common trial.  Wall-clock seconds of the whole sweep (generation excluded,
since the generated code is reused), 1 and 2 workers, in one run.

    python benchmarks/simulate_sweep.py [--trials 1000] [--scalar-trials 100] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from nfgen.simulate import engine
from nfgen.simulate.laws import make_law
from nfgen.simulate.problem import generate_controller, load_problem
from nfgen.simulate.runner import Options, draw_starts, limits, run

ROOT = Path(__file__).resolve().parents[1]


class ScalarLoop:
    """The nf law evaluated by the scalar module, one Python call per trial."""

    name = "nf"

    def __init__(self, problem):
        self.py = problem.py

    def velocity(self, q, y=None):
        return np.array([self.py.gradient_step(row) for row in np.atleast_2d(q)], dtype=float)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--scalar-trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "results" / "simulate_sweep.json"))
    args = ap.parse_args(argv)

    spec_data, files = generate_controller(ROOT / "specs" / "buehler.yaml")
    o = Options(controllers=("nf",), trials=args.trials, seed=args.seed, keep_traces=0)
    wall = {}
    for workers in (1, 2):
        t = time.perf_counter()
        report, _ = run(spec_data, files, o, workers=workers)
        wall[workers] = time.perf_counter() - t
        c = report["controllers"]["nf"]
        print(f"batched, {workers} worker(s): {args.trials} trials in {wall[workers]:.1f} s "
              f"({c['succeeded']} succeeded, {c['visibility_lost']} lost, {c['stalled']} stalled, {c['timeout']} timeout)")

    problem = load_problem(spec_data, files)
    q0, _, _, _ = draw_starts(problem, o)
    sub = q0[: args.scalar_trials]
    lim = limits(problem, o)
    timing = {}
    outcomes = {}
    for label, law in (("batch", make_law("nf", problem)), ("scalar", ScalarLoop(problem))):
        t = time.perf_counter()
        mon = engine.first_order(problem, law, sub, lim)
        timing[label] = time.perf_counter() - t
        outcomes[label] = [tr.outcome for tr in mon.tracks]
    assert outcomes["batch"] == outcomes["scalar"], "the scalar and batched fields disagree on an outcome"
    ratio = timing["scalar"] / timing["batch"]
    print(f"{args.scalar_trials} trials, 1 process: batched {timing['batch']:.2f} s, scalar loop {timing['scalar']:.2f} s "
          f"(scalar / batched = {ratio:.1f})")
    out = {"machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                       "python": platform.python_version()},
           "spec": "buehler", "plant": "first", "trials": args.trials, "seed": args.seed,
           "wall_seconds": {"1_worker": wall[1], "2_workers": wall[2]},
           "subset": {"trials": args.scalar_trials, "batch_seconds": timing["batch"],
                      "scalar_seconds": timing["scalar"], "scalar_over_batch": ratio}}
    Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
