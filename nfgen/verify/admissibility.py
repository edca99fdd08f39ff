"""phi is a navigation function in q: the goal its only minimum, every critical point
nondegenerate and one the theory predicts (Proposition 4: 2^m - 1 saddles on a box-torus model
space, none on the ordered interval), phi -> 1 at dD with its gradient pointing out (Proposition
1's transversality)."""

from __future__ import annotations

import numpy as np


def predicted_saddles(problem) -> int:
    """2^m - 1 on [-1, 1]^n x T^m (Proposition 4); none on the (convex) ordered interval."""
    if problem.manifest["model_space"] == "box_torus":
        return 2 ** int(problem.manifest["paper"].get("m", 1)) - 1
    return 0


def _saddle_seeds(problem) -> np.ndarray:
    """Configurations near the predicted saddles: the goal with its circle coordinates turned by pi
    (through f^-1 and the chart for a free body; the free joints of an arm)."""
    if problem.manifest["model_space"] != "box_torus":
        return np.zeros((0, len(problem.q_goal)))
    m = int(problem.manifest["paper"].get("m", 1))
    n = len(problem.q_goal)
    seeds = []
    for mask in range(1, 2 ** m):
        flip = np.array([(mask >> j) & 1 for j in range(m)], dtype=float) * np.pi
        if problem.spec["configuration"]["kind"] == "se3":
            from nfgen.simulate.truth import chart_coordinates
            z = np.array(problem.py.Z_GOAL, dtype=float)
            z[n - m:] += flip
            H = np.asarray(problem.py.model_to_pose(z))
            if np.all(np.isfinite(H)):
                seeds.append(chart_coordinates(H[None, :3, :3], H[None, :3, 3])[0])
        else:
            q = problem.q_goal.copy()
            q[np.flatnonzero(problem.circular)[:m]] += flip[: int(problem.circular.sum())]
            seeds.append(q)
    return np.array(seeds).reshape(-1, n)


def find_critical_points(problem, starts: np.ndarray, iterations: int = 80):
    """Newton's method on grad phi = 0 from every start (steps capped at 0.2, halved where they
    leave D); returns the converged points (|grad phi| < 1e-9) and their Hessians."""
    q = starts.copy()
    for _ in range(iterations):
        g = problem.batch.nf_gradient(q)
        H = problem.hessian(q)
        ok = np.all(np.isfinite(g), 1) & np.all(np.isfinite(H.reshape(len(q), -1)), 1)
        if not ok.any():
            break
        q, g, H = q[ok], g[ok], H[ok]
        try:
            step = np.linalg.solve(H, g[..., None])[..., 0]
        except np.linalg.LinAlgError:
            step = np.stack([np.linalg.lstsq(Hi, gi, rcond=None)[0] for Hi, gi in zip(H, g)])
        size = np.max(np.abs(step), axis=1, keepdims=True)
        step = step * np.minimum(1.0, 0.2 / np.maximum(size, 1e-300))
        nxt = q - step
        for _ in range(20):
            bad = ~problem.batch.in_domain(nxt)
            if not bad.any():
                break
            step[bad] *= 0.5
            nxt[bad] = q[bad] - step[bad]
        q = nxt[problem.batch.in_domain(nxt)]
        if not len(q):
            break
    g = problem.batch.nf_gradient(q) if len(q) else np.zeros((0, starts.shape[1]))
    done = np.all(np.isfinite(g), 1) & (np.max(np.abs(g), axis=1) < 1e-9)
    return q[done], problem.hessian(q[done]) if done.any() else np.zeros((0, starts.shape[1], starts.shape[1]))


def _distinct(problem, q, H):
    keep_q, keep_H = [], []
    for qi, Hi in zip(q, H):
        if all(np.max(np.abs(problem.wrap(qi - k))) > 1e-4 for k in keep_q):
            keep_q.append(qi)
            keep_H.append(Hi)
    return keep_q, keep_H


