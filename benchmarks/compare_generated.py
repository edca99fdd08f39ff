"""The committed generated code against an earlier version of it, function by function.

Issue 10 (the one-pipeline redesign) may change the generated files only where it changes their
structure: every function must keep its results.  This script checks out ``generated/`` at a
baseline commit, loads both versions of each spec's Python and compiles both C files, and
evaluates every public function the two manifests share on the same points: configurations of
D around the goal (half of them drawn wide, so some are outside D, where both must fail alike),
their images and model coordinates and poses.  Agreement means the same failures (NaN, error
code) and, elsewhere, |new - old| <= tol * max(1, |old|) entrywise.

    python benchmarks/compare_generated.py [--against REV] [--points N] [--tol T]

Exit status 1 if any function of any spec disagrees.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from nfgen.harness import CModule, agree, compile_shared, load_python, manifest_of, near_and_far

ROOT = Path(__file__).resolve().parents[1]
#: The last commit before the redesign of issue 10 (the generated files as issues 8 and 9 left them).
BASELINE = "0775efa"


def checkout(rev: str, name: str, into: Path) -> Path:
    out = into / rev / name
    out.mkdir(parents=True, exist_ok=True)
    listing = subprocess.run(["git", "ls-tree", "--name-only", f"{rev}:generated/{name}"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout.split()
    for file in listing:
        text = subprocess.run(["git", "show", f"{rev}:generated/{name}/{file}"], cwd=ROOT, capture_output=True,
                              check=True).stdout
        (out / file).write_bytes(text)
    return out


def inputs_for(py, names, q, rng):
    values = []
    for n in names:
        if n == "q":
            values.append(q)
        elif n == "qdot":
            values.append(rng.normal(size=q.size))
        elif n == "y":
            values.append(np.asarray(py.camera_map(q)) + rng.normal(size=py.NY) * 0.3)
        elif n == "z":
            values.append(np.asarray(py.model_map(q)))
        elif n == "H":
            values.append(np.asarray(py.model_to_pose(py.model_map(q))).ravel())
        else:
            raise KeyError(n)
    return values


def compare(name: str, old_dir: Path, build: Path, n: int, tol: float) -> list[str]:
    new_dir = ROOT / "generated" / name
    new_py = load_python(new_dir / f"{name}.py", f"{name}_new")
    old_py = load_python(old_dir / f"{name}.py", f"{name}_old")
    new_m, old_m = manifest_of(new_dir), manifest_of(old_dir)
    (build / "new").mkdir(exist_ok=True)
    (build / "old").mkdir(exist_ok=True)
    new_c = CModule(compile_shared(new_dir / f"{name}.c", build / "new"), new_m)
    old_c = CModule(compile_shared(old_dir / f"{name}.c", build / "old"), old_m)
    old_functions = {f["name"]: f for f in old_m["functions"]}
    rng = np.random.default_rng(20261214)
    qs = near_and_far(new_py, n, rng)
    report = []
    for f in new_m["functions"]:
        if f["name"] not in old_functions:
            report.append(f"  {f['name']:20s} new (no earlier version)")
            continue
        names = [a for a, _ in f["inputs"]]
        bad = inside = 0
        for q in qs:
            args = inputs_for(new_py, names, q, rng)
            py_new, py_old = getattr(new_py, f["name"])(*args), getattr(old_py, f["name"])(*args)
            rc_new, c_new = new_c.call(f["name"], *args)
            rc_old, c_old = old_c.call(f["name"], *args)
            if isinstance(py_new, tuple):       # (status, value) of a command
                same = py_new[0] == py_old[0] and agree(py_old[1], py_new[1], tol)
            else:
                same = agree(py_old, py_new, tol)
            same = same and rc_new == rc_old and (c_new is None or agree(c_old, c_new, tol))
            bad += not same
            inside += rc_old == 1 if c_old is None else rc_old == 0
        status = "agrees" if bad == 0 else f"DISAGREES at {bad}"
        report.append(f"  {f['name']:20s} {status} ({len(qs)} points, {inside} where it is defined)")
        if bad:
            report[-1] = "!" + report[-1][1:]
    return report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default=BASELINE, help=f"the baseline commit (default {BASELINE})")
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--tol", type=float, default=1e-12)
    parser.add_argument("names", nargs="*", help="spec names (default: every directory of generated/)")
    args = parser.parse_args(argv)
    names = args.names or sorted(p.name for p in (ROOT / "generated").iterdir() if p.is_dir())
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in names:
            old = checkout(args.against, name, tmp)
            build = tmp / "build" / name
            build.mkdir(parents=True)
            lines = compare(name, old, build, args.points, args.tol)
            print(f"{name} (against {args.against}, tol {args.tol:g}):")
            print("\n".join(lines), flush=True)
            failed |= any(line.startswith("!") for line in lines)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
