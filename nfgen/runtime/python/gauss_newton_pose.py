# requires: exp_so3 reprojection solve_spd
"""Gauss-Newton with NL2SOL's secant term on the reprojection error (the C runtime's
gauss_newton_pose).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _ABANDON, _CONVERGED, _GAUSS_NEWTON, _SAME  # noqa: F401
from nfgen.runtime.python.exp_so3 import _exp_so3
from nfgen.runtime.python.reprojection import _reprojection
from nfgen.runtime.python.solve_spd import _solve_spd6

# -- pasted into generated modules from here --

def _apart(R, T, R0, T0):
    """How far the pose (R, T) is from (R0, T0): the largest difference of rotation entries and of
    translation entries relative to T0's largest."""
    return max(float(np.abs(R - R0).max()), float(np.abs(T - T0).max() / np.abs(T0).max()))


def _gauss_newton_pose(points, R, T, state, other):
    """At most _GAUSS_NEWTON trials of a structured quasi-Newton method on the reprojection error
    from (R, T), whose (cost, J, r) is ``state`` (`_reprojection`): each solves
    (J^T J + S) step = -J^T r (`_solve_spd6`) and tries (exp([a w]x) R, T + a dT).  S stands in for
    the second-order term sum r_i Hess r_i that Gauss-Newton drops, by the secant update of Dennis,
    Gay and Welsch (NL2SOL, 1981) from y# = (J_new - J)^T r_new: where the plate's tilt is nearly
    ambiguous that term makes the valley of the error flat, and Gauss-Newton alone crawls along
    it.  S = 0 again where J^T J + S is not positive definite.  A trial that does not lower the
    error quarters a; one that does is kept and a returns towards 1.  Stops, after a kept step,
    once the step left to take is below _CONVERGED (its largest entry).  (cost, R, T, r), or None
    once a kept step leaves the error above _ABANDON times that of ``other`` (the other plane pose,
    refined: (cost, R, T, r)) or brings the pose within _SAME of it (the same minimum).  The C
    runtime's steps, in numpy and floats."""
    cost, J, r = state
    S = np.zeros((6, 6))
    alpha = 1.0
    step = jtr = None
    kept = False
    for _ in range(_GAUSS_NEWTON):
        if not cost > 0.0:
            break
        if step is None:
            jtj = np.dot(J.T, J)
            if jtr is None:
                jtr = np.dot(r, J)
            minus = (-jtr).tolist()
            step = _solve_spd6((jtj + S if kept else jtj).ravel().tolist(), minus, 0.0)   # S = 0 before
            if step is None:                   # J^T J + S is not positive definite: S = 0 again
                S = np.zeros((6, 6))
                step = _solve_spd6(jtj.ravel().tolist(), minus, 0.0)
                if step is None:               # J singular: no direction to take
                    break
            if kept and max(map(abs, step)) < _CONVERGED:
                break                          # converged: the step left is below _CONVERGED
        # floats, not numpy scalars, into exp_so3
        w0, w1, w2, t0, t1, t2 = [alpha * s for s in step]
        R2 = np.dot(_exp_so3(w0, w1, w2), R)
        T2 = T + np.array([t0, t1, t2])
        trial = _reprojection(points, R2, T2)
        if trial is None or not trial[0] <= cost:
            alpha *= 0.25
            continue
        cost, J2, r2 = trial
        if other is not None and (cost > _ABANDON * other[0] or _apart(R2, T2, other[1], other[2]) < _SAME):
            return None                        # (before the secant update, which it would discard)
        # the secant update of S along the kept step d
        d = np.array([w0, w1, w2, t0, t1, t2])
        jtr2 = np.dot(r2, J2)                  # J^T r of the next trial too
        yy = jtr2 - jtr
        v = jtr2 - np.dot(r2, J) - np.dot(S, d)   # (J2 - J)^T r2 - S d
        yd = float(np.dot(yy, d))
        if yd > 0.0:
            # S + (v y^T + y v^T) / yd - (v.d / yd^2) y y^T = S + W + W^T,
            # W = (v / yd - (v.d / 2 yd^2) y) y^T
            W = (v / yd - (0.5 * float(np.dot(v, d)) / (yd * yd)) * yy)[:, None] * yy
            S = S + W + W.T
        R, T, J, r, jtr = R2, T2, J2, r2, jtr2
        step = None
        kept = True
        alpha = 4.0 * alpha if alpha < 0.25 else 1.0
    return cost, R, T, r
