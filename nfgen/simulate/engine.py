"""The plants of a simulation and the truth monitor that judges each trial.

- `first_order`: qdot = v(q), the field (12) or an image law, integrated for a batch of trials
  at once (Heun's method with a step per trial, rejected and halved where it errs or where the
  law is undefined), so that a sweep costs a few calls of the batched target per step.
- `position`: the discrete command q_{k+1} = q_k + alpha u_k of Section 5.3, from the measured
  image with optional Gaussian pixel noise.
- `second_order`: M(q) qddot + C(q, qdot) qdot + g(q) + B qdot = sat(u) (11), with M, C, g and B
  from the Pinocchio truth plant (not the controller's generated model), by scipy's solve_ivp,
  one trial at a time, stopped by an event the instant the truth monitor sees a feature leave.

The monitor is `Truth`: a trial is `visibility_lost` the moment a feature leaves the image box
or the body stops facing the camera, `success` within the pixel and pose tolerances (and at rest
on a second-order plant), `stalled` at rest (or with no command) away from the goal, else
`timeout`.  Each trial's record is plain data (see docs/simulate.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from nfgen.output import json_ready


#: solve_ivp's method for (11): LSODA switches to BDF where the loop is stiff (a stiff spring
#: and a weak one, as the planar body's), and stays explicit (Adams) elsewhere
METHOD = "LSODA"
#: a first-order flow whose local rates at q* are more than this far apart is integrated by LSODA
STIFF = 1000.0


@dataclass
class Limits:
    """Stopping rules shared by every controller of a run."""

    t_end: float                      # simulated seconds (iterations for the position command)
    pixel_tol: float                  # success: RMS image error below this
    pose_tol: float = 0.05            # ... and every coordinate within this of q* (rad or m)
    stall_speed: float = 1e-4         # at rest: |qdot|_inf below this (times the goal rate) ...
    stall_time: float = 1.0           # ... for this long (times 1/rate)
    h_max: float = 0.05               # largest step (first order; solve_ivp's max_step on the second)
    torque_limit: np.ndarray | None = None
    keep_traces: int = 0              # trials whose time histories are kept (for plots)


@dataclass
class Track:
    """The monitor's running record of one trial."""

    q0: np.ndarray
    y0: np.ndarray
    qdot0: np.ndarray | None = None
    t: list = field(default_factory=list)
    trace: dict | None = None
    joint_path: float = 0.0
    cart_path: float = 0.0
    pixel_path: float = 0.0
    min_fov: float = np.inf
    min_collar: float | None = None
    max_retreat: float = 0.0
    depth0: float = 0.0
    e0: float = 0.0
    settle: float | None = None
    outcome: str | None = None
    lost_by: str | None = None        # fov, facing (a self-occlusion) or depth (behind the camera)
    reason: str | None = None         # why a trial `diverged` (its state overflowed, the integrator stalled)
    time: float = 0.0
    steps: int = 0
    final_error: float = np.nan
    rest_since: float | None = None


def arrival(problem, limits: Limits, q, y, speed=None) -> np.ndarray:
    """The largest of a trial's distances to success, each over its tolerance (below 1: arrived):
    the RMS image error, every coordinate's distance to q*, a pointer's angle error (pixel_tol/100
    rad) and, given the speed |qdot|_inf of a second-order plant, the speed (pose_tol per s)."""
    truth = problem.truth
    worst = np.maximum(truth.pixel_error(y, problem.y_goal) / limits.pixel_tol,
                       np.max(np.abs(problem.wrap(q - problem.q_goal)), axis=1) / limits.pose_tol)
    if truth.feature_kind == "pointer":
        worst = np.maximum(worst, np.abs(truth.image_error(y, problem.y_goal)[:, 2]) / (limits.pixel_tol / 100))
    if speed is not None:
        worst = np.maximum(worst, np.asarray(speed, dtype=float) / limits.pose_tol)
    return worst


