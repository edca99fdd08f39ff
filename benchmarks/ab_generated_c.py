"""The committed generated C against an earlier version of it, for speed, function by function.

`nfgen bench` measures nfgen against its peers; between two versions of nfgen's own code its
ratios move with the peer (CasADi is built from the same named intermediates, so a rewrite there
speeds both) and with the machine (the same ratio swung 0.95-1.23 across runs on the shared
2-core machine).  This script answers the narrower question "is the new generated C faster than
the old?": both versions of each spec's C compiled into one program with the same flags (the old
one's names prefixed ``old_``), the same points of D (drawn by the new Python module around the
goal), each function of q (and q-dot) timed old and new in alternating order for many rounds,
and the best round of each reported (the noise of a shared machine only ever adds time).

    python benchmarks/ab_generated_c.py [--against REV] [--spec NAME ...] [--rounds R] [--json FILE]

Prints ns per call (best round) old and new and their ratio (above 1: the new code is faster).
The two versions are first checked to agree (1e-12 relative) on every point; timing a function
whose results changed would compare different work.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from nfgen.bench.c_program import c_array
from nfgen.harness import agree, load_python, manifest_of, sample_domain

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("buehler", "planar", "puma560", "spatial")
#: Inputs a timed function may take: q, or q and q-dot.
TIMED_INPUTS = (["q"], ["q", "qdot"])
POINTS = 256

_MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{name}.h"
#include "old_{name}.h"

static double now(void)
{{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}}

{points}
static double out[{size}];
static double best[{count}];

int main(void)
{{
    int r, k, rep, i;
    double t, dt, sum = 0.0;
    for (i = 0; i < {count}; ++i) best[i] = 1e300;
    for (k = 0; k < {n}; ++k) {{
{check}
    }}
    for (r = 0; r < {rounds}; ++r) {{
{timed}
    }}
    for (i = 0; i < {count}; ++i) printf("%.3f\n", best[i]);
    fprintf(stderr, "%g\n", sum);
    return 0;
}}
"""


def _renamed(text: str, name: str) -> str:
    """The old version's C with its names prefixed, so both link into one program."""
    text = re.sub(rf"\b{name}_", f"old_{name}_", text)
    text = re.sub(rf"\b{name.upper()}_", f"OLD_{name.upper()}_", text)
    return text.replace(f'#include "{name}.h"', f'#include "old_{name}.h"')


def _timed_functions(old: dict, new: dict) -> list[dict]:
    """The public functions both manifests share, of q or of (q, q-dot), with one output."""
    before = {f["name"]: f for f in old["functions"]}
    out = []
    for f in new["functions"]:
        inputs = [a[0] for a in f["inputs"]]
        if f["name"] in before and inputs in TIMED_INPUTS and len(f["outputs"]) == 1 \
                and before[f["name"]]["inputs"] == f["inputs"] and f["outputs"] != [["inside", []]]:
            out.append(f)
    return out


def _call(prefix: str, f: dict) -> str:
    args = "Q[k], QD[k], out" if len(f["inputs"]) == 2 else "Q[k], out"
    return f"{prefix}_{f['name']}({args})"


def _body(text: str, symbol: str) -> str:
    """The text of C function ``symbol`` (its definition to the closing brace at column 0)."""
    match = re.search(rf"^(?:static )?(?:inline )?\w+ {symbol}\(.*?^}}", text, re.S | re.M)
    return match.group(0) if match else ""


def _code(text: str, prefix: str, fn: str) -> str:
    """The text of ``prefix_fn`` and of every function of the file it calls, transitively (a
    composite is the same code only if the kernels under it are), with the prefix taken out."""
    seen, todo, out = set(), [fn], []
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        body = _body(text, f"{prefix}_{name}")
        out.append(body)
        todo += re.findall(rf"\b{prefix}_(\w+)\(", body)
    return "\n".join(sorted(out)).replace(f"{prefix}_", "").replace(f"{prefix.upper()}_", "")


