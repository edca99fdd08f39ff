"""The C side of a spec's bench as one program: nfgen's generated C, CasADi's generated C and the
hand-written gradient compiled together with the same flags; agreement checked first, then
interleaved rounds of a block of calls per implementation (the order rotating each round); c^-1
timed per image (the best of the rounds for each image), so its median and worst image show."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

PRELUDE = r"""
#include <stdio.h>
#include <time.h>
#include <math.h>
#include "{name}.h"
#include "peer.h"

static double w[200000];
static casadi_int iw[2000];
static const double *arg[256];
static double *res[256];
static double now(void)
{{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}}
"""

#: CasADi's C implementations: (impl, prefix of its Functions), one per formulation of `fair_peer`
CASADI = {"chart": ("casadi-c", "peer"), "angle": ("casadi-c-angle", "peer_angle")}


def _entries(name: str, nq: int, nz: int, hand: bool, pose: bool, formulations=("chart",)):
    """(function, impl, C call on input row k writing out, output size, input array) of each
    implementation timed."""
    # CasADi's functions use arg and res past their inputs and outputs as scratch (sz_arg, sz_res)
    casadi = "{{ arg[0] = Q[k]; arg[1] = QD[k]; res[0] = out; %s_%s(arg, res, iw, w, 0); }}"
    out = []
    for fn, size in (("nf", 1), ("nf_gradient", nq), ("control", nq)):
        call = f"{name}_{fn}(Q[k], QD[k], out);" if fn == "control" else f"{name}_{fn}(Q[k], out);"
        out.append((fn, "nfgen-c", call, size, "Q"))
        for formulation in formulations:
            impl, prefix = CASADI[formulation]
            out.append((fn, impl, casadi % (prefix, fn), size, "Q"))
    if hand:
        out.append(("model_nf_gradient", "nfgen-c", f"{name}_model_nf_gradient(Z[k], out);", nz, "Z"))
        out.append(("model_nf_gradient", "hand-c", "hand_model_nf_gradient(Z[k], out);", nz, "Z"))
    if pose:
        out.append(("pose_from_image", "nfgen-c", f"{name}_pose_from_image(Y[k], out);", 16, "Y"))
    return out


def c_array(name: str, rows: np.ndarray) -> str:
    """A static const double array of the rows, each number by repr (which reads back exactly)."""
    body = ",\n".join("{" + ", ".join(repr(float(v)) for v in r) + "}" for r in rows)
    return f"static const double {name}[{len(rows)}][{rows.shape[1]}] = {{\n{body}\n}};\n"


def c_program(name, nq, nz, q, qd, z, images, hand, options, formulations=("chart",)) -> str:
    pose = images is not None
    entries = _entries(name, nq, nz, hand is not None, pose, formulations)
    parts = [PRELUDE.format(name=name), c_array("Q", q), c_array("QD", qd), c_array("Z", z)]
    if pose:
        parts.append(c_array("Y", images))
    if hand:
        parts.append(hand)
    rows = {"Q": len(q), "Z": len(z), "Y": len(images) if pose else 1}
    for i, (_, _, call, _, _) in enumerate(entries):
        parts.append(f"static double e{i}(long k, double *out)\n{{\n    {call}\n    return out[0];\n}}\n")
    groups = defaultdict(list)
    for i, (fn, impl, _, size, src) in enumerate(entries):
        groups[fn].append((i, impl, size, src))
    main = ["int main(void)", "{", "    static double a[64], b[64];", "    double sink = 0.0;", "    long k;",
            "    int r, i, j;", "    casadi_int sa, sr, si, sw;", "    (void)i; (void)j;"]
    for formulation in formulations:                # the scratch CasADi asks for fits what it gets
        for fn in ("nf", "nf_gradient", "control"):
            main += [f"    {CASADI[formulation][1]}_{fn}_work(&sa, &sr, &si, &sw);",
                     "    if (sa > 256 || sr > 256 || si > 2000 || sw > 200000) { fprintf(stderr, \"CasADi work too large\\n\"); return 3; }"]
    for fn, members in groups.items():
        first = members[0]
        n = rows[first[3]]
        for i, impl, size, _ in members[1:]:       # agreement with nfgen's, relative to its largest entry
            main += [f"    {{ double worst = 0.0; for (k = 0; k < {n}; ++k) {{ double scale = 0.0; e{first[0]}(k, a); e{i}(k, b);",
                     f"        for (j = 0; j < {size}; ++j) scale = fabs(a[j]) > scale ? fabs(a[j]) : scale;",
                     f"        for (j = 0; j < {size}; ++j) {{ double d = fabs(a[j] - b[j]) / (scale > 0.0 ? scale : 1.0);"
                     " worst = d > worst ? d : worst; } }",
                     f'      printf("agree {fn} {impl} %.3e\\n", worst); }}']
        if fn == "pose_from_image":
            i = first[0]
            main += [f"    for (k = 0; k < {n}; ++k) {{ double best = 1e30; for (r = 0; r < {options.rounds}; ++r) {{",
                     f"        double t0 = now(), t; for (j = 0; j < 10; ++j) sink += e{i}(k, a); t = (now() - t0) / 10;",
                     "        best = t < best ? t : best; }",
                     f'      printf("time {fn} nfgen-c %.6e\\n", best * 1e9); }}']
            continue
        m = len(members)
        main += [f"    for (r = 0; r < {options.rounds}; ++r) {{", f"        for (i = 0; i < {m}; ++i) {{",
                 f"            int which = (i + r) % {m};", "            double t0 = now();"]
        for idx, (i, impl, _, _) in enumerate(members):
            main += [f"            if (which == {idx}) {{ for (k = 0; k < {options.calls}; ++k) sink += e{i}(k % {n}, a);",
                     f'                printf("time {fn} {impl} %.6e\\n", (now() - t0) / {options.calls} * 1e9); }}']
        main += ["        }", "    }"]
    main += ['    fprintf(stderr, "%g\\n", sink);', "    return 0;", "}", ""]
    return "\n".join(parts + main)


def parse_c_output(lines):
    """({(function, impl): [ns...]}, {(function, impl): max relative difference from nfgen})."""
    times, agree = defaultdict(list), {}
    for line in lines:
        p = line.split()
        if p and p[0] == "time":
            times[(p[1], p[2])].append(float(p[3]))
        elif p and p[0] == "agree":
            agree[(p[1], p[2])] = float(p[3])
    return dict(times), agree
