"""c^-1 on detected corners (issue 34, item 5): the generated pose_from_image (Python and C)
against cv2.solvePnP's IPPE_SQUARE, IPPE, ITERATIVE and SQPNP on the same frames of
specs/spatial_tag.yaml, rendered through the calibrated lens and detected by ArucoDetector:
rotation and translation errors against the truth model, flips, refusals and time per call
(nfgen/bench/pose_peers.py says how each is measured).

    python benchmarks/pose_peers.py [--frames 300] [--json benchmarks/results/pose_peers.json]
                                    [--plot benchmarks/results/pose_peers.png]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from nfgen.bench.machine import machine
from nfgen.bench.pose_peers import c_ns_per_call, compare, rendered_frames
from nfgen.harness import CModule, compile_shared, load_python, manifest_of

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "specs" / "spatial_tag.yaml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--json", default=str(ROOT / "benchmarks" / "results" / "pose_peers.json"))
    parser.add_argument("--plot", default=str(ROOT / "benchmarks" / "results" / "pose_peers.png"))
    args = parser.parse_args()
    directory = ROOT / "generated" / "spatial_tag"
    py = load_python(directory / "spatial_tag.py", "spatial_tag_pose_peers")
    rng = np.random.default_rng(2026)
    _, corners, R, T, truth = rendered_frames(SPEC, py, args.frames, rng)
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        c = CModule(compile_shared(directory / "spatial_tag.c", Path(tmp)), manifest_of(directory))
        table = compare(py, corners, R, T, truth, 0.08, args.rounds, c, c_ns_per_call(directory, "spatial_tag", corners,
                                                                                       args.rounds))
    report = {"machine": machine(("-O2",)), "spec": "spatial_tag", "frames": args.frames, "methods": table}
    Path(args.json).write_text(json.dumps(report, indent=1) + "\n")
    print(f"{'method':28s} {'rot median':>10s} {'p95':>7s} {'max':>7s} {'trans mm':>9s} {'p95':>7s} {'flips':>6s} "
          f"{'refused':>7s} {'us/call':>9s}")
    for name, v in table.items():
        r, t = v["rotation_deg"], v["translation_mm"]
        print(f"{name:28s} {r['median']:10.3f} {r['p95']:7.3f} {r['max']:7.2f} {t['median']:9.2f} {t['p95']:7.2f} "
              f"{v['flips']:3d}/{v['ambiguous']:<3d} {v['refused']:6d} {v['ns_per_call'] / 1000:9.2f}")
    if args.plot:
        _plot(py, corners, R, T, truth, Path(args.plot))
    print(f"wrote {args.json}")
    return 0


def _plot(py, corners, R, T, truth, path: Path) -> None:
    """The distributions of the rotation and translation errors (cumulative)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from nfgen.bench.pose_peers import _opencv_methods, errors

    prepare, methods = _opencv_methods(truth, 0.08)
    methods = {"nfgen": (lambda y: (lambda H: (H[:3, :3], H[:3, 3]))(py.pose_from_image(y)), lambda y: y),
               **{k: (v, prepare) for k, v in methods.items()}}
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.4))
    for name, (fn, prep) in methods.items():
        e = np.array([errors(*fn(prep(y)), Ri, Ti)[:2] for y, Ri, Ti in zip(corners, R, T)])
        for ax, col in ((a, 0), (b, 1)):
            v = np.sort(e[:, col])
            ax.plot(v, np.arange(1, len(v) + 1) / len(v), label=name)
    a.set_xlabel("rotation error [deg]"), b.set_xlabel("translation error [mm]")
    a.set_xscale("log"), b.set_xscale("log"), a.set_ylabel("share of frames")
    b.legend(fontsize=7)
    fig.suptitle("pose from ArucoDetector's corners on rendered frames of specs/spatial_tag.yaml", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    raise SystemExit(main())
