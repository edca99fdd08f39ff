"""nfgen's generated C against CasADi's generated C, each in its best form, for nf, nf_gradient
and control.

For each spec the NF phi(q) is rebuilt in CasADi from the same named intermediates (node by node,
nfgen.peers.casadi_peer, with the square-root rewrite nfgen's printers make: x^(-1/2) is
1/sqrt(x), never pow), CasADi differentiates it by reverse-mode AD, and its Functions are built
with CasADi's own `cse` option.  Both C files are compiled with the same compiler and flags into
one program that first checks they agree at points of D (sampled from the generated Python) and
then times them in interleaved rounds (nfgen first in even rounds, CasADi first in odd ones),
each round a block of calls per side.  Reported per function: ns per call, min / median / max
over the rounds, and the ratio of the medians, CasADi / nfgen.

    python benchmarks/c_vs_casadi.py [SPEC ...] [--calls N] [--rounds R] [--flags "-O2"] [--json FILE]

Timings depend on the machine; only the ratios within one run mean anything.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from nfgen.harness import load_python, manifest_of, sample_domain
from nfgen.peers.casadi_peer import casadi_function
from nfgen.pipeline import build_problem
from nfgen.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
FUNCTIONS = ("nf", "nf_gradient", "control")

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <math.h>
#include "{name}.h"
#include "peer.h"

static const double points[{n}][{nq}] = {{ {points} }};
static const double rates[{n}][{nq}] = {{ {rates} }};
static double w[100000];
static casadi_int iw[1000];

static double now(void)
{{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}}

/* one call of function f (0 nf, 1 nf_gradient, 2 control) by nfgen (impl 0) or CasADi (impl 1) */
static double call(int f, int impl, long k, double *out)
{{
    const double *arg[4];
    double *res[4];
    const double *q = points[k % {n}], *qd = rates[k % {n}];
    if (impl == 0) {{
        if (f == 0) {name}_nf(q, out);
        else if (f == 1) {name}_nf_gradient(q, out);
        else {name}_control(q, qd, out);
        return out[0];
    }}
    arg[0] = q; arg[1] = qd; res[0] = out;
    if (f == 0) peer_nf(arg, res, iw, w, 0);
    else if (f == 1) peer_nf_gradient(arg, res, iw, w, 0);
    else peer_control(arg, res, iw, w, 0);
    return out[0];
}}

int main(void)
{{
    double a[{nq}], b[{nq}], sink = 0.0;
    int f, r, impl, i;
    long k;
    for (f = 0; f < 3; ++f) {{
        double worst = 0.0;
        int size = f == 0 ? 1 : {nq};
        for (k = 0; k < {n}; ++k) {{
            double scale = 0.0;
            call(f, 0, k, a);
            call(f, 1, k, b);
            for (i = 0; i < size; ++i) scale = fabs(a[i]) > scale ? fabs(a[i]) : scale;
            for (i = 0; i < size; ++i) {{
                double d = fabs(a[i] - b[i]) / (scale > 0.0 ? scale : 1.0);
                worst = d > worst ? d : worst;
            }}
        }}
        printf("agree %d %.3e\n", f, worst);
        for (r = 0; r < {rounds}; ++r) {{
            for (impl = 0; impl < 2; ++impl) {{
                int side = (r % 2 == 0) ? impl : 1 - impl;
                double t0 = now();
                for (k = 0; k < {calls}; ++k) sink += call(f, side, k, a);
                printf("time %d %d %.6e\n", f, side, (now() - t0) / {calls} * 1e9);
            }}
        }}
    }}
    fprintf(stderr, "%g\n", sink);
    return 0;
}}
"""


def peers(problem, spec):
    g, model = problem.geometry, problem.model
    if model.spatial is not None:
        bindings = tuple(b for layer in model.spatial.from_q for b in layer) + model.model_bindings
    else:
        bindings = g.q_bindings + model.image_bindings + tuple(zip(model.z, model.image_to_model)) + model.model_bindings
    phi_bar = casadi_function("phi_bar", [("q", g.q)], [model.phi_bar if model.phi_bar is not None else model.nf],
                              bindings=bindings + ((model.limits.bindings if model.limits else ())))
    q, qd = ca.SX.sym("q", g.nq), ca.SX.sym("qd", g.nq)
    if model.phi_bar is not None:
        total = phi_bar(q) + (_beta(model, g, q) if model.limits is not None else 0)
        phi = total / (1 + total)
    else:
        phi = phi_bar(q)
    grad = ca.gradient(phi, q)
    kd = ca.DM(np.array(spec.controller.Kd, dtype=float))
    opts = {"cse": True}
    return [ca.Function("peer_nf", [q, qd], [phi], opts), ca.Function("peer_nf_gradient", [q, qd], [grad], opts),
            ca.Function("peer_control", [q, qd], [-grad - ca.mtimes(kd, qd)], opts)]


