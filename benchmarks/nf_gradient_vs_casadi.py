"""nfgen's generated C `nf_gradient` against CasADi's generated C for the same gradient.

For each spec: the NF phi(q) is rebuilt in CasADi from the same named intermediates (node by
node, nfgen.peers.casadi_peer), CasADi differentiates it by reverse-mode AD and generates C;
both C files are compiled with the same compiler and flags into one program that evaluates
both at the same points of D (sampled from the generated Python), checks that they agree,
and times them in the same run.  Reported: ns per call and the ratio CasADi / nfgen.

    python benchmarks/nf_gradient_vs_casadi.py [SPEC ...] [--calls N] [--json FILE]

Timings depend on the machine; only the ratio within one run means anything.
"""

from __future__ import annotations

import argparse
import json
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

HARNESS = r"""
#include <stdio.h>
#include <time.h>
#include <math.h>
#include "{name}.h"
#include "peer.h"

static const double points[{n}][{nq}] = {{ {points} }};

static double now(void)
{{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}}

int main(void)
{{
    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    static double w[100000];
    static casadi_int iw[1000];
    const double *arg[16];
    double *res[16];
    double g1[{nq}], g2[{nq}], worst = 0.0, sink = 0.0, t0, t_nfgen, t_peer;
    long k;
    int i;
    peer_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
    if (sz_w > 100000 || sz_iw > 1000 || sz_arg > 16 || sz_res > 16) return 3;
    for (k = 0; k < {n}; ++k) {{
        double scale = 0.0;
        if ({name}_nf_gradient(points[k], g1) != 0) return 4;
        arg[0] = points[k]; res[0] = g2;
        peer(arg, res, iw, w, 0);
        for (i = 0; i < {nq}; ++i) scale = fabs(g1[i]) > scale ? fabs(g1[i]) : scale;
        for (i = 0; i < {nq}; ++i) {{
            double d = fabs(g1[i] - g2[i]) / (scale > 0.0 ? scale : 1.0);
            worst = d > worst ? d : worst;
        }}
    }}
    t0 = now();
    for (k = 0; k < {calls}; ++k) {{
        {name}_nf_gradient(points[k % {n}], g1);
        sink += g1[0];
    }}
    t_nfgen = now() - t0;
    t0 = now();
    for (k = 0; k < {calls}; ++k) {{
        arg[0] = points[k % {n}]; res[0] = g2;
        peer(arg, res, iw, w, 0);
        sink += g2[0];
    }}
    t_peer = now() - t0;
    printf("%.6e %.6e %.3e %g\n", t_nfgen / {calls} * 1e9, t_peer / {calls} * 1e9, worst, sink);
    return 0;
}}
"""


def bench(spec_path: Path, calls: int, rng: np.random.Generator) -> dict:
    problem = build_problem(load_spec(spec_path))
    name = problem.spec.name
    directory = ROOT / "generated" / name
    py = load_python(directory / f"{name}.py", f"{name}_bench")
    g, model = problem.geometry, problem.model
    if model.spatial is not None:
        bindings = tuple(b for layer in model.spatial.from_q for b in layer) + model.model_bindings
    else:
        bindings = g.q_bindings + model.image_bindings + tuple(zip(model.z, model.image_to_model)) + model.model_bindings
    phi = casadi_function("phi", [("q", g.q)], [model.nf], bindings=bindings)
    q = ca.SX.sym("q", g.nq)
    peer = ca.Function("peer", [q], [ca.gradient(phi(q), q)])
    points = sample_domain(py, 64, rng, 0.15 if model.spatial is not None else 0.1)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cg = ca.CodeGenerator("peer.c", {"with_header": True})
        cg.add(peer)
        cg.generate(str(tmp) + "/")
        (tmp / "main.c").write_text(HARNESS.format(
            name=name, n=len(points), nq=g.nq, calls=calls,
            points=", ".join("{" + ", ".join(repr(float(v)) for v in p) + "}" for p in points)))
        exe = tmp / "bench"
        cmd = ["gcc", "-O2", "-std=gnu99", f"-I{directory}", f"-I{tmp}", str(tmp / "main.c"),
               str(directory / f"{name}.c"), str(tmp / "peer.c"), "-o", str(exe), "-lm"]
        subprocess.run(cmd, check=True, capture_output=True)
        out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split()
    ns_nfgen, ns_peer, worst = float(out[0]), float(out[1]), float(out[2])
    ops = next(f["ops"] for f in manifest_of(directory)["functions"] if f["name"] == "nf_gradient")
    return {"spec": name, "nq": g.nq, "nfgen_ops": ops, "ns_nfgen": ns_nfgen, "ns_casadi": ns_peer,
            "ratio_casadi_over_nfgen": ns_peer / ns_nfgen, "max_rel_difference": worst}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="*", type=Path, default=sorted((ROOT / "specs").glob("*.yaml")))
    parser.add_argument("--calls", type=int, default=200000)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    rows = []
    for i, spec in enumerate(args.specs, 1):
        print(f"[{i}/{len(args.specs)}] {spec.name} ...", file=sys.stderr, flush=True)
        rows.append(bench(spec, args.calls, rng))
    print(f"{'spec':10} {'nq':>3} {'ops':>6} {'nfgen ns':>10} {'casadi ns':>10} {'casadi/nfgen':>13} {'max rel diff':>13}")
    for r in rows:
        print(f"{r['spec']:10} {r['nq']:3d} {r['nfgen_ops']:6d} {r['ns_nfgen']:10.1f} {r['ns_casadi']:10.1f} "
              f"{r['ratio_casadi_over_nfgen']:13.2f} {r['max_rel_difference']:13.1e}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
