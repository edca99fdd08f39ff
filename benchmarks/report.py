"""The README's benchmark tables from an `nfgen bench` report: ratios first (a ratio above 1
means nfgen is faster), then the times they come from, and the machine they were measured on.

    nfgen bench specs/*.yaml --json benchmarks/results/bench.json
    python benchmarks/report.py [--summary] benchmarks/results/bench.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def markdown(report: dict) -> str:
    m = report["machine"]
    out = [f"Measured on {m['cpu']} ({m['cores']} cores), {m['compiler']}, `{m['flags']}`; "
           f"Python {m['versions']['python']}, numpy {m['versions']['numpy']}, CasADi {m['versions']['casadi']}, "
           f"OpenCV {m['versions']['cv2']}.", "",
           "| spec | function | peer | peer / nfgen | nfgen ns | peer ns (min–max) | agree |", "|---|---|---|---|---|---|---|"]
    times = {(r["spec"], r["function"], r["impl"]): r for r in report["results"]}
    for r in report["results"]:
        if "ratio" not in r:
            continue
        ours = times[(r["spec"], r["function"], r["against"])]
        agree = f"{r['max_rel_difference']:.0e}" if "max_rel_difference" in r else ""
        out.append(f"| {r['spec']} | {r['function']} | {r['impl']} vs {r['against']} | **{r['ratio']:.2f}** | "
                   f"{ours['ns_per_call']:.0f} | {r['ns_per_call']:.0f} ({r['ns_min']:.0f}–{r['ns_max']:.0f}) | {agree} |")
    out += ["", "Generation, seconds of CPU: " + ", ".join(f"{k} {v:.2f}" for k, v in report["codegen_seconds"].items())
            + f" (total {sum(report['codegen_seconds'].values()):.2f})."]
    return "\n".join(out)


def summary(report: dict) -> str:
    """The README's two tables: C (ratios of each peer over nfgen) and Python."""
    t = {(r["spec"], r["function"], r["impl"]): r for r in report["results"]}
    specs = list(report["codegen_seconds"])
    ratio = lambda s, f, i: f"{t[(s, f, i)]['ratio']:.2f}" if (s, f, i) in t else "–"  # noqa: E731

    def casadi(s, f):
        """CasADi's faster formulation (the lower ratio), and which one it is where there are two."""
        rows = [t[(s, f, i)] for i in ("casadi-c", "casadi-c-angle") if (s, f, i) in t]
        if not rows:
            return "–"
        best = min(rows, key=lambda r: r["ratio"])
        return f"{best['ratio']:.2f}" + (" (angle)" if best["impl"] == "casadi-c-angle" else "")
    out = ["| spec | `nf` CasADi/nfgen | `nf_gradient` CasADi/nfgen | `control` CasADi/nfgen | "
           "`model_nf_gradient` hand/nfgen | `pose_from_image` OpenCV/nfgen | nfgen c⁻¹ µs median (worst image) |",
           "|---|---|---|---|---|---|---|"]
    for s in specs:
        pose = t.get((s, "pose_from_image", "nfgen-c"))
        cv = "opencv-ippe-cpp" if (s, "pose_from_image", "opencv-ippe-cpp") in t else "opencv-ippe-python"
        out.append(f"| {s} | {casadi(s, 'nf')} | {casadi(s, 'nf_gradient')} | "
                   f"{casadi(s, 'control')} | {ratio(s, 'model_nf_gradient', 'hand-c')} | "
                   f"{ratio(s, 'pose_from_image', cv)} | "
                   + (f"{pose['ns_per_call'] / 1e3:.1f} ({pose['ns_max'] / 1e3:.1f})" if pose else "–") + " |")
    out += ["", "| spec | function | scalar µs | CasADi Function / scalar | batch µs per point | CasADi map / batch |",
            "|---|---|---|---|---|---|"]
    for s in specs:
        for f in ("nf", "nf_gradient", "control", "pose_from_image"):
            if (s, f, "nfgen-python") not in t:
                continue
            out.append(f"| {s} | `{f}` | {t[(s, f, 'nfgen-python')]['ns_per_call'] / 1e3:.1f} | "
                       f"{ratio(s, f, 'casadi-python-function')} | {t[(s, f, 'nfgen-python-batch')]['ns_per_call'] / 1e3:.2f} | "
                       f"{ratio(s, f, 'casadi-python-map')} |")
    return "\n".join(out)


if __name__ == "__main__":
    if "--summary" in sys.argv:
        sys.argv.remove("--summary")
        print(summary(json.loads(Path(sys.argv[1] if len(sys.argv) > 1 else "benchmarks/results/bench.json").read_text())))
        sys.exit(0)
    print(markdown(json.loads(Path(sys.argv[1] if len(sys.argv) > 1 else "benchmarks/results/bench.json").read_text())))
