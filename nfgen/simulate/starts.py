"""Starts of a sweep, the same for every controller of a run (drawn once, from the seed).

- ``uniform``: uniform in the model space Z.  Where the generated code inverts the model map
  (`model_to_pose`, a free body) z is drawn uniformly in Z and mapped back through f^-1 and the
  chart (31); otherwise q is drawn uniformly in a box around D and accepted with probability
  |det D(g o c)(q)| / max -- rejection that makes the accepted z uniform in Z -- inside D.
- ``near-edge``: each uniform start moved out along the ray from q* to 97 % of the way to dD
  (found by bisection on `in_domain`), so that a feature starts a few pixels inside its collar.
- second order: a velocity aimed at dD (along the ray, outward) with energy
  eta0 = Kp phi(q0) + k Kp (1 - phi(q0)): k = 0.5 keeps (q0, qdot0) in E (15) (tuned), k = 3
  puts it outside (eta0 > Kp, detuned).
"""

from __future__ import annotations

import numpy as np

from nfgen.simulate.truth import chart_coordinates

START_SETS = ("uniform", "near-edge", "mixed")


def _box(problem, rng) -> tuple[np.ndarray, np.ndarray]:
    """A box holding D: the joint limits where they exist, [-pi, pi] on circles, elsewhere twice
    the extent of D along each axis from q* (bisection)."""
    qg = problem.q_goal
    lo, hi = qg.copy(), qg.copy()
    lim = (problem.spec["configuration"].get("limits") or {})
    joints = problem.spec["configuration"].get("joints", [])
    for k in range(len(qg)):
        if problem.circular[k]:
            lo[k], hi[k] = qg[k] - np.pi, qg[k] + np.pi
            continue
        if k < len(joints) and joints[k] in lim:
            lo[k], hi[k] = lim[joints[k]]
            continue
        for sign in (-1.0, 1.0):
            e = np.zeros(len(qg))
            e[k] = sign
            s = edge_distance(problem, qg, e, 10.0)
            (lo if sign < 0 else hi)[k] = qg[k] + sign * 2 * s
    return lo, hi


#: Points along a ray tested before the bisection: D need not be star-shaped about q* (an
#: eye-in-hand rig's is not), so the first exit is bracketed first, then bisected.
RAY_STEPS = 256


def edge_distance(problem, q, d, far: float) -> float:
    """The distance along d from q (in D) to where the ray first leaves D: the first of
    `RAY_STEPS` points outside, then bisection on in_domain between it and the one before."""
    inside = problem.batch.in_domain
    t = np.linspace(0.0, far, RAY_STEPS + 1)[1:]
    out = ~inside(q[None] + t[:, None] * d[None])
    if not out.any():
        return far
    k = int(np.argmax(out))
    a, b = (t[k - 1] if k > 0 else 0.0), t[k]
    for _ in range(50):
        m = 0.5 * (a + b)
        if inside((q + m * d)[None])[0]:
            a = m
        else:
            b = m
    return a


def uniform(problem, n: int, rng: np.random.Generator) -> np.ndarray:
    py, batch = problem.py, problem.batch
    if hasattr(py, "model_to_pose") and problem.spec["configuration"]["kind"] == "se3":
        out = []
        nz = len(problem.q_goal)
        while len(out) < n:
            z = rng.uniform(-1, 1, size=(4 * n, nz))
            z[:, -1] *= np.pi
            H = np.array([py.model_to_pose(zi) for zi in z])
            ok = np.all(np.isfinite(H.reshape(len(z), -1)), 1)
            q = chart_coordinates(H[ok, :3, :3], H[ok, :3, 3])
            q = q[batch.in_domain(q)]
            out.extend(q[: n - len(out)])
        return np.array(out)
    lo, hi = _box(problem, rng)
    nq = len(lo)

    def in_domain(m):
        q = rng.uniform(lo, hi, size=(m, nq))
        q = q[batch.in_domain(q)]
        return q, np.abs(np.linalg.det(batch.model_map_jacobian(q).reshape(len(q), nq, nq))) if len(q) else np.zeros(0)

    # the bound of |det D(g o c)| over D: 1.25 times the largest of a first sample of D
    bound, seen = 0.0, 0
    for _ in range(200):
        q, det = in_domain(max(256, 8 * n))
        seen += len(q)
        bound = max(bound, float(det.max(initial=0.0)))
        if seen >= max(200, 2 * n):
            break
    if seen == 0:
        raise RuntimeError("could not draw a start in D: D is empty or far smaller than the box of the joint limits")
    bound *= 1.25
    out, total = [], 0
    for _ in range(10000):
        q, det = in_domain(max(256, 8 * n))
        keep = q[rng.uniform(0.0, bound, size=len(q)) < det]
        out.append(keep)
        total += len(keep)
        if total >= n:
            return np.concatenate(out)[:n]
    raise RuntimeError(f"could not draw {n} starts in D (got {total})")


def near_edge(problem, q: np.ndarray, fraction: float = 0.97) -> np.ndarray:
    out = []
    for qi in q:
        d = problem.wrap(qi - problem.q_goal)
        r = np.linalg.norm(d)
        if r < 1e-12:
            out.append(qi)
            continue
        d = d / r
        out.append(problem.q_goal + fraction * edge_distance(problem, problem.q_goal, d, 4 * r + 1.0) * d)
    return np.array(out).reshape(len(q), len(problem.q_goal))      # (0, NQ) for no start, as np.concatenate needs


def draw(problem, n: int, seed: int, which: str = "mixed") -> tuple[np.ndarray, list[str]]:
    """n starts and the name of the set each came from (`mixed`: half uniform, half near-edge)."""
    rng = np.random.default_rng(seed)
    q = uniform(problem, n, rng)
    if which == "uniform":
        return q, ["uniform"] * n
    if which == "near-edge":
        return near_edge(problem, q), ["near-edge"] * n
    k = n // 2
    return np.concatenate([q[:n - k], near_edge(problem, q[n - k:])]), ["uniform"] * (n - k) + ["near-edge"] * k


def velocities(problem, q: np.ndarray, kinetic: float, kp: float | None = None) -> tuple[np.ndarray, list]:
    """Velocities aimed at dD with eta0 = Kp phi + kinetic Kp (1 - phi), and (eta0, in E) per start."""
    kp = problem.Kp if kp is None else kp
    out, etas = [], []
    for qi in q:
        d = problem.wrap(qi - problem.q_goal)
        d = d / max(np.linalg.norm(d), 1e-12)
        phi = float(problem.py.nf(qi))
        M = np.asarray(problem.plant.mass_matrix(qi) if problem.plant is not None else problem.py.mass_matrix(qi))
        target = kinetic * kp * (1 - phi)
        qd = d * np.sqrt(2 * target / float(d @ M @ d))
        eta = kp * phi + 0.5 * float(qd @ M @ qd)
        out.append(qd)
        etas.append((eta, bool(eta < kp)))
    return np.array(out), etas