def _beta(model, g, q):
    from nfgen.peers.casadi_peer import to_casadi

    env = {s: q[i] for i, s in enumerate(g.q)}
    for b, definition in model.limits.bindings:
        env[b] = to_casadi(definition, env)
    return to_casadi(model.limits.beta, env)


def bench(spec_path: Path, calls: int, rounds: int, flags: list[str], rng: np.random.Generator) -> list[dict]:
    problem = build_problem(load_spec(spec_path))
    name = problem.spec.name
    directory = ROOT / "generated" / name
    py = load_python(directory / f"{name}.py", f"{name}_bench")
    points = sample_domain(py, 64, rng, 0.15 if problem.model.spatial is not None else 0.1)
    rates = rng.normal(size=points.shape)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cg = ca.CodeGenerator("peer.c", {"with_header": True})
        for f in peers(problem, problem.spec):
            cg.add(f)
        cg.generate(str(tmp) + "/")
        fmt = lambda rows: ", ".join("{" + ", ".join(repr(float(v)) for v in p) + "}" for p in rows)  # noqa: E731
        (tmp / "main.c").write_text(HARNESS.format(name=name, n=len(points), nq=problem.geometry.nq, calls=calls,
                                                   rounds=rounds, points=fmt(points), rates=fmt(rates)))
        exe = tmp / "bench"
        cmd = ["gcc", *flags, "-std=gnu99", f"-I{directory}", f"-I{tmp}", str(tmp / "main.c"),
               str(directory / f"{name}.c"), str(tmp / "peer.c"), "-o", str(exe), "-lm"]
        subprocess.run(cmd, check=True, capture_output=True)
        lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines()
    agree = {int(p[1]): float(p[2]) for p in (line.split() for line in lines) if p[0] == "agree"}
    times: dict = {}
    for p in (line.split() for line in lines):
        if p[0] == "time":
            times.setdefault((int(p[1]), int(p[2])), []).append(float(p[3]))
    ops = {f["name"]: f["ops"] for f in manifest_of(directory)["functions"]}
    rows = []
    for i, fn in enumerate(FUNCTIONS):
        ours, peer = np.array(times[(i, 0)]), np.array(times[(i, 1)])
        rows.append({"spec": name, "function": fn, "ops": ops[fn], "flags": " ".join(flags),
                     "nfgen_ns": {"min": ours.min(), "median": float(np.median(ours)), "max": ours.max()},
                     "casadi_ns": {"min": peer.min(), "median": float(np.median(peer)), "max": peer.max()},
                     "ratio_casadi_over_nfgen": float(np.median(peer) / np.median(ours)),
                     "max_rel_difference": agree[i]})
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="*", type=Path, default=sorted((ROOT / "specs").glob("*.yaml")))
    parser.add_argument("--calls", type=int, default=20000, help="calls per side and round")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--flags", default="-O2", help="compiler flags for both sides")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    rows = []
    for i, spec in enumerate(args.specs, 1):
        print(f"[{i}/{len(args.specs)}] {spec.name} ...", file=sys.stderr, flush=True)
        rows += bench(spec, args.calls, args.rounds, shlex.split(args.flags), rng)
    print(f"{'spec':10} {'function':12} {'ops':>6} {'nfgen ns (min/med/max)':>24} {'casadi ns (min/med/max)':>25} "
          f"{'casadi/nfgen':>13} {'max rel diff':>13}")
    for r in rows:
        a, b = r["nfgen_ns"], r["casadi_ns"]
        print(f"{r['spec']:10} {r['function']:12} {r['ops']:6d} {a['min']:7.1f}/{a['median']:7.1f}/{a['max']:7.1f} "
              f"{b['min']:8.1f}/{b['median']:7.1f}/{b['max']:7.1f} {r['ratio_casadi_over_nfgen']:13.2f} "
              f"{r['max_rel_difference']:13.1e}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
