"""With dynamics: how fast the arm may move and still be guaranteed (the safe set E of (15)),
and whether the position command's step settles (Section 5.3)."""

from __future__ import annotations

import numpy as np


def check(problem, sample, seed) -> list[dict]:
    out = []
    if "dynamics" in problem.spec:
        # (q, qdot) is in E iff 1/2 qdot^T M qdot < Kp (1 - phi(q)): the largest kinetic energy
        # at each sampled q, and the speed it allows along the slowest direction of M
        q = sample.q                                  # uniform in Z (the edge points have ~0)
        phi = problem.batch.nf(q)
        ke = problem.Kp * (1 - phi)
        M = problem.batch.mass_matrix(q).reshape(len(q), len(problem.q_goal), len(problem.q_goal))
        lam_max = np.linalg.eigvalsh(M)[:, -1]
        speed = np.sqrt(2 * ke / lam_max)              # |qdot| allowed in every direction
        i = int(np.argmin(ke))
        pct = np.percentile(ke, [0, 10, 50, 90, 100])
        out.append({"hypothesis": "E nonempty: kinetic energy allowed in D", "paper": "(14), (15)",
                    "passed": bool(np.all(ke > 0)),
                    "measured": f"1/2 qdot'M qdot < {pct[2]:.3g} J (median), {pct[1]:.3g} (10 %), {pct[0]:.2e} (min)",
                    "worst_q": q[i].tolist(),
                    "detail": {"Kp": problem.Kp, "kinetic_energy_percentiles": {"0": pct[0], "10": pct[1], "50": pct[2],
                                                                                "90": pct[3], "100": pct[4]},
                               "speed_any_direction_median": float(np.median(speed)),
                               "at_goal": problem.Kp}})
    if hasattr(problem.py, "position_step"):
        # q <- step(c(q), q) settles at q* iff the spectral radius of its Jacobian there is < 1
        # (with the metric Hess phi(q*) every mode shrinks by 1 - alpha): the generated command,
        # differentiated through the truth's image by central differences
        qg, h, n = problem.q_goal, 1e-6, len(problem.q_goal)

        def step(q):
            return np.asarray(problem.py.position_step(problem.truth.image(q[None])[0], q), dtype=float)
        J = np.array([(step(qg + h * e) - step(qg - h * e)) / (2 * h) for e in np.eye(n)]).T
        rho = float(np.max(np.abs(np.linalg.eigvals(J))))
        alpha = float(problem.manifest["paper"].get("step", 0.5))
        out.append({"hypothesis": "position command settles at q*", "paper": "Section 5.3",
                    "passed": bool(rho < 1.0),
                    "measured": f"spectral radius {rho:.3f} per step at q* (alpha = {alpha:g}; 1 - alpha = {1 - alpha:g})",
                    "worst_q": None, "detail": {"alpha": alpha, "spectral_radius": rho,
                                                "step_limit": problem.manifest["paper"].get("step_limit")}})
    return out
