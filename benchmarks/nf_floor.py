"""How fast can the spatial body's phi(q) be at all?  nfgen's `nf` against fair CasADi and against
hand-written forms of the same function, in one program: the floor under issue 11's target for
`nf` (nfgen <= 0.8x fair CasADi, a CasADi/nfgen ratio >= 1.25).

The spatial body's phi(q) ((34) of the paper's Section 4.3: the box-torus NF (37) of the
coordinates f of (29)-(33)) is one sine, five fractions (z_i - z*_i)^2 / (1 - z_i^2) and phi-bar / (1 + phi-bar).  The
hand-written forms go further than any generator here does:

- "hand, checked": the fractions summed over one common denominator, so the whole function takes
  one division (nfgen's takes eight: z_0, z_1, five reciprocals of the gaps, the last quotient);
  z_0 = q_0 / d_0 folded in, (z_0 - a)^2 / (1 - z_0^2) = (q_0 - a d_0)^2 / (d_0^2 - q_0^2); the sine
  called first, before anything is live across the call; with the checks nfgen's contract makes
  (the inputs it reads finite, the guards of D, the result finite).  The common denominator is a
  product of five gaps, which underflows near the boundary of D: this form is a floor, not a
  candidate for the generator.
- "hand, unchecked": the same without any check, as CasADi's code has none.
- "casadi, one division": CasADi given that same form (its `cse` option, the same flags), as a
  rewrite nfgen made would be given to the peer (item 1 of the issue).  It is no faster than
  CasADi's own: its code calls the sine where its sort puts it, after the products.
- "floor: sin alone": only the sine the function needs (not phi).
- "floor: the rest": "hand, unchecked" with the sine replaced by its argument (not phi).

    python benchmarks/nf_floor.py [--rounds R] [--reps N] [--flags=-O2] [--json FILE]

Prints ns per call (the median and the best round) and CasADi/x for each (>= 1.25 is the target).
The hand-written forms carry the spec's numbers as constants; they are first checked to agree with
the generated `spatial_nf` (1e-14 relative) on every point, so a changed spec fails loudly here.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import NamedTuple

import numpy as np

from nfgen.bench.c_program import PRELUDE, CASADI, c_array
from nfgen.harness import load_python, sample_domain
from nfgen.runtime import paste

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "specs" / "spatial.yaml"
POINTS = 64

#: The spatial body's numbers in phi(q): the depth factors d_i = slope_i q_2 - offset_i of z_0 and
#: z_1 (f_1 of (33)) and their goals z*_0, -z*_1; the weights of (37) (K/2 on the box, kappa on the
#: torus) and the other goals stand in the forms as written.  One copy for the C and the CasADi form.
NUMBERS = {"slope0": 0.40000000000000024, "offset0": 0.07700857736417649, "goal0": 0.15480287244771676,
           "slope1": 0.29999999999999993, "offset1": 0.07464889007964853, "goal1": 0.13312559237273455}

#: The spatial body's phi(q) by hand, in one division; %-substituted with `NUMBERS`, the form's
#: name, its sine (or nothing: its argument) and its checks (or nothing, `_CHECKS`).
_HAND = r"""
#include <math.h>
#include <stdint.h>

%(helper)s
int %(name)s(const double *q, double *phi)
{
    %(check_inputs)s
    const double s = %(sine)s(0.5*q[5] - 0.2);
    const double q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3], q4 = q[4];
    const double d0 = %(slope0)r*q2 - %(offset0)r;
    const double d1 = %(slope1)r*q2 - %(offset1)r;
    const double z2 = 2.0*q2 - 2.0;
    const double m0 = (d0 - q0)*(d0 + q0), m1 = (d1 - q1)*(d1 + q1);
    const double m2 = (1.0 - z2)*(1.0 + z2), m3 = (1.0 - q3)*(1.0 + q3), m4 = (1.0 - q4)*(1.0 + q4);
    %(check_domain)s
    const double e0 = q0 - %(goal0)r*d0, e1 = q1 + %(goal1)r*d1;
    const double e3 = q3 - 0.2, e4 = q4 + 0.1;
    const double n0 = 0.5*e0*e0, n1 = 0.5*e1*e1, n2 = 0.5*z2*z2, n3 = 0.25*e3*e3, n4 = 0.25*e4*e4;
    /* n0/m0 + ... + n4/m4 = N/M, summed pairwise: a/b + c/d = (a d + c b)/(b d) */
    const double a01 = n0*m1 + n1*m0, b01 = m0*m1;
    const double a34 = n3*m4 + n4*m3, b34 = m3*m4;
    const double a234 = n2*b34 + a34*m2, b234 = m2*b34;
    const double N = a01*b234 + a234*b01, M = b01*b234;
    const double P = N + s*s*M;          /* phi-bar = P/M */
    phi[0] = P/(P + M);
    %(check_result)s
    return 0;
}
"""

_CHECKS = {
    "check_inputs": "if (!hand_finite(q, 2) || !hand_finite(q + 5, 1)) { phi[0] = NAN; return 1; }",
    "check_domain": "if (!(q2 > 0.0 && d0 > 0.0 && d1 > 0.0 && m0 > 0.0 && m1 > 0.0 && m2 > 0.0 && m3 > 0.0 "
                    "&& m4 > 0.0)) { phi[0] = NAN; return 2; }",
    "check_result": "if (!hand_finite(phi, 1)) { phi[0] = NAN; return 3; }",
}


class Form(NamedTuple):
    """A hand-written form: its label, its C function, whether it makes the contract's checks, and
    what it computes ("phi"; "sine": the sine alone; "rest": phi's form with the sine replaced by
    its argument)."""

    label: str
    function: str
    checks: bool
    computes: str

    @property
    def is_phi(self) -> bool:
        return self.computes == "phi"


FORMS = (Form("hand, checked", "hand_checked", True, "phi"),
         Form("hand, unchecked", "hand_unchecked", False, "phi"),
         Form("floor: sin alone", "floor_sine", False, "sine"),
         Form("floor: the rest", "floor_rest", False, "rest"))

#: The bench program's prelude (`bench.c_program`: the headers, CasADi's work arrays, the clock),
#: then the points and the interleaved rounds.
_MAIN = r"""
{prelude}
{declarations}
{points}
static double out[8];
static double times[{count}][{rounds}];

