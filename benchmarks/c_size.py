"""The generated C's size: every kernel lowered together (the committed form, `family.lower_family`)
against every kernel lowered on its own (each public function a straight-line program of its own,
as before issue 11's item 6), for each committed spec; and the object code gcc -O2 makes of each.

    python benchmarks/c_size.py [--json benchmarks/results/c_size.json]

Both forms come from the same function definitions in this process; only the lowering differs.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path

from nfgen.derivation.functions import definitions, derive
from nfgen.derivation.lowering import clear_layer_cache, lower
from nfgen.pipeline import build_problem
from nfgen.render import render_files
from nfgen.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("buehler", "planar", "puma560", "spatial")


def object_size(c_text: str, h_text: str, name: str) -> int:
    """Bytes of text (code and constants) gcc -O2 makes of the C."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / f"{name}.c").write_text(c_text)
        (Path(tmp) / f"{name}.h").write_text(h_text)
        obj = Path(tmp) / f"{name}.o"
        subprocess.run(["gcc", "-std=c99", "-O2", "-c", str(Path(tmp) / f"{name}.c"), "-o", str(obj)], check=True)
        out = subprocess.run(["size", str(obj)], check=True, capture_output=True, text=True).stdout
        return int(out.splitlines()[1].split()[0])


def sizes(name: str) -> dict:
    problem = build_problem(load_spec(ROOT / "specs" / f"{name}.yaml"))
    together = derive(problem.spec, problem.geometry, problem.model)
    defs, _, _ = definitions(problem.spec, problem.geometry, problem.model)
    clear_layer_cache()
    try:
        kernels = tuple(lower(d) for d in defs)
    finally:
        clear_layer_cache()
    alone = replace(together, kernels=kernels, families=())
    out = {}
    for form, derivation in (("together", together), ("alone", alone)):
        files = render_files(problem.spec.header, derivation, targets=("c",))
        c, h = files[f"{problem.spec.name}.c"], files[f"{problem.spec.name}.h"]
        out[form] = {"c_bytes": len(c.encode()), "object_bytes": object_size(c, h, problem.spec.name)}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    results = {}
    print(f"{'spec':10s} {'C KB together':>14s} {'alone':>8s} {'ratio':>6s}   {'-O2 object KB together':>22s} {'alone':>8s}")
    for name in NAMES:
        r = results[name] = sizes(name)
        t, a = r["together"], r["alone"]
        print(f"{name:10s} {t['c_bytes'] / 1000:14.1f} {a['c_bytes'] / 1000:8.1f} {t['c_bytes'] / a['c_bytes']:6.2f}"
              f"   {t['object_bytes'] / 1000:22.1f} {a['object_bytes'] / 1000:8.1f}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
