"""The goal is in the interior of D, and a nondegenerate minimum of phi (Section 3)."""

from __future__ import annotations

import numpy as np


def settling(problem) -> list[dict]:
    """The loop's predicted settling at q* (the manifest's `paper.settling`, issue 35): a warning,
    not a failure, when it is later than the spec's `controller.horizon` (or 60 s)."""
    from nfgen.pipeline import SETTLING_WARNING

    pred = problem.manifest["paper"].get("settling")
    if not pred:
        return []
    loop = pred.get("second_order") or pred["first_order"]
    limit = pred.get("horizon", SETTLING_WARNING)
    late = loop["settling_time_5pct"] > limit
    mode = f", {loop['slowest_mode']}" if "slowest_mode" in loop else ""
    return [{"hypothesis": "settles at q* in time (linearised)", "paper": "Section 5.2 (gains), issue 35",
             "passed": True, "warning": late,
             "measured": f"5 % in {loop['settling_time_5pct']:.3g} s, rate {loop['slowest_rate']:.3g}/s "
                         f"({loop['order']} order{mode}){'; beyond ' + format(limit, 'g') + ' s' if late else ''}",
             "worst_q": problem.q_goal.tolist(), "detail": pred}]


def check(problem, sample, seed) -> list[dict]:
    qg = problem.q_goal
    truth = problem.truth
    m = truth.margins(qg[None])
    detail = {"fov_margin": float(m.fov[0]), "facing": float(m.facing[0])}
    margins = [m.fov[0], m.facing[0]]
    if m.collar is not None:
        detail["collar_margin"] = float(m.collar[0])
        margins.append(m.collar[0])
    units = "px" if truth.kind != "se2" else "image units"
    limits = problem.spec["configuration"].get("limits") or {}
    joints = problem.spec["configuration"].get("joints", [])
    lim = {}
    for k, j in enumerate(joints):
        if j in limits:
            lo, hi = limits[j]
            lim[j] = float(min(qg[k] - lo, hi - qg[k]))
    if lim:
        detail["limit_margin_rad"] = lim
        margins.append(min(lim.values()))
    z = problem.py.model_map(qg)
    n_box = int(problem.manifest["paper"].get("n", len(z) - 1)) if problem.manifest["model_space"] == "box_torus" else 0
    if n_box:
        detail["model_margin"] = float(1 - np.max(np.abs(np.asarray(z)[:n_box])))
        margins.append(detail["model_margin"])
    inside = bool(problem.py.in_domain(qg)) and all(x > 0 for x in margins)
    H = problem.hessian(qg[None])[0]
    lam = np.linalg.eigvalsh(0.5 * (H + H.T))
    phi = float(problem.py.nf(qg))
    measured = (f"FOV {m.fov[0]:.1f} {units}" + (f", collar {m.collar[0]:.1f}" if m.collar is not None else "")
                + (f", limits {min(lim.values()):.3f} rad" if lim else "")
                + (f", model {detail['model_margin']:.3f}" if n_box else ""))
    return [
        {"hypothesis": "goal in the interior of D", "paper": "Section 3 (q* in D)", "passed": inside,
         "measured": measured, "worst_q": qg.tolist(), "detail": detail},
        {"hypothesis": "goal a nondegenerate minimum of phi", "paper": "Section 3, Morse",
         "passed": bool(phi < 1e-12 and lam[0] > 1e-9 * max(1.0, lam[-1])),
         "measured": f"phi(q*) = {phi:.1e}, Hess eigenvalues {lam[0]:.3g} .. {lam[-1]:.3g}",
         "worst_q": qg.tolist(), "detail": {"phi": phi, "hessian_eigenvalues": lam.tolist(),
                                            "condition": float(lam[-1] / lam[0]) if lam[0] > 0 else None}},
    ] + settling(problem)
