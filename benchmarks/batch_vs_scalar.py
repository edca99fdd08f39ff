"""The python-batch module against the scalar Python module called in a loop, per point.

For each spec, N configurations of D are drawn around the goal (outside D the scalar
functions return at their first failed guard: a sweep over D is the case to time), and each function of the manifest is timed both ways in the same run:
the scalar function called once per row, and the batch function once on the stacked rows.
Rounds are interleaved (scalar, batch, scalar, batch, ...) and the best of each is kept (the
batch call as the best of three consecutive calls, so each side runs warm).  Reported:
microseconds per point and the ratio scalar / batch.  Results are checked equal (1e-12) on
every row before timing.

    python benchmarks/batch_vs_scalar.py [SPEC ...] [--points N] [--rounds R] [--json FILE]

Timings depend on the machine; only the ratio within one run means anything.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from nfgen.cli import main as nfgen_main
from nfgen.harness import agree, load_python, manifest_of, through_inverse_camera_map

ROOT = Path(__file__).resolve().parents[1]


def stacked_inputs(py, names, qs, rng):
    cols = {"q": qs, "qdot": rng.normal(size=qs.shape)}
    if "y" in names:
        cols["y"] = np.array([py.camera_map(q) for q in qs]) + rng.normal(size=(len(qs), py.NY)) * 0.3
    if "z" in names or "H" in names:
        z = np.array([py.model_map(q) for q in qs])
        cols["z"] = z
        if hasattr(py, "model_to_pose"):
            cols["H"] = np.array([np.asarray(py.model_to_pose(v)).ravel() for v in z])
    return [cols[n] for n in names]


def best_of(fn, rounds):
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def run(name: str, out: Path, n: int, rounds: int, rng) -> list[dict]:
    py = load_python(out / name / f"{name}.py", f"{name}_scalar")
    batch = load_python(out / name / f"{name}_batch.py", f"{name}_batch")
    manifest = manifest_of(out / name)
    goal = np.asarray(py.Q_GOAL, dtype=float)
    # points of D (a sweep over the safe set): outside D the scalar functions return early
    qs = np.empty((0, goal.size))
    while len(qs) < n:
        draw = goal + rng.normal(size=(n, goal.size)) * 0.1 * np.maximum(1.0, np.abs(goal))
        qs = np.vstack([qs, draw[batch.in_domain(draw)]])
    qs = qs[:n]
    rows = []
    for f in manifest["functions"]:
        names = [a for a, _ in f["inputs"]]
        # c^-1 is iterative and runs row by row in both modules: fewer rows for the image functions
        count = n if not (f["name"] in ("pose_from_image", "control_from_image", "position_step")
                          or (f["name"] == "image_to_model" and "pose_from_image" in batch.__dict__)) else n // 20
        args = [a[:count] for a in stacked_inputs(py, names, qs[:count], rng)]
        scalar_fn, batch_fn = getattr(py, f["name"]), getattr(batch, f["name"])
        loop = lambda: [scalar_fn(*(a[i] for a in args)) for i in range(count)]  # noqa: E731
        stacked = lambda: batch_fn(*args)  # noqa: E731
        s_out, b_out = loop(), stacked()
        # through the iterative c^-1 the two agree to where Levenberg-Marquardt stops (tests/test_batch.py)
        inverse = through_inverse_camera_map(f)
        for i in range(count):
            assert agree(s_out[i], b_out[i], 1e-8 if inverse else 1e-12, whole=inverse), (f["name"], i)
        t_scalar = t_batch = np.inf
        for _ in range(rounds):                 # interleaved rounds
            # each side warm: the scalar loop runs N calls back to back; the batch call, one call,
            # is timed as the best of three in a row (else it pays for the caches the loop left)
            t_scalar = min(t_scalar, best_of(loop, 1))
            t_batch = min(t_batch, best_of(stacked, 3))
        defined = sum(bool(np.all(np.isfinite(np.asarray(v, dtype=float)))) for v in s_out)
        rows.append({"spec": name, "function": f["name"], "points": count, "defined": defined,
                     "scalar_us": 1e6 * t_scalar / count, "batch_us": 1e6 * t_batch / count,
                     "ratio": t_scalar / t_batch})
        print(f"{name:10s} {f['name']:20s} N={count:6d} scalar {rows[-1]['scalar_us']:9.2f} us  "
              f"batch {rows[-1]['batch_us']:8.3f} us  ratio {rows[-1]['ratio']:7.1f}", flush=True)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="*", default=["planar", "buehler", "spatial", "puma560"])
    parser.add_argument("--points", type=int, default=10_000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(20261214)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for s in args.specs:           # one spec per call: --out names its own directory
            if nfgen_main(["generate", str(ROOT / "specs" / f"{s}.yaml"), "--out", str(out / s), "--target", "python",
                           "--target", "python-batch"]):
                return 2
        for name in args.specs:
            results += run(name, out, args.points, args.rounds, rng)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
