"""The servo laws a simulation compares, each on the same plant and the same starts.

- ``nf``: the generated controller -- the first-order field (12) ``gradient_step``, the position
  command of Section 5.3 ``position_step`` (the gradient step of (12) with the spec's alpha where
  the spec has no c^-1), and the second-order law (13) ``control``.
- ``ibvs``: the classic law (2), qdot = -lambda J^+(y - y*).  For coplanar points J is the
  interaction matrix of each point, L(x, Z) (Chaumette and Hutchinson), composed with the body's
  twist Jacobian, with the true depth Z or the constant goal depth Z*; otherwise J is the camera
  Jacobian Dc (for the pointer, the paper's (u, v, theta)).  It is the gradient law of the
  potential (3) in the metric J^T J.
- ``potential-4``: the gradient law of the potential (4), qdot = -lambda (J^T J)^-1 J^T D_y phi~^T,
  which blows up as the coplanar points become collinear.  It is (4) for four points; for N points
  the product runs over every triple, each |det|^(2/|Gamma|) (the same degree as (4)), and phi~ is
  scaled by its denominator at the goal so that it equals (3) to first order there.

The image laws get J, y and the depth from the truth model (what a calibrated camera measures);
their gain lambda is the slowest local rate of the nf loop at the goal (of the flow (12), or of
(11) under (13) on a second-order plant), so that both converge at the same local rate and one
time limit fits all.  On a second-order plant an image law's velocity
v(q) is tracked by a joint velocity loop u = K_d (v - qdot) (+ g(q) where the spec compensates
gravity), the classic way to run a kinematic servo law on a robot with dynamics.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

LAWS = ("nf", "ibvs", "potential-4")


def _pinv_apply(J: np.ndarray, e: np.ndarray) -> np.ndarray:
    """J^+ e row by row: (B, m, n) and (B, m) -> (B, n); NaN where J loses rank."""
    out = np.full((len(J), J.shape[2]), np.nan)
    ok = np.all(np.isfinite(J), axis=(1, 2)) & np.all(np.isfinite(e), axis=1)
    if np.any(ok):
        u, s, vt = np.linalg.svd(J[ok], full_matrices=False)
        good = s[:, -1] > 1e-12 * s[:, 0]
        x = np.einsum("bji,bj->bi", u, e[ok]) / s
        sol = np.einsum("bji,bj->bi", vt, x)
        sol[~good] = np.nan
        out[ok] = sol
    return out


class NF:
    """The generated controller."""

    name = "nf"

    def __init__(self, problem, gain_scale: tuple[float, float] = (1.0, 1.0)):
        self.p = problem
        self.kp_scale, self.kd_scale = gain_scale

    def velocity(self, q, y=None):
        return self.p.batch.gradient_step(q)

    def position(self, y, q):
        py = self.p.py
        if hasattr(py, "position_step"):
            return np.asarray(py.position_step(y, q), dtype=float)
        return q + self.p.step * np.asarray(py.gradient_step(q), dtype=float)

    def torque(self, q, qdot):
        """The generated `safe_control` (a command everywhere: the NF law in E, the recovery laws
        outside D; issue 35), with its gains scaled for a detuned run: its potential part is
        safe_control(q, 0) - g(q) (-Kp D_q phi^T, or the recovery's push), so the scaled law is
        F_p (that) - F_d K_d qdot + g(q).  Without dynamics in the spec, the NF law `control`."""
        py = self.p.py
        if not hasattr(py, "safe_control"):
            if (self.kp_scale, self.kd_scale) == (1.0, 1.0):
                return np.asarray(py.control(q, qdot), dtype=float)
            u = -self.kp_scale * self.p.Kp * np.asarray(py.nf_gradient(q)) - self.kd_scale * self.p.Kd @ qdot
            return u + (np.asarray(py.gravity_torque(q)) if self.p.compensated else 0.0)
        if (self.kp_scale, self.kd_scale) == (1.0, 1.0):
            return np.asarray(py.safe_control(q, qdot), dtype=float)
        g = np.asarray(py.gravity_torque(q), dtype=float) if self.p.compensated else 0.0
        if self.p.compensated and not np.all(np.isfinite(g)):
            g = 0.0
        potential = np.asarray(py.safe_control(q, np.zeros_like(qdot)), dtype=float) - g
        return self.kp_scale * potential - self.kd_scale * self.p.Kd @ qdot + g

    def potential(self, q):
        """phi(q), for the plots."""
        return self.p.batch.nf(q)


class _ImageLaw:
    """A law qdot = -lambda J^+ w(y) from the measured image: the velocity, its discrete step and
    its joint-velocity loop."""

    def __init__(self, problem, gain_scale: tuple[float, float] = (1.0, 1.0)):
        self.p = problem
        self.kd_scale = gain_scale[1]
        # the nf loop's slowest local rate: of the flow (12), or of (13) on the second-order plant
        self.gain = problem.rate if problem.plant is None else problem.second_order_rate(*gain_scale)

    def jacobian(self, q, y):
        return self.p.truth.jacobian(q)

    def velocity(self, q, y=None):
        """The law on the ideal image (10): what it measures, a distorted camera's raw pixels
        undistorted first (its best form; `truth_camera.undistort`), or without a measurement the
        truth model's ideal image."""
        q = np.atleast_2d(q)
        t = self.p.truth
        if y is None:
            y = t.ideal_image(q)
        elif t.lens is not None:
            from nfgen.simulate.truth_camera import undistort
            y = undistort(t.lens, t.A, np.atleast_2d(y).reshape(len(q), -1, 2)).reshape(len(q), -1)
        else:
            y = np.atleast_2d(y)
        return -self.gain * _pinv_apply(self.jacobian(q, y), self.direction(y))

    def position(self, y, q):
        return q + self.p.step * self.velocity(q[None], y[None])[0] / self.gain

    def torque(self, q, qdot):
        v = self.velocity(q[None])[0]
        u = self.kd_scale * self.p.Kd @ (v - qdot)
        return u + (np.asarray(self.p.py.gravity_torque(q)) if self.p.compensated else 0.0)


class IBVS(_ImageLaw):
    """Eq. (2): qdot = -lambda J^+ (y - y*)."""

    name = "ibvs"

    def __init__(self, problem, gain_scale=(1.0, 1.0), depth: str = "true"):
        super().__init__(problem, gain_scale)
        self.depth = depth
        t = problem.truth
        self.points = t.feature_kind == "coplanar_points"
        if self.points:
            self.goal_depth = t.points(problem.q_goal[None])[0, :, 2]

    def direction(self, y):
        return self.p.truth.image_error(y, self.p.y_goal_ideal)

    def jacobian(self, q, y):
        t = self.p.truth
        if not self.points:
            return t.jacobian(q)
        # the interaction matrix of each point for a moving body seen by a fixed camera,
        # x' = L(x, Z) (v, w) with L = -L_camera (Chaumette and Hutchinson 2006), in pixels
        A = t.A
        Z = t.points(q)[..., 2] if self.depth == "true" else np.broadcast_to(self.goal_depth, (len(q), len(self.goal_depth)))
        h = np.linalg.solve(A, np.concatenate([y.reshape(len(q), -1, 2), np.ones((len(q), y.shape[1] // 2, 1))], 2)
                            .transpose(0, 2, 1)).transpose(0, 2, 1)
        x, yy = h[..., 0], h[..., 1]
        zero = np.zeros_like(x)
        Lx = np.stack([1 / Z, zero, -x / Z, -x * yy, 1 + x * x, -yy], -1)
        Ly = np.stack([zero, 1 / Z, -yy / Z, -(1 + yy * yy), x * yy, x], -1)
        L = A[0, 0] * Lx + A[0, 1] * Ly, A[1, 1] * Ly
        Lp = np.stack(L, 2).reshape(len(q), -1, 6)          # (u1, v1, u2, v2, ...) rows
        return Lp @ t.twist_jacobian(q)


class Potential4(_ImageLaw):
    """Eq. (4): the squared image error over the product of the triangles' areas."""

    name = "potential-4"

    def __init__(self, problem, gain_scale=(1.0, 1.0)):
        super().__init__(problem, gain_scale)
        t = problem.truth
        if t.feature_kind != "coplanar_points":
            raise ValueError("potential-4 (eq. (4)) needs coplanar points: it blows up as they become collinear")
        n = len(t.body_points)
        self.triples = list(combinations(range(n), 3))
        self.power = 2.0 / len(self.triples)
        self.scale = self._denominator(problem.y_goal_ideal[None])[0]

    def _dets(self, y):
        P = y.reshape(len(y), -1, 2)
        out = []
        for i, j, k in self.triples:
            (xi, yi), (xj, yj), (xk, yk) = P[:, i].T, P[:, j].T, P[:, k].T
            out.append(xi * (yj - yk) + xj * (yk - yi) + xk * (yi - yj))
        return np.stack(out, 1)

    def _denominator(self, y):
        return np.prod(np.abs(self._dets(y)) ** self.power, axis=1)

    def value(self, y):
        e = y - self.p.y_goal_ideal
        return 0.5 * np.sum(e * e, axis=1) * self.scale / self._denominator(y)

    def direction(self, y):
        """D_y phi~ of the scaled (4): (e - (S/2) D log P) P*/P, with D det by the cyclic rule."""
        y = np.atleast_2d(y)
        e = y - self.p.y_goal_ideal
        S = np.sum(e * e, axis=1)
        P = y.reshape(len(y), -1, 2)
        dets = self._dets(y)
        dlog = np.zeros_like(P)
        for t, (i, j, k) in enumerate(self.triples):
            w = self.power / dets[:, t]
            for a, b, c in ((i, j, k), (j, k, i), (k, i, j)):
                dlog[:, a, 0] += w * (P[:, b, 1] - P[:, c, 1])
                dlog[:, a, 1] += w * (P[:, c, 0] - P[:, b, 0])
        return (e - 0.5 * S[:, None] * dlog.reshape(len(y), -1)) * (self.scale / self._denominator(y))[:, None]


def make_law(name: str, problem, gain_scale=(1.0, 1.0), ibvs_depth: str = "true"):
    if name == "nf":
        return NF(problem, gain_scale)
    if name == "ibvs":
        return IBVS(problem, gain_scale, ibvs_depth)
    if name == "potential-4":
        return Potential4(problem, gain_scale)
    raise ValueError(f"unknown controller {name!r} (known: {', '.join(LAWS)})")