class Monitor:
    """The truth monitor over a batch of trials (one row per trial)."""

    def __init__(self, problem, q0: np.ndarray, limits: Limits, qdot0=None):
        self.p, self.lim = problem, limits
        t = problem.truth
        y0 = t.image(q0)
        self.tracks = [Track(q0=q0[i].copy(), y0=y0[i].copy(), qdot0=None if qdot0 is None else qdot0[i].copy())
                       for i in range(len(q0))]
        depth = t.origin(q0)[:, -1]
        e0 = t.pixel_error(y0, problem.y_goal)
        for i, tr in enumerate(self.tracks):
            tr.depth0, tr.e0 = float(depth[i]), float(e0[i])
            if i < limits.keep_traces:
                tr.trace = {"t": [], "y": [], "error": [], "fov": [], "q": [], "qdot": []}
        self.last_q = q0.copy()
        self.last_y = y0
        self.detector = None          # trial -> `rendering.DetectorLog` with a detector in the loop
        self.observe(np.arange(len(q0)), q0, np.zeros(len(q0)), speed=np.full(len(q0), np.inf), qdot=qdot0)

    def observe(self, rows, q, t, speed, qdot=None) -> np.ndarray:
        """Record the states q of trials ``rows`` at times t; returns the rows that end here."""
        p, lim, truth = self.p, self.lim, self.p.truth
        y = truth.image(q)
        m = truth.margins(q)
        err = truth.pixel_error(y, p.y_goal)
        depth = truth.origin(q)[:, -1]
        dq = p.wrap(q - self.last_q[rows])
        cart = truth.cartesian_step(self.last_q[rows], q)
        dy = truth.image_error(y, self.last_y[rows])
        arrived = arrival(p, lim, q, y, None if qdot is None else speed) < 1.0
        ended = []
        for k, i in enumerate(rows):
            tr = self.tracks[i]
            if tr.outcome is not None:
                continue
            tr.steps += 1 if tr.t else 0
            tr.t.append(float(t[k]))
            tr.joint_path += float(np.linalg.norm(dq[k]))
            tr.cart_path += float(cart[k])
            tr.pixel_path += float(np.linalg.norm(dy[k]))
            tr.min_fov = min(tr.min_fov, float(m.fov[k]))
            if m.collar is not None:
                tr.min_collar = float(m.collar[k]) if tr.min_collar is None else min(tr.min_collar, float(m.collar[k]))
            tr.max_retreat = max(tr.max_retreat, float(depth[k] - tr.depth0))
            tr.final_error = float(err[k])
            if err[k] > 0.05 * tr.e0:
                tr.settle = None
            elif tr.settle is None:
                tr.settle = float(t[k])
            if tr.trace is not None:
                for key, v in (("t", t[k]), ("y", y[k]), ("error", err[k]), ("fov", m.fov[k]), ("q", q[k])):
                    tr.trace[key].append(np.array(v).tolist())
                if qdot is not None:
                    tr.trace["qdot"].append(np.array(qdot[k]).tolist())
            tr.time = float(t[k])
            at_rest = speed[k] < lim.stall_speed * p.rate
            if not m.visible[k]:
                tr.outcome = "visibility_lost"
                tr.lost_by = "depth" if m.depth[k] <= 0 else "facing" if m.facing[k] <= 0 else "fov"
            elif arrived[k]:
                tr.outcome = "success"
            elif np.isnan(speed[k]):
                tr.outcome = "stalled"            # the law gives no command here (NaN speed)
            else:
                if at_rest:
                    tr.rest_since = tr.t[-1] if tr.rest_since is None else tr.rest_since
                    if tr.t[-1] - tr.rest_since >= lim.stall_time / p.rate:
                        tr.outcome = "stalled"
                else:
                    tr.rest_since = None
                if tr.outcome is None and t[k] >= lim.t_end:
                    tr.outcome = "timeout"
            if tr.outcome is not None:
                ended.append(i)
        self.last_q[rows] = q
        self.last_y[rows] = y
        return np.array(ended, dtype=int)

    def records(self) -> list[dict]:
        """One plain record per trial (docs/simulate.md); the runner adds its start set and eta0."""
        p = self.p
        out = []
        for i, tr in enumerate(self.tracks):
            qf = self.last_q[i]
            straight_q = float(np.linalg.norm(p.wrap(qf - tr.q0)))
            straight_c = float(p.truth.cartesian_step(tr.q0[None], qf[None])[0])
            straight_y = float(np.linalg.norm(p.truth.image_error(self.last_y[i], tr.y0)))
            ratio = (lambda a, b: a / b if b > 1e-9 else None)
            rec = {"trial": i, "start_set": None, "q0": tr.q0.tolist(),
                   "qdot0": None if tr.qdot0 is None else tr.qdot0.tolist(),
                   "outcome": tr.outcome or "timeout", "lost_by": tr.lost_by, "reason": tr.reason,
                   "time": tr.time, "steps": tr.steps,
                   "settling_time": tr.settle if (tr.outcome == "success") else None,
                   "path_ratio": {"joint": ratio(tr.joint_path, straight_q), "cartesian": ratio(tr.cart_path, straight_c),
                                  "pixel": ratio(tr.pixel_path, straight_y)},
                   "initial_pixel_error": tr.e0, "final_pixel_error": tr.final_error,
                   "min_fov_margin": tr.min_fov, "min_collar_margin": tr.min_collar,
                   "max_retreat": tr.max_retreat}
            if self.detector is not None:
                rec["detector"] = self.detector[i].record()
            out.append(json_ready(rec))
        return out


