"""`nfgen bench`: the generated code against its peers, each given its best form, in one run.

For every spec: nfgen's C against CasADi's C (the same intermediates, the same square-root
rewrite, CasADi's `cse`, the same compiler and flags) for nf, nf_gradient and control; the
model-space gradient against a hand-written one (box-torus NFs); c^-1 against OpenCV's
solvePnP(SOLVEPNP_IPPE) on the same images of D (from C++ where OpenCV's development files are
installed, else from Python).  From Python: the scalar module, the batched target per point, a
CasADi Function call and its `map`.  Every comparison is made in interleaved rounds (the order
alternating) and reported as the median, min and max over rounds; the pose as the median and
worst over images.  Ratios within one run are what mean anything.

    nfgen bench SPEC... --json FILE [--rounds R] [--quick]
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from nfgen.bench.machine import machine
from nfgen.bench.runs import bench_spec


@dataclass(frozen=True)
class BenchOptions:
    """Rounds and sizes of one bench run (``quick``: a smoke run, for tests and first looks)."""

    rounds: int = 15
    calls: int = 20000
    images: int = 1000
    python_calls: int = 300
    batch: int = 2000
    flags: tuple[str, ...] = ("-O2",)

    @classmethod
    def quick(cls) -> "BenchOptions":
        return cls(rounds=3, calls=2000, images=50, python_calls=20, batch=200)


def run(specs: list[Path], options: BenchOptions, progress=None) -> dict:
    """The bench report: {"machine", "results": [...], "codegen_seconds": {spec: s}}."""
    results, codegen = [], {}
    for i, path in enumerate(specs, 1):
        if progress:
            progress(f"[{i}/{len(specs)}] {path}")
        started = time.process_time()
        rows, name, seconds = bench_spec(Path(path), options, progress)
        codegen[name] = seconds
        results += rows
        if progress:
            progress(f"    {name}: {len(rows)} rows in {time.process_time() - started:.1f} s of CPU")
    return {"machine": machine(options.flags), "results": with_ratios(results), "codegen_seconds": codegen}


def write_report(report: dict, path: Path) -> None:
    """The report as JSON, atomically and never through a link (`output.write_json`)."""
    from nfgen.output import write_json

    write_json(Path(path), report)


#: Which nfgen implementation each peer is measured against.
BASELINE = {"casadi-c": "nfgen-c", "casadi-c-angle": "nfgen-c", "hand-c": "nfgen-c", "opencv-ippe-cpp": "nfgen-c",
            "opencv-ippe-python": "nfgen-python", "casadi-python-function": "nfgen-python",
            "casadi-python-map": "nfgen-python-batch",
            # pose from the detected tag (`pose_peers`): solvePnP from Python against the scalar module
            "opencv-ippe-square-python": "nfgen-python",
            "opencv-iterative-python": "nfgen-python", "opencv-sqpnp-python": "nfgen-python"}


def with_ratios(rows: list[dict]) -> list[dict]:
    """Each peer's row gains ``ratio``: its time over that of the nfgen implementation it is
    measured against (BASELINE; above 1, nfgen is faster), and ``against``."""
    times = {(r["spec"], r["function"], r["impl"]): r["ns_per_call"] for r in rows}
    for r in rows:
        base = BASELINE.get(r["impl"])
        ours = times.get((r["spec"], r["function"], base))
        if ours:
            r["against"], r["ratio"] = base, r["ns_per_call"] / ours
    return rows


def table(report: dict) -> str:
    """The report as text, a row per implementation: ns per call (median, min, max) and the ratio
    to the nfgen implementation it is measured against."""
    out = [f"{'spec':9} {'function':18} {'impl':24} {'ns/call':>10} {'min':>10} {'max':>10}  ratio (vs)"]
    for r in report["results"]:
        ratio = f"{r['ratio']:7.2f} ({r['against']})" if "ratio" in r else ""
        out.append(f"{r['spec']:9} {r['function']:18} {r['impl']:24} {r['ns_per_call']:10.1f} {r['ns_min']:10.1f} "
                   f"{r['ns_max']:10.1f}  {ratio}")
    out.append("codegen (s of CPU): " + ", ".join(f"{k} {v:.2f}" for k, v in report["codegen_seconds"].items()))
    return "\n".join(out)


__all__ = ["BASELINE", "BenchOptions", "run", "table", "with_ratios", "write_report"]
