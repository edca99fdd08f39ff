"""docs/performance.md, written from the measured results in benchmarks/results/ (and nothing
else): the current numbers only, with how each was measured.  The history of earlier rounds is in
CHANGELOG.md; what each benchmark script does is in benchmarks/README.md.

    python benchmarks/performance_doc.py            # rewrites docs/performance.md
    python benchmarks/performance_doc.py --check    # exit 1 if docs/performance.md is out of date

tests/test_docs.py runs the check, so the page cannot drift from the results it quotes.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import report  # noqa: E402  (benchmarks/report.py: the bench tables)

RESULTS = HERE / "results"
PAGE = HERE.parent / "docs" / "performance.md"


def _load(name: str):
    return json.loads((RESULTS / name).read_text())


def _bench() -> list[str]:
    bench = _load("bench.json")
    m = bench["machine"]
    return [
        "## Per call: the generated C against its peers (`nfgen bench`)",
        "",
        "Each peer in its best form, in one run of one program: CasADi's C (the NF rebuilt from the same "
        "intermediates with nfgen's rewrites, reverse-mode AD, its `cse`, the same compiler and flags), a "
        "hand-written box-torus gradient (`nfgen/peers/hand_box_torus.py`), OpenCV's `solvePnP(SOLVEPNP_IPPE)` "
        "on the same 1,000 noisy images of D. Interleaved rounds, the order rotating each round; the median "
        "ratio, a ratio above 1 meaning nfgen is faster.",
        "",
        f"Machine: {m['cpu']} ({m['cores']} cores), {m['compiler']}, `{m['flags']}`; Python {m['versions']['python']}, "
        f"numpy {m['versions']['numpy']}, CasADi {m['versions']['casadi']}, OpenCV {m['versions']['cv2']}.",
        "",
        report.summary(bench),
        "",
        "<details><summary>Every comparison of the run (times in ns)</summary>",
        "",
        report.markdown(bench),
        "",
        "</details>",
    ]


def _nf_floor() -> list[str]:
    floor = _load("nf_floor.json")
    rows = ["## How fast `nf` can be (`benchmarks/nf_floor.py`)", "",
            f"The {floor['spec']} body's `{floor['function']}` against hand-written forms in one program "
            f"(gcc `{floor['flags']}`, {floor['rounds']} interleaved rounds): checked code cannot beat the "
            "unchecked peer, so the per-call goal for `nf` is parity within the checks' cost.", "",
            "| implementation | ns per call (min) | CasADi / it |", "|---|---|---|"]
    for r in floor["results"]:
        rows.append(f"| {r['impl']} | {r['ns_per_call']:.1f} ({r['ns_min']:.1f}) | {r['casadi_over']:.2f} |")
    return rows


def _batch() -> list[str]:
    rows = _load("batch_vs_scalar.json")
    specs = list(dict.fromkeys(r["spec"] for r in rows))
    out = ["## The python-batch target against the scalar module (`benchmarks/batch_vs_scalar.py`)", "",
           f"Per point, at N = {rows[0]['points']:,} points of D, the scalar module called in a loop against one "
           "batched call (interleaved rounds, best of 5).", "",
           "| spec | functions | slowest ratio (function) | median ratio | fastest ratio (function) |",
           "|---|---|---|---|---|"]
    for s in specs:
        mine = sorted((r for r in rows if r["spec"] == s), key=lambda r: r["ratio"])
        median = mine[len(mine) // 2]["ratio"]
        out.append(f"| {s} | {len(mine)} | {mine[0]['ratio']:.1f}× ({mine[0]['function']}) | {median:.0f}× | "
                   f"{mine[-1]['ratio']:.0f}× ({mine[-1]['function']}) |")
    return out


def _codegen() -> list[str]:
    rows = _load("codegen_scaling.json")
    out = ["## Generation time and size against the model space's dimension (`benchmarks/codegen_scaling.py`)", "",
           "A joint-limited box-torus spec of n box and m torus coordinates, generated to C and Python.", "",
           "| n (box) × m (torus) | " + " | ".join(f"{r['n']} × {r['m']}" for r in rows) + " |",
           "|---|" + "---|" * len(rows),
           "| s of CPU | " + " | ".join(f"{r['cpu_seconds']:.2f}" for r in rows) + " |",
           "| C KB | " + " | ".join(f"{r['c_bytes'] / 1000:.1f}" for r in rows) + " |"]
    return out


def _c_size() -> list[str]:
    sizes = _load("c_size.json")
    out = ["## Size of the generated C (`benchmarks/c_size.py`)", "",
           "Every function lowered together (one family sharing its intermediates) against each function alone.", "",
           "| spec | C KB, together | each alone | ratio | gcc -O2 object KB, together / alone |", "|---|---|---|---|---|"]
    for s, r in sizes.items():
        t, a = r["together"], r["alone"]
        out.append(f"| {s} | {t['c_bytes'] / 1000:.1f} | {a['c_bytes'] / 1000:.1f} | {t['c_bytes'] / a['c_bytes']:.2f} | "
                   f"{t['object_bytes'] / 1000:.1f} / {a['object_bytes'] / 1000:.1f} |")
    return out


def _sweep() -> list[str]:
    w = _load("simulate_sweep.json")
    sub = w["subset"]
    return ["## Closed-loop sweeps (`benchmarks/simulate_sweep.py`)", "",
            f"{w['trials']:,} {w['plant']}-order trials of the {w['spec']} spec (seed {w['seed']}) on "
            f"{w['machine']['cores']} cores:", "",
            "| workers | wall seconds |", "|---|---|",
            *(f"| {k.split('_')[0]} | {v:.1f} |" for k, v in w["wall_seconds"].items()), "",
            f"On {sub['trials']} of them the same integrator driven by the scalar module row by row takes "
            f"{sub['scalar_over_batch']:.1f}× as long as driven by the batched target "
            f"({sub['scalar_seconds']:.1f} s against {sub['batch_seconds']:.1f} s): the truth monitor, not the "
            "controller, is most of a trial's time."]


def page() -> str:
    parts = [
        "# Performance",
        "",
        "<!-- written by benchmarks/performance_doc.py from benchmarks/results/; do not edit by hand -->",
        "",
        "Current measurements only; how they changed round by round is in [CHANGELOG.md](../CHANGELOG.md), "
        "and what each script measures and how to run it in [benchmarks/README.md](../benchmarks/README.md). "
        "Speed is always a ratio against a peer timed in the same run on the same machine; tests never "
        "assert a wall-clock time.",
        "",
    ]
    for section in (_bench, _nf_floor, _batch, _codegen, _c_size, _sweep):
        parts += section() + [""]
    return "\n".join(parts).rstrip("\n") + "\n"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    text = page()
    if "--check" in argv:
        if not PAGE.exists() or PAGE.read_text() != text:
            print(f"{PAGE} is out of date with benchmarks/results/: run python benchmarks/performance_doc.py",
                  file=sys.stderr)
            return 1
        print(f"{PAGE} is up to date")
        return 0
    PAGE.write_text(text)
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