def first_order(problem, law, q0: np.ndarray, limits: Limits, progress=None) -> Monitor:
    """Integrate qdot = law.velocity(q) for every start (rows of q0) until each trial ends: all
    trials as one batch, unless the flow is stiff (`first_order_stiff`)."""
    if problem.fastest > STIFF * problem.rate:
        return first_order_stiff(problem, law, q0, limits, progress)
    mon = Monitor(problem, q0, limits)
    B = len(q0)
    q, t = q0.copy(), np.zeros(B)
    h = np.full(B, min(limits.h_max, 0.1 / problem.fastest))
    active = np.array([tr.outcome is None for tr in mon.tracks])
    f = np.full_like(q, np.nan)
    f[active] = law.velocity(q[active])
    scale = 1e-6 * (1 + np.abs(q0).max(axis=1))          # per trial: a trial's steps do not depend on the others
    done_before = 0
    while np.any(active):
        rows = np.flatnonzero(active)
        qa, fa, ha = q[rows], f[rows], h[rows][:, None]
        q1 = qa + ha * fa
        f1 = law.velocity(q1)
        q2 = qa + 0.5 * ha * (fa + f1)
        f2 = law.velocity(q2)
        err = 0.5 * ha[:, 0] * np.max(np.abs(f1 - fa), axis=1)
        ok = np.all(np.isfinite(f1), 1) & np.all(np.isfinite(f2), 1) & (err <= scale[rows])
        acc, rej = rows[ok], rows[~ok]
        h[rej] *= 0.5
        # a law with no command (NaN at the start: outside D, or J singular) or a step that
        # cannot be made small enough: the trial is judged where it is
        stuck = rej[(h[rej] < 1e-10) | ~np.all(np.isfinite(f[rej]), 1)]
        if len(acc):
            q[acc], f[acc] = q2[ok], f2[ok]
            t[acc] += h[acc]
            h[acc] = np.minimum(h[acc] * 1.5, limits.h_max)
            speed = np.max(np.abs(f2[ok]), axis=1)
            for i in mon.observe(acc, q[acc], t[acc], speed):
                active[i] = False
        if len(stuck):
            for i in mon.observe(stuck, q[stuck], t[stuck], np.full(len(stuck), np.nan)):
                active[i] = False
            active[stuck] = False
        if progress is not None:
            done = B - int(active.sum())
            if done > done_before:
                progress(done - done_before)
                done_before = done
    return mon