def critical_points(problem, sample, seed) -> list[dict]:
    rng = np.random.default_rng(seed + 29)
    k = min(len(sample.q), 160)
    starts = np.concatenate([_saddle_seeds(problem), sample.q[rng.choice(len(sample.q), size=k, replace=False)]])
    q, H = find_critical_points(problem, starts)
    points = []
    failures = []
    for qi, Hi in zip(*_distinct(problem, q, H)):
        lam = np.linalg.eigvalsh(Hi)
        index = int(np.sum(lam < 0))
        degenerate = bool(np.min(np.abs(lam)) < 1e-7 * max(1.0, np.max(np.abs(lam))))
        goal = bool(np.max(np.abs(problem.wrap(qi - problem.q_goal))) < 1e-5)
        kind = "goal" if goal else ("degenerate" if degenerate else ("spurious minimum" if index == 0 else
                                                                      f"saddle (index {index})"))
        points.append({"q": qi.tolist(), "phi": float(problem.batch.nf(qi[None])[0]), "index": index,
                       "eigenvalues": lam.tolist(), "kind": kind})
        if kind in ("degenerate", "spurious minimum"):
            failures.append(points[-1])
    saddles = [p for p in points if p["kind"].startswith("saddle")]
    predicted = predicted_saddles(problem)
    extra = len(saddles) > predicted
    if extra:
        failures.extend(saddles[predicted:])
    goal_found = any(p["kind"] == "goal" for p in points)
    passed = goal_found and not failures and len(saddles) == predicted
    worst = failures[0]["q"] if failures else None
    measured = (f"{len(points)} found: goal{'' if goal_found else ' NOT found'}, {len(saddles)} saddle(s) "
                f"(predicted {predicted})" + (f", {len(failures)} not predicted" if failures else ""))
    return [{"hypothesis": "phi Morse, only minimum q*, saddles as predicted", "paper": "Propositions 3, 4",
             "passed": bool(passed), "measured": measured, "worst_q": worst,
             "detail": {"newton_starts": int(len(starts)), "critical_points": points, "predicted_saddles": predicted,
                        "unpredicted": failures}}]


#: The fractions of the way from q* to dD where the boundary hypotheses are judged: within 1e-3
#: of dD.  Further in, a ray may leave D and come back (D need not be star-shaped about q*: an
#: eye-in-hand rig's is not), and the paper asks nothing of phi there (issue 33).
NEAR_BOUNDARY = 0.999


def boundary(problem, sample, seed) -> list[dict]:
    """On rays from q* to dD: near dD (from `NEAR_BOUNDARY` of the way on) phi rises along each
    ray and is above 0.95 at 1 - 1e-9 of the way (an NF with collars rises as a power of the
    distance: the ordered interval's as its 1/k-th), and its gradient points out (grad phi . ray
    > 0).  The values further in are reported, not judged."""
    from nfgen.verify.sample import FRACTIONS
    q = sample.edge
    phi = problem.batch.nf(q)
    g = problem.batch.nf_gradient(q)
    dot = np.einsum("ij,ij->i", g, sample.direction) / np.maximum(np.linalg.norm(g, axis=1), 1e-300)
    near = np.array([f >= NEAR_BOUNDARY for f in FRACTIONS])
    rays = phi.reshape(-1, len(FRACTIONS))
    cosines = dot.reshape(-1, len(FRACTIONS))
    rising = np.all(np.diff(rays[:, near], axis=1) > 0, axis=1)
    last = rays[:, -1]
    worst_ray = int(np.argmin(last))
    near_dot = cosines[:, near].ravel()
    near_q = q.reshape(-1, len(FRACTIONS), q.shape[1])[:, near].reshape(-1, q.shape[1])
    out_ok = np.isfinite(near_dot) & (near_dot > 0)
    worst_dot = int(np.nanargmin(np.where(np.isfinite(near_dot), near_dot, -np.inf)))
    inner = cosines[:, ~near]
    return [
        {"hypothesis": "phi -> 1 on dD", "paper": "Section 3 (phi = 1 on dD)",
         "passed": bool(np.all(rising) and np.all(last > 0.95)),
         "measured": f"phi at 1 - 1e-9 of the way: min {last.min():.4f}; rising near dD on {int(rising.sum())}/"
                     f"{len(rising)} rays",
         "worst_q": q.reshape(-1, len(FRACTIONS), q.shape[1])[worst_ray, -1].tolist(),
         "detail": {"rays": int(len(rays)), "fractions": list(FRACTIONS), "judged_from": NEAR_BOUNDARY,
                    "min_phi_by_fraction": np.nanmin(np.where(np.isfinite(rays), rays, np.inf), axis=0).tolist(),
                    "rays_rising_all_the_way": int(np.all(np.diff(rays, axis=1) > 0, axis=1).sum())}},
        {"hypothesis": "grad phi points out of D at dD", "paper": "Proposition 1 (transversality)",
         "passed": bool(np.all(out_ok)),
         "measured": f"cos(grad phi, outward ray) min {np.nanmin(near_dot):.3f} over {len(near_dot)} points near dD",
         "worst_q": near_q[worst_dot].tolist(),
         "detail": {"min_cosine": float(np.nanmin(near_dot)),
                    "min_cosine_further_in": float(np.nanmin(inner)) if np.isfinite(inner).any() else None}},
    ]
