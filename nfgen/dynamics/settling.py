"""How fast the loop settles at the goal (issue 35, item 5): the slowest local rate of the
linearised closed loop at q*, and the 5 % settling time it predicts, before anything runs.

- First order (12), q' = -M^-1 D_q phi^T (M the spec's metric): e' = -M^-1 H e near q*, rates the
  eigenvalues of M^-1 H (H = Hess phi(q*)); the slowest mode leaves 5 % after ln 20 / rate.
- Second order (11)+(13) with the plant's M(q*), B and the spec's K_d, Kp: the eigenvalues lambda
  of [[0, I], [-M^-1 Kp H, -M^-1 (K_d + B)]]; the slowest rate sigma = min -Re(lambda).  A double
  real root (a critically damped mode, `Kd: critical`) decays as (1 + sigma t) e^(-sigma t), 5 %
  after 4.744 / sigma; a simple one (or a complex pair's envelope) as e^(-sigma t), after ln 20 / sigma.

Computed at `exact.DIGITS` digits by mpmath (its eigenvalues of a general matrix), so the manifest
is the same on every machine, and rounded to 6 significant digits.  A near-singular goal shows
here as a slow rate (a PUMA goal 0.05 rad from the wrist singularity: lambda_min 4e-4, thousands of
seconds), which `pipeline.goal_warnings` turns into a warning.
"""

from __future__ import annotations

import math

import mpmath

from nfgen import exact

#: (1 + x) e^-x = 0.05 at x = 4.7439 (a critically damped mode), e^-x = 0.05 at x = ln 20.
DOUBLE_ROOT_5PCT = 4.743864518520
SIMPLE_ROOT_5PCT = math.log(20.0)


def _round(x) -> float:
    return float(mpmath.nstr(mpmath.mpf(x), 6, min_fixed=-30, max_fixed=30)) if mpmath.isfinite(x) else math.inf


def first_order(metric, H) -> dict:
    """The flow (12) near q*: its slowest rate and 5 % settling time."""
    n = len(H)
    with mpmath.workdps(exact.DIGITS):
        A = mpmath.inverse(mpmath.matrix([[mpmath.mpf(v) for v in row] for row in metric])) * \
            mpmath.matrix([[mpmath.mpf(v) for v in row] for row in H])
        lam = mpmath.eig(A, left=False, right=False)
        rate = min(mpmath.re(v) for v in lam)
        t5 = SIMPLE_ROOT_5PCT / rate if rate > 0 else mpmath.inf
        return {"slowest_rate": _round(rate), "settling_time_5pct": _round(t5), "order": "first", "modes": n}


def second_order(M, H, Kp: float, Kd, viscous) -> dict:
    """The damped loop (13) on the plant (11) near (q*, 0): its slowest rate and 5 % settling time."""
    n = len(H)
    with mpmath.workdps(exact.DIGITS):
        Mi = mpmath.inverse(mpmath.matrix([[mpmath.mpf(v) for v in row] for row in M]))
        Hm = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in H])
        D = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in Kd])
        for i, b in enumerate(viscous):
            D[i, i] += mpmath.mpf(b)
        top = mpmath.zeros(n, n)
        A = mpmath.zeros(2 * n, 2 * n)
        lower_left, lower_right = -Mi * (mpmath.mpf(Kp) * Hm), -Mi * D
        for i in range(n):
            A[i, n + i] = 1
            for j in range(n):
                A[n + i, j] = lower_left[i, j]
                A[n + i, n + j] = lower_right[i, j]
        del top
        lam = mpmath.eig(A, left=False, right=False)
        rates = sorted(-mpmath.re(v) for v in lam)
        rate = rates[0]
        tol = mpmath.mpf(10) ** -6 * max(abs(r) for r in rates)
        slowest = [v for v in lam if abs(-mpmath.re(v) - rate) <= tol]
        double = len(slowest) >= 2 and all(abs(mpmath.im(v)) <= tol for v in slowest)
        factor = DOUBLE_ROOT_5PCT if double else SIMPLE_ROOT_5PCT
        t5 = factor / rate if rate > 0 else mpmath.inf
        return {"slowest_rate": _round(rate), "settling_time_5pct": _round(t5), "order": "second",
                "slowest_mode": "double real root (critically damped)" if double else
                ("complex pair" if any(abs(mpmath.im(v)) > tol for v in slowest) else "real root")}