def position(problem, law, q0: np.ndarray, limits: Limits, noise: float, seeds, progress=None,
             camera=None) -> Monitor:
    """The position command of Section 5.3: limits.t_end iterations of q <- step(y + noise, q).
    Trial i's pixel noise comes from its own generator (seeds[i]), so every controller sees the
    same noise, however the trials are split between workers.  With a ``camera``
    (`rendering.RenderedCamera`, `nfgen simulate --render`) y is what its detector finds in the
    rendered frame; a frame where it finds nothing leaves q where it is (the robot waits for the
    next frame), and each trial's detections are logged (`mon.detector`)."""
    mon = Monitor(problem, q0, limits)
    if camera is not None:
        from nfgen.simulate.rendering import DetectorLog
        mon.detector = {i: DetectorLog(keep_frames=i < limits.keep_traces) for i in range(len(q0))}
    q = q0.copy()
    rngs = [np.random.default_rng(s) for s in seeds]
    active = np.array([tr.outcome is None for tr in mon.tracks])
    mask = _pixel_mask(problem, len(problem.y_goal))
    for k in range(1, int(limits.t_end) + 1):
        rows = np.flatnonzero(active)
        if not len(rows):
            break
        y = problem.truth.image(q[rows])
        seen = np.ones(len(rows), dtype=bool)
        if camera is not None:
            for j, i in enumerate(rows):
                found = camera.measure(q[i], rngs[i])
                seen[j] = mon.detector[i].add(found, y[j], k)
                if seen[j]:
                    y[j] = found.corners.ravel()
        elif noise > 0:
            y = y + noise * np.array([rngs[i].standard_normal(y.shape[1]) for i in rows]) * mask
        nxt = np.array([law.position(y[j], q[i]) if seen[j] else q[i] for j, i in enumerate(rows)])
        moved = np.all(np.isfinite(nxt), 1)
        speed = np.full(len(rows), np.nan)
        speed[moved] = np.max(np.abs(problem.wrap(nxt[moved] - q[rows[moved]])), 1)
        q[rows[moved]] = nxt[moved]
        for i in mon.observe(rows, q[rows], np.full(len(rows), float(k)), speed):
            active[i] = False
        if progress is not None:
            progress(int(len(rows) - active[rows].sum()))
    return mon


def _pixel_mask(problem, m: int) -> np.ndarray:
    """Noise on pixel coordinates only (not on a pointer's angle)."""
    mask = np.ones(m)
    if problem.truth.feature_kind == "pointer":
        mask[2] = 0.0
    return mask


def _events(problem, limits: Limits, n: int, second: bool):
    """solve_ivp's terminal events: a feature leaves the view (the monitor's `visibility_lost`),
    and the trial arrives (every success criterion below 99 % of its tolerance), so that an
    integration stops where the monitor will end it."""
    truth = problem.truth

    def visible(t, x):
        m = truth.margins(x[None, :n])
        return float(min(m.fov[0], 1e3 * m.facing[0], 1e3 * m.depth[0]))

    def arrived(t, x):
        q = x[None, :n]
        speed = [float(np.max(np.abs(x[n:])))] if second else None
        return float(arrival(problem, limits, q, truth.image(q), speed)[0]) - 0.99
    visible.terminal, visible.direction = True, -1
    arrived.terminal, arrived.direction = True, -1
    return [visible, arrived]


#: A trial integrated by solve_ivp ends `diverged` once it has taken this many seconds of wall
#: time (the integrator stalled on tiny steps: an arm flung at an absurd speed) or once its state
#: leaves STATE_BOUND (it overflowed): a sweep never hangs.
TRIAL_SECONDS, STATE_BOUND = 20.0, 1e12


class Diverged(Exception):
    """A trial's integration given up, with the reason its record states."""


def _guarded(fn, deadline: float):
    """``fn`` (of t and the state) that first refuses a non-finite or overflowing state and a
    trial past its deadline (`Diverged`)."""
    def guarded(t, x):
        if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > STATE_BOUND:
            raise Diverged(f"the state overflowed (|x| > {STATE_BOUND:g}) at t = {t:.3g} s")
        if time.monotonic() > deadline:
            raise Diverged(f"the integrator stalled: {TRIAL_SECONDS:g} s of wall time reached only t = {t:.3g} s")
        return fn(t, x)
    for key in ("terminal", "direction"):
        if hasattr(fn, key):
            setattr(guarded, key, getattr(fn, key))
    return guarded


