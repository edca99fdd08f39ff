"""Generation time against the size of the box-torus model space Z = [-1, 1]^n x T^1 (Appendix
A): a joint_space spec with n bounded coordinates and one circular one, K tridiagonal (so the NF
couples its coordinates), timed for n = 2 ... 32 (seconds of CPU in this process: derive and
render the python and c targets).

    python benchmarks/codegen_scaling.py [--json benchmarks/results/codegen_scaling.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from nfgen.pipeline import generate_file

SIZES = (2, 4, 8, 12, 16, 24, 32)


def spec_text(n: int) -> str:
    names = [f"x{i}" for i in range(n)] + ["theta"]
    K = [[2.0 if i == j else (-0.5 if abs(i - j) == 1 else 0.0) for j in range(n)] for i in range(n)]
    goal = [0.1 * ((i % 3) - 1) for i in range(n)] + [0.5]
    return "\n".join([
        f"name: box_torus_n{n}",
        "configuration:",
        "  kind: joint_space",
        f"  coordinates: [{', '.join(names)}]",
        "  bounds:",
        *[f"    {c}: [-1.0, 1.0]" for c in names[:n]],
        "model_space:",
        "  kind: box_torus",
        f"  collars: [{', '.join(['0.05'] * n)}]",
        f"  K: {K}",
        "  kappa: [1.0]",
        "goal:",
        f"  q: {goal}",
        "controller:",
        "  Kd: 1.0",
        "",
    ])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in SIZES:
            path = Path(tmp) / f"box_torus_n{n}.yaml"
            path.write_text(spec_text(n))
            started = time.process_time()
            _, files = generate_file(path, ("python", "c"), [])
            seconds = time.process_time() - started
            size = sum(len(text) for name, text in files.items() if name.endswith(".c"))
            rows.append({"n": n, "m": 1, "cpu_seconds": seconds, "c_bytes": size})
            print(f"n = {n:2d}: {seconds:6.2f} s of CPU, C {size / 1024:6.1f} KB", file=sys.stderr, flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
