"""g o c is a diffeomorphism of D onto the model space: locally (D(g o c) keeps full rank, its
determinant one sign) and globally (one-to-one) -- the hypothesis under Proposition 1 and under
every example's f of Section 4."""

from __future__ import annotations

import numpy as np


def _jacobian(problem, q):
    n = q.shape[1]
    return problem.batch.model_map_jacobian(q).reshape(len(q), n, n)


def _sigma_det(problem, q):
    J = _jacobian(problem, q)
    ok = np.all(np.isfinite(J.reshape(len(q), -1)), axis=1)
    s = np.full(len(q), np.nan)
    det = np.full(len(q), np.nan)
    if ok.any():
        s[ok] = np.linalg.svd(J[ok], compute_uv=False)[:, -1]
        det[ok] = np.linalg.det(J[ok])
    return s, det


def _descend(problem, q0, iterations=80):
    """A search towards the singular set: a compass search on sigma_min(D(g o c)) over D from q0
    (a step along +-e_k is taken where it lowers sigma_min and stays in D; the step halves where
    none does)."""
    q = q0.copy()
    best, _ = _sigma_det(problem, q[None])
    best = float(best[0])
    step = 0.05 * np.maximum(1.0, np.abs(q0))
    for _ in range(iterations):
        trial = np.concatenate([q + np.diag(step), q - np.diag(step)])
        s, _ = _sigma_det(problem, trial)
        s = np.where(problem.batch.in_domain(trial) & np.isfinite(s), s, np.inf)
        k = int(np.argmin(s))
        if s[k] < best:
            q, best = trial[k], float(s[k])
        else:
            step = step * 0.5
            if np.max(step) < 1e-9:
                break
    return q, best


def local(problem, sample, seed) -> list[dict]:
    q = sample.all()
    s, det = _sigma_det(problem, q)
    ok = np.isfinite(s)
    q, s, det = q[ok], s[ok], det[ok]
    typical = float(np.median(s))
    # from the 8 sampled points nearest singular, search down the smallest singular value
    worst_q, worst_s = q[np.argmin(s)], float(s.min())
    for i in np.argsort(s)[:8]:
        qs, fs = _descend(problem, q[i])
        if fs < worst_s and problem.batch.in_domain(qs[None])[0]:
            worst_q, worst_s = qs, fs
    signs = {"positive": int(np.sum(det > 0)), "negative": int(np.sum(det < 0))}
    one_sign = min(signs.values()) == 0
    ratio = worst_s / typical
    passed = bool(one_sign and ratio > 1e-4)
    return [{"hypothesis": "g o c a local diffeomorphism on D", "paper": "Section 3; Section 5.3 (singularities)",
             "passed": passed,
             "measured": f"min sigma {worst_s:.2e} ({ratio:.1e} x median), det sign "
                         f"{'+' if signs['positive'] else ''}{'-' if signs['negative'] else ''} on all",
             "worst_q": worst_q.tolist(),
             "detail": {"min_singular_value": worst_s, "median_singular_value": typical, "ratio": ratio,
                        "determinant_signs": signs, "threshold_ratio": 1e-4,
                        "note": "the smallest singular value over the sample, then a compass search "
                                "from the 8 points nearest singular"}}]


def _residual(problem, q, z_target):
    """model_map(q) - z_target, the circle coordinates of a box-torus space wrapped."""
    r = problem.batch.model_map(q) - z_target
    if problem.manifest.get("model_space") == "box_torus":
        m = int(problem.manifest["paper"].get("m", 1))
        r[:, -m:] = np.arctan2(np.sin(r[:, -m:]), np.cos(r[:, -m:]))
    return r


def _newton(problem, q, z_target, iterations=30):
    """Solve model_map(q) = z_target from each row of q (damped Newton, rows that leave D dropped)."""
    q = q.copy()
    for _ in range(iterations):
        r = _residual(problem, q, z_target)
        J = _jacobian(problem, q)
        good = np.all(np.isfinite(r), 1) & np.all(np.isfinite(J.reshape(len(q), -1)), 1)
        step = np.zeros_like(q)
        if good.any():
            step[good] = np.linalg.solve(J[good], r[good][..., None])[..., 0]
        q = np.where(good[:, None], q - np.clip(step, -0.3, 0.3), np.nan)
    return q, np.max(np.abs(_residual(problem, q, z_target)), axis=1)


def injective(problem, sample, seed) -> list[dict]:
    """For 40 sampled targets z = g(c(q_a)), Newton's method on g(c(q)) = z from 10 other sampled
    configurations each: a solution in D farther than 1e-6 from q_a is a second preimage."""
    rng = np.random.default_rng(seed + 17)
    q = sample.q
    targets = q[rng.choice(len(q), size=min(40, len(q)), replace=False)]
    worst = None
    tries = 0
    for qa in targets:
        za = problem.batch.model_map(qa[None])
        starts = q[rng.choice(len(q), size=min(10, len(q)), replace=False)]
        qb, res = _newton(problem, starts, za)
        tries += len(starts)
        found = np.isfinite(res) & (res < 1e-10) & problem.batch.in_domain(np.nan_to_num(qb))
        for qs in qb[found]:
            d = float(np.max(np.abs(problem.wrap(qs - qa))))
            if d > 1e-6 and (worst is None or d > worst[0]):
                worst = (d, qa, qs)
    detail = {"targets": int(len(targets)), "newton_starts": int(tries)}
    round_trip = None
    if hasattr(problem.py, "pose_from_image") and problem.spec["configuration"]["kind"] == "se3":
        # Example 3: c^-1(c(H)) = H (Section 4.3.2), the reconstructed pose against the truth's
        from nfgen.simulate.truth import chart_coordinates
        qs = q[: min(200, len(q))]
        H = np.array([problem.py.pose_from_image(problem.truth.image(qi[None])[0]) for qi in qs])
        qr = chart_coordinates(H[:, :3, :3], H[:, :3, 3])
        round_trip = float(np.max(np.abs(problem.wrap(qr - qs))))
        detail["pose_round_trip_max_error"] = round_trip
    passed = worst is None and (round_trip is None or round_trip < 1e-6)
    measured = "no second preimage" if worst is None else f"second preimage {worst[0]:.3f} away"
    if round_trip is not None:
        measured += f"; c^-1(c(H)) to {round_trip:.1e}"
    return [{"hypothesis": "g o c one-to-one on D", "paper": "Section 4 (c injective), 4.3.2 (c^-1)",
             "passed": bool(passed), "measured": measured,
             "worst_q": None if worst is None else worst[1].tolist(),
             "detail": {**detail, "second_preimage": None if worst is None else worst[2].tolist()}}]
