"""Table 1's detuned case as a curve (issue 35, item 2): the Buehler arm's detuned runs (gains x
0.25, the first 4 goals x 8 near-edge starts, second order, 6 s) at start energy factors K = 1,
1.5, 2 and 3 (eta0 = Kp phi + K Kp (1 - phi)): how many lose a feature, beside the paper's 8 of 32.
The seeds are the scenario's (`--scenario table-1` runs K = 3).

    python benchmarks/table1_detuned_curve.py [--factors 1 1.5 2 3] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from nfgen.simulate.problem import generate_controller
from nfgen.simulate.runner import Options
from nfgen.simulate.scenarios import table_1_detuned_curve

ROOT = Path(__file__).resolve().parents[1]
PAPER_LOST = 8      # of 32: the paper's detuned Table 1 (6 + 6 + 5 + 7 = 24 arrived)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--factors", type=float, nargs="+", default=[1.0, 1.5, 2.0, 3.0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", default=str(ROOT / "benchmarks" / "results" / "table1_detuned_curve.json"))
    parser.add_argument("--plot", default=str(ROOT / "docs" / "figures" / "table-1-detuned" / "curve.png"))
    args = parser.parse_args()
    path = ROOT / "specs" / "buehler.yaml"
    spec_data, files = generate_controller(str(path))
    spec_data["path"] = "specs/buehler.yaml"
    rows = table_1_detuned_curve(str(path), spec_data, files, Options(), args.factors, workers=args.workers)
    print(f"{'K':>5} {'arrived':>8} {'lost':>5} {'timeout':>8} {'other':>6}   (paper: {PAPER_LOST} of 32 lost)")
    for r in rows:
        print(f"{r['kinetic']:>5g} {r['succeeded']:>4}/{r['trials']:<3} {r['visibility_lost']:>5} {r['timeout']:>8} "
              f"{r['other']:>6}")
    Path(args.json).write_text(json.dumps({"spec": "specs/buehler.yaml", "paper_lost": PAPER_LOST, "rows": rows},
                                          indent=1) + "\n")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(5, 3.2))
        ax.plot([r["kinetic"] for r in rows], [r["visibility_lost"] for r in rows], "o-", label="nfgen (Kd: critical)")
        ax.axhline(PAPER_LOST, color="grey", ls="--", label="paper: 8 of 32 lost")
        ax.set_xlabel("start energy factor K: eta0 = Kp phi + K Kp (1 - phi)")
        ax.set_ylabel("trials that lost a feature (of 32)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