def compare(name: str, rev: str, rounds: int, reps: int, build: Path, compiler: str, flags: list[str]) -> list[dict]:
    directory = ROOT / "generated" / name
    new_manifest = manifest_of(directory)
    shown = {ext: subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:generated/{name}/{name}.{ext}"],
                                 capture_output=True, text=True, check=True).stdout for ext in ("c", "h", "json")}
    old_manifest = json.loads(shown["json"])
    old_c = _renamed(shown["c"], name)
    new_c = (directory / f"{name}.c").read_text()
    (build / f"old_{name}.c").write_text(old_c)
    (build / f"old_{name}.h").write_text(_renamed(shown["h"], name))
    functions = _timed_functions(old_manifest, new_manifest)
    py = load_python(directory / f"{name}.py", f"{name}_ab")
    rng = np.random.default_rng(11)
    goal = np.asarray(py.Q_GOAL, dtype=float)
    q = sample_domain(py, POINTS, rng, 0.1 * np.maximum(1.0, np.abs(goal)))
    qd = rng.normal(size=q.shape)
    size = max(int(np.prod(f["outputs"][0][1])) for f in functions)
    check, timed = [], []
    for i, f in enumerate(functions):
        n_out = int(np.prod(f["outputs"][0][1]))
        # the new and old results, printed for the agreement check
        check.append(f"        {_call(name, f)}; for (i = 0; i < {n_out}; ++i) printf(\"%.17g \", out[i]);"
                     f" printf(\"\\n\");\n        {_call('old_' + name, f)}; for (i = 0; i < {n_out}; ++i) "
                     f"printf(\"%.17g \", out[i]); printf(\"\\n\");")
        # best[2i] the old version's time, best[2i + 1] the new one's; which goes first alternates
        block = {slot: (f"t = now(); for (rep = 0; rep < {reps}; ++rep) for (k = 0; k < {POINTS}; ++k) "
                        f"{{ {_call(prefix, f)}; sum += out[0]; }} dt = (now() - t) / ({reps}.0 * {POINTS}) * 1e9; "
                        f"if (dt < best[{slot}]) best[{slot}] = dt;")
                 for slot, prefix in ((2 * i, f"old_{name}"), (2 * i + 1, name))}
        timed.append(f"        if (r % 2 == 0) {{ {block[2 * i]} {block[2 * i + 1]} }}\n"
                     f"        else {{ {block[2 * i + 1]} {block[2 * i]} }}")
    source = _MAIN.format(name=name, points=c_array("Q", q) + c_array("QD", qd), size=size, count=2 * len(functions),
                          n=POINTS, check="\n".join(check), rounds=rounds, timed="\n".join(timed))
    (build / "main.c").write_text(source)
    exe = build / f"ab_{name}"
    cmd = [compiler, "-std=c99", *flags, "-I", str(directory), "-I", str(build), "-o", str(exe), str(build / "main.c"),
           str(directory / f"{name}.c"), str(build / f"old_{name}.c"), "-lm"]
    subprocess.run(cmd, check=True)
    result = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
    lines = result.stdout.splitlines()
    values, times = lines[:2 * len(functions) * POINTS], [float(v) for v in lines[2 * len(functions) * POINTS:]]
    rows = []
    for i, f in enumerate(functions):
        new_v = np.array([[float(v) for v in values[2 * (k * len(functions) + i)].split()] for k in range(POINTS)])
        old_v = np.array([[float(v) for v in values[2 * (k * len(functions) + i) + 1].split()] for k in range(POINTS)])
        rows.append({"spec": name, "function": f["name"], "old_ns": times[2 * i], "new_ns": times[2 * i + 1],
                     "ratio": times[2 * i] / times[2 * i + 1], "agree": bool(agree(old_v, new_v, 1e-12)),
                     "same_code": _code(old_c, f"old_{name}", f["name"]) == _code(new_c, name, f["name"])})
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="HEAD~1", help="the earlier revision (default HEAD~1)")
    parser.add_argument("--spec", action="append", choices=NAMES, help="a spec to compare (default: all)")
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--reps", type=int, default=200, help="passes over the 256 points per timed block")
    parser.add_argument("--compiler", default="gcc")
    parser.add_argument("--flags", default="-O2", help="compiler flags, one string (default -O2)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.spec or NAMES:
            build = Path(tmp) / name
            build.mkdir()
            rows += compare(name, args.against, args.rounds, args.reps, build, args.compiler, args.flags.split())
    print(f"generated C at {args.against} (old) against the working tree (new), best of {args.rounds} rounds, "
          f"{args.compiler} {args.flags}")
    print("(a row marked 'same code' times one function body twice: its ratio is the noise and the code layout)")
    print(f"{'spec':10s} {'function':22s} {'old ns':>9s} {'new ns':>9s} {'old/new':>8s}  agree")
    for r in rows:
        print(f"{r['spec']:10s} {r['function']:22s} {r['old_ns']:9.1f} {r['new_ns']:9.1f} {r['ratio']:8.3f}  "
              f"{'yes' if r['agree'] else 'NO: different results'}{'  (same code)' if r['same_code'] else ''}")
    if args.json:
        args.json.write_text(json.dumps({"against": args.against, "rounds": args.rounds, "compiler": args.compiler,
                                         "flags": args.flags, "results": rows}, indent=2) + "\n")
    return 0 if all(r["agree"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