int main(void)
{{
    int r, k, rep, i;
    double t, sum = 0.0;
    for (k = 0; k < {n}; ++k) {{
{check}
    }}
    for (r = 0; r < {rounds}; ++r) {{
        for (i = 0; i < {count}; ++i) {{
            int which = (i + r) % {count};        /* the order rotates each round */
            t = now();
{timed}
            times[which][r] = (now() - t) / ({reps}.0 * {n}) * 1e9;
        }}
    }}
    for (i = 0; i < {count}; ++i) {{
        for (r = 0; r < {rounds}; ++r) printf("%.4f ", times[i][r]);
        printf("\n");
    }}
    fprintf(stderr, "%g\n", sum);
    return 0;
}}
"""


def hand_source(form: Form) -> str:
    """One hand-written form as C: `_HAND` with its checks and its sine filled in."""
    if form.computes == "sine":
        return ("#include <math.h>\nint %s(const double *q, double *phi)\n{\n"
                "    phi[0] = sin(0.5*q[5] - 0.2);\n    return 0;\n}\n" % form.function)
    # the finiteness test the generated C pastes (`runtime/c/finite.c`), under the name used here
    fill = {"name": form.function, "sine": "sin" if form.computes == "phi" else "",
            "helper": paste(["finite"], "hand", {}) if form.checks else "", **NUMBERS}
    fill.update({key: check if form.checks else "" for key, check in _CHECKS.items()})
    return _HAND % fill


def one_division_peer():
    """The one-division form of `_HAND` as a CasADi Function (q, qdot) -> phi, named
    peer_hand_nf, for the same calling convention as the fair peer's."""
    import casadi as ca

    q, qd = ca.SX.sym("q", 6), ca.SX.sym("qd", 6)
    s = ca.sin(0.5 * q[5] - 0.2)
    c = NUMBERS
    d0, d1 = c["slope0"] * q[2] - c["offset0"], c["slope1"] * q[2] - c["offset1"]
    z2 = 2.0 * q[2] - 2.0
    m = [(d0 - q[0]) * (d0 + q[0]), (d1 - q[1]) * (d1 + q[1]), (1.0 - z2) * (1.0 + z2), (1.0 - q[3]) * (1.0 + q[3]),
         (1.0 - q[4]) * (1.0 + q[4])]
    e = [q[0] - c["goal0"] * d0, q[1] + c["goal1"] * d1, z2, q[3] - 0.2, q[4] + 0.1]
    n = [w * x * x for w, x in zip((0.5, 0.5, 0.5, 0.25, 0.25), e)]
    a01, b01 = n[0] * m[1] + n[1] * m[0], m[0] * m[1]
    a34, b34 = n[3] * m[4] + n[4] * m[3], m[3] * m[4]
    a234, b234 = n[2] * b34 + a34 * m[2], m[2] * b34
    N, M = a01 * b234 + a234 * b01, b01 * b234
    P = N + s * s * M
    return ca.Function("peer_hand_nf", [q, qd], [P / (P + M)], {"cse": True})


