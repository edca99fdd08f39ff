"""The analogue of the paper's Table 2 (Section 5.3): the position command from noisy images.

Each run starts at a configuration drawn uniformly in model space (z uniform in the box
[-0.95, 0.95]^5 x S^1, mapped back through f^-1, and for the arm kept where the chain reaches it
with in_domain true), then repeats: measure y = c(q) + N(0, sigma^2) pixels, command q <- the
generated position_step(y, q) (the RTX accepted position commands only).  Reported per spec, as
in the paper: runs within 2 px RMS of the goal image after 30 iterations, the 5 % settling
iteration (the first after which the RMS error stays below 5 % of its initial value), the final
RMS error, how often the command was RECOVERED or failed (NaN), and whether the truth left D.

    python benchmarks/position_command_table2.py [--runs N] [--noise PX] [--seed S] [SPEC ...]

The paper: 198 of 203 runs within 30 iterations, 5 % settling in 10-14 iterations, 1-2 px.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from nfgen.harness import load_python

ROOT = Path(__file__).resolve().parents[1]


def load(name: str):
    path = ROOT / "generated" / name / f"{name}.py"
    return load_python(path, f"{name}_table2"), json.loads(path.with_suffix(".json").read_text())


def starts(py, manifest, n, rng):
    """Starts uniform in model space; for the free body q is read off f^-1(z), for the arm a
    start is found by the command itself from the goal with the noiseless image of f^-1(z)."""
    out = []
    th = manifest["paper"]["theta_max"]
    chain = "limits" in manifest["paper"] or manifest["coordinates"][0] != "T_x"
    tries = 0
    while len(out) < n and tries < 100 * n:
        tries += 1
        z = np.concatenate([rng.uniform(-0.95, 0.95, 5), rng.uniform(-np.pi, np.pi, 1)])
        if not chain:
            H = py.model_to_pose(z)
            q = np.array([*H[:3, 3], z[3] * th, z[4] * th, z[5]])
        else:
            # drive the arm there: gradient descent on |f(h(q)) - z| from the goal, in D
            q = np.array(py.Q_GOAL, dtype=float)
            for _ in range(200):
                J, zq = py.model_map_jacobian(q), py.model_map(q)
                if not np.all(np.isfinite(zq)):
                    break
                r = zq - z
                r[5] = np.arctan2(np.sin(r[5]), np.cos(r[5]))
                dq = np.linalg.lstsq(J, -r, rcond=None)[0]
                t = 1.0
                while t > 1e-3 and not py.in_domain(q + t * dq):
                    t /= 2
                q = q + t * dq
                if np.max(np.abs(r)) < 1e-6:
                    break
            if np.max(np.abs(r)) > 1e-3:
                continue
        if py.in_domain(q):
            out.append(q)
    return out


def run(py, q0, noise, rng, iterations=30):
    y_goal = py.camera_map(py.Q_GOAL)
    q = q0.copy()
    rms = [np.sqrt(np.mean((py.camera_map(q) - y_goal) ** 2))]
    recovered = failed = left = 0
    for _ in range(iterations):
        y = py.camera_map(q) + rng.normal(size=py.NY) * noise
        status, q_next = py.position_command(y, q)
        if status == py.RECOVERED:
            recovered += 1
        if not np.all(np.isfinite(q_next)):
            failed += 1
            break
        q = q_next
        if not py.in_domain(q):
            left += 1
            break
        rms.append(np.sqrt(np.mean((py.camera_map(q) - y_goal) ** 2)))
    rms = np.array(rms)
    below = rms < 0.05 * rms[0]
    settle = next((k for k in range(len(rms)) if below[k:].all()), None)
    return rms, settle, recovered, failed, left


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("specs", nargs="*", default=["spatial", "puma560"])
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--noise", type=float, default=0.3)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args(argv)
    print("| spec | runs | within 2 px after 30 | 5 % settling, median (90 %) | final RMS px, median | "
          "recovered commands | failed | truth left D |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.specs:
        py, manifest = load(name)
        rng = np.random.default_rng(args.seed)
        results = [run(py, q0, args.noise, rng) for q0 in starts(py, manifest, args.runs, rng)]
        ok = sum(r[0][-1] < 2.0 and len(r[0]) == 31 for r in results)
        settle = [r[1] for r in results if r[1] is not None]
        final = np.median([r[0][-1] for r in results])
        print(f"| {name} | {len(results)} | {ok} | {np.median(settle):.0f} ({np.percentile(settle, 90):.0f}) | "
              f"{final:.2f} | {sum(r[2] for r in results)} | {sum(r[3] for r in results)} | "
              f"{sum(r[4] for r in results)} |")


if __name__ == "__main__":
    main()
