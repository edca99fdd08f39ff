"""`nfgen simulate`: closed loops around the generated controller, side by side with classic
image-based servoing, judged by a truth model independent of the NF.

One module per part: `truth` (the world: kinematics, camera, visibility, from the spec's YAML),
`rigid_body` (the Pinocchio truth plant of (11)), `problem` (the generated controller of a spec
and its gains), `laws` (nf, ibvs (2), potential-4 (4)), `starts` (the draw of starts),
`engine` (the plants: first order (12), the position command of Section 5.3, second order (11);
the truth monitor), `runner` (sweeps over processes or a Dask cluster), `scenarios` (Figure 1,
the optical-axis rotation, Tables 1 and 2), `plots` (the figures).  docs/simulate.md has the
report's schema.
"""

from __future__ import annotations

import numpy as np


def summary_table(report: dict) -> str:
    """The report as text: a row per controller, its outcomes and medians."""
    head = (f"{report['spec']}: {report['plant']} plant, {report['trials']} trials "
            f"(starts {report['starts']}, seed {report['seed']}" + (f", noise {report['noise_px']} px" if report['noise_px'] else "")
            + ")")
    out = [head, f"{'controller':12} {'success':>8} {'lost':>6} {'stalled':>8} {'timeout':>8} {'t (median)':>11} "
                 f"{'joint path':>11} {'pixel path':>11} {'final px':>9} {'retreat':>8}"]
    for law, c in report["controllers"].items():
        ok = [t for t in c["per_trial"] if t["outcome"] == "success"]

        def med(key, sub=None, rows=ok):
            vals = [t[key] if sub is None else t[key][sub] for t in rows]
            vals = [v for v in vals if v is not None]
            return f"{np.median(vals):.3g}" if vals else "-"
        retreat = max((t["max_retreat"] for t in c["per_trial"]), default=0.0)
        out.append(f"{law:12} {c['succeeded']:>8} {c['visibility_lost']:>6} {c['stalled']:>8} {c['timeout']:>8} "
                   f"{med('time'):>11} {med('path_ratio', 'joint'):>11} {med('path_ratio', 'pixel'):>11} "
                   f"{med('final_pixel_error'):>9} {retreat:>8.3g}")
    for law, c in report["controllers"].items():
        for t in c["per_trial"]:
            if t["outcome"] == "diverged":      # a trial given up: say which and why, not a silent count
                out.append(f"{law}: trial {t['trial']} diverged: {t.get('reason')}")
    return "\n".join(out)