def _calls(kinds) -> list[tuple[str, str, bool]]:
    """(label, C call on row k writing out, whether it computes phi) of every implementation timed."""
    casadi = "{ arg[0] = Q[k]; arg[1] = QD[k]; res[0] = out; %s_nf(arg, res, iw, w, 0); }"
    calls = [("nfgen", "spatial_nf(Q[k], out);", True)]
    calls += [(f"casadi ({kind})", casadi % CASADI[kind][1], True) for kind in kinds]
    calls += [("casadi, one division", casadi % "peer_hand", True)]
    return calls + [(f.label, f"{f.function}(Q[k], out);", f.is_phi) for f in FORMS]


def run(rounds: int, reps: int, flags: list[str], build: Path) -> dict:
    import casadi as ca

    from nfgen.peers.casadi_peer import fair_peer, formulations
    from nfgen.pipeline import build_problem
    from nfgen.spec import load_spec

    problem = build_problem(load_spec(SPEC))
    cg = ca.CodeGenerator("peer.c", {"with_header": True})
    kinds = formulations(problem.model)
    for kind in kinds:
        for f in fair_peer(problem, kind, CASADI[kind][1]):
            cg.add(f)
    cg.add(one_division_peer())
    cg.generate(str(build) + "/")
    for form in FORMS:
        (build / f"{form.function}.c").write_text(hand_source(form))
    directory = ROOT / "generated" / "spatial"
    py = load_python(directory / "spatial.py", "spatial_floor")
    rng = np.random.default_rng(1)
    q = sample_domain(py, POINTS, rng, 0.15)
    qd = np.zeros_like(q)
    calls = _calls(kinds)
    # every implementation's phi on every point, printed for the agreement check
    check = ("\n".join(f"        {call} printf(\"%.17g \", out[0]);" for _, call, _ in calls)
             + "\n        printf(\"\\n\");")
    timed = "\n".join(f"            if (which == {i}) for (rep = 0; rep < {reps}; ++rep) for (k = 0; k < {POINTS}; ++k)"
                      f" {{ {call} sum += out[0]; }}" for i, (_, call, _) in enumerate(calls))
    declarations = "\n".join(f"int {f.function}(const double *q, double *phi);" for f in FORMS)
    source = _MAIN.format(prelude=PRELUDE.format(name="spatial"), declarations=declarations,
                          points=c_array("Q", q) + c_array("QD", qd), count=len(calls),
                          rounds=rounds, n=POINTS, reps=reps, check=check, timed=timed)
    (build / "main.c").write_text(source)
    exe = build / "floor"
    sources = [build / "main.c", directory / "spatial.c", build / "peer.c"] + [build / f"{f.function}.c" for f in FORMS]
    subprocess.run(["gcc", "-std=gnu99", *flags, "-I", str(directory), "-I", str(build), "-o", str(exe),
                    *map(str, sources), "-lm"], check=True)
    lines = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
    values = np.array([[float(v) for v in line.split()] for line in lines[:POINTS]])
    times = np.array([[float(v) for v in line.split()] for line in lines[POINTS:]])
    nfgen = values[:, 0]
    rows = []
    for i, (label, _, is_phi) in enumerate(calls):
        row = {"impl": label, "ns_per_call": float(np.median(times[i])), "ns_min": float(times[i].min()),
               "is_phi": is_phi}
        if is_phi:
            row["max_rel_difference"] = float(np.max(np.abs(values[:, i] - nfgen) / np.abs(nfgen)))
        rows.append(row)
    casadi = min(r["ns_per_call"] for r in rows if r["impl"].startswith("casadi ("))
    for r in rows:
        r["casadi_over"] = casadi / r["ns_per_call"]
    return {"spec": "spatial", "function": "nf", "flags": " ".join(flags), "rounds": rounds, "results": rows}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=31)
    parser.add_argument("--reps", type=int, default=300, help="passes over the points per timed block")
    parser.add_argument("--flags", default="-O2", help="compiler flags, one string (default -O2)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="nfgen-floor-") as tmp:
        report = run(args.rounds, args.reps, args.flags.split(), Path(tmp))
    rows = report["results"]
    bad = [r["impl"] for r in rows if r["is_phi"] and not r["max_rel_difference"] <= 1e-14]
    print(f"spatial nf, gcc {report['flags']}, {args.rounds} interleaved rounds; CasADi/x against the faster "
          f"CasADi formulation (target for nfgen: >= 1.25)")
    print(f"{'implementation':21s} {'median ns':>10s} {'best ns':>9s} {'CasADi/x':>9s}  agrees with nfgen")
    for r in rows:
        agreement = f"{r['max_rel_difference']:.1e}" if r["is_phi"] else "(not phi)"
        print(f"{r['impl']:21s} {r['ns_per_call']:10.2f} {r['ns_min']:9.2f} {r['casadi_over']:9.2f}  {agreement}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2) + "\n")
    if bad:
        print(f"these do not agree with the generated spatial_nf to 1e-14: {', '.join(bad)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