def _integrate(problem, mon: Monitor, i: int, rhs, x0, limits: Limits, second: bool, speed_of) -> None:
    """One trial by solve_ivp (LSODA, rtol 1e-7, steps <= h_max), judged at every solver step;
    `diverged` where it overflows or outlasts TRIAL_SECONDS."""
    from scipy.integrate import solve_ivp

    n = len(problem.q_goal)
    deadline = time.monotonic() + TRIAL_SECONDS
    if not np.all(np.isfinite(x0)):                  # a start that is no state: its own outcome, not a crash
        tr = mon.tracks[i]
        tr.outcome, tr.reason = "diverged", "the start is not finite (outside D, or no velocity there)"
        return
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            sol = solve_ivp(_guarded(rhs, deadline), (0.0, limits.t_end), x0, method=METHOD, rtol=1e-7, atol=1e-9,
                            max_step=limits.h_max,
                            events=[_guarded(e, deadline) for e in _events(problem, limits, n, second)])
    except Diverged as exc:
        tr = mon.tracks[i]
        tr.outcome, tr.reason = "diverged", str(exc)
        return
    rows = np.full(1, i)
    for k in range(1, len(sol.t)):
        x = sol.y[:, k]
        if len(mon.observe(rows, x[None, :n], np.array([sol.t[k]]), np.array([speed_of(sol.t[k], x)]),
                           qdot=x[None, n:] if second else None)):
            break
    tr = mon.tracks[i]
    if tr.outcome is None:
        if sol.status == 1 and len(sol.t_events[0]):          # the event: a feature left the view
            tr.outcome = "visibility_lost"
            m = problem.truth.margins(sol.y_events[0][:1, :n])
            tr.lost_by = "depth" if m.depth[0] <= 0 else "facing" if m.facing[0] <= 0 else "fov"
        else:
            tr.outcome = "timeout"


def first_order_stiff(problem, law, q0: np.ndarray, limits: Limits, progress=None) -> Monitor:
    """The first-order plant trial by trial with solve_ivp's LSODA, for a stiff flow (its local
    rates at q* more than 1,000 apart, as the planar body's), where Heun's explicit steps would
    have to stay below 2/lambda_max for thousands of 1/lambda_min."""
    mon = Monitor(problem, q0, limits)
    limits = replace(limits, h_max=0.1 / problem.rate)     # the events, not the step, catch a feature leaving

    def rhs(t, q):
        v = law.velocity(q[None])[0]
        return np.where(np.isfinite(v), v, 0.0)

    for i in range(len(q0)):
        if mon.tracks[i].outcome is None:
            _integrate(problem, mon, i, rhs, q0[i], limits, False,
                       lambda t, q: float(np.max(np.abs(law.velocity(q[None])[0]))))
        if progress is not None:
            progress(1)
    return mon


def second_order(problem, law, q0: np.ndarray, qdot0: np.ndarray, limits: Limits, progress=None) -> Monitor:
    """Each trial of (11) from (q0, qdot0) with the truth plant's acceleration (`_integrate`)."""
    plant = problem.plant
    n = q0.shape[1]
    mon = Monitor(problem, q0, limits, qdot0)
    tau_max = limits.torque_limit

    def rhs(t, x):
        q, qd = x[:n], x[n:]
        u = law.torque(q, qd)
        if not np.all(np.isfinite(u)):
            u = np.zeros(n)                       # no command: the drive goes limp
        if tau_max is not None:
            u = np.clip(u, -tau_max, tau_max)
        return np.concatenate([qd, plant.acceleration(q, qd, u)])

    for i in range(len(q0)):
        if mon.tracks[i].outcome is None:
            _integrate(problem, mon, i, rhs, np.concatenate([q0[i], qdot0[i]]), limits, True,
                       lambda t, x: float(np.max(np.abs(x[n:]))))
        if progress is not None:
            progress(1)
    return mon
