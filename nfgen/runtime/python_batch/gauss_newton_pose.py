# requires: exp_so3 reprojection solve_spd
"""Gauss-Newton with NL2SOL's secant term on every row at once (the C runtime's
gauss_newton_pose).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _CONVERGED, _GAUSS_NEWTON, _SAME  # noqa: F401
from nfgen.runtime.python_batch.exp_so3 import _stacked_exp_so3
from nfgen.runtime.python_batch.reprojection import _stacked_jacobian
from nfgen.runtime.python_batch.reprojection import _stacked_reprojection
from nfgen.runtime.python_batch.solve_spd import _stacked_spd_solve

# -- pasted into generated modules from here --
def _stacked_gauss_newton_pose(P, R, T, cost, abandon, held, R0, T0):
    """_gauss_newton_pose on every row, from the errors ``cost`` (all >= 0), each row with its own
    trials, step factor, secant term and exits: (cost, R, T), the cost NaN where a row was
    abandoned (its error above ``abandon``, or, where ``held``, within _SAME of (R0, T0))."""
    K = len(P)
    R, T, cost = R.copy(), T.copy(), cost.copy()
    _, parts = _stacked_reprojection(P, R, T)
    J, r = _stacked_jacobian(parts), parts[3]
    S = np.zeros((K, 6, 6))
    jtr = np.zeros((K, 6))
    alpha = np.ones(K)
    step = np.zeros((K, 6))
    kept = np.zeros(K, dtype=bool)
    fresh = np.ones(K, dtype=bool)                  # the step is to be solved at this pose
    running = np.ones(K, dtype=bool)
    for _ in range(_GAUSS_NEWTON):
        running &= cost > 0.0
        solve = np.flatnonzero(running & fresh)
        if len(solve):
            Js = J[solve]
            Jt = np.swapaxes(Js, 1, 2)
            jtj = Jt @ Js
            jtr[solve] = (Jt @ r[solve][:, :, None])[:, :, 0]
            x, solved = _stacked_spd_solve(jtj + S[solve], -jtr[solve])
            if not solved.all():                     # J^T J + S not positive definite: S = 0 there
                again = solve[~solved]
                S[again] = 0.0
                x[~solved], solved[~solved] = _stacked_spd_solve(jtj[~solved], -jtr[again])
            x[~solved] = 0.0
            step[solve] = x
            done = ~solved | (kept[solve] & (np.abs(x).max(axis=1) < _CONVERGED))
            running[solve[done]] = False
            fresh[solve] = False
        rows = np.flatnonzero(running)
        if not len(rows):
            break
        d = alpha[rows, None] * step[rows]
        R2, T2 = _stacked_exp_so3(d[:, :3]) @ R[rows], T[rows] + d[:, 3:]
        cost2, parts = _stacked_reprojection(P[rows], R2, T2)
        better = cost2 <= cost[rows]
        alpha[rows[~better]] *= 0.25
        good = rows[better]
        if not len(good):
            continue
        J2, r2 = _stacked_jacobian(tuple(q[better] for q in parts)), parts[3][better]
        d = d[better]
        # the secant update of S along the kept steps d
        yy = (np.swapaxes(J2, 1, 2) @ r2[:, :, None])[:, :, 0] - jtr[good]
        v = (np.swapaxes(J2 - J[good], 1, 2) @ r2[:, :, None])[:, :, 0] - (S[good] @ d[:, :, None])[:, :, 0]
        yd = np.einsum("ki,ki->k", yy, d)
        up = yd > 0.0
        if up.any():
            w, vv, dd = yy[up], v[up], yd[up]
            vy = (vv / dd[:, None])[:, :, None] * w[:, None, :]
            vd = np.einsum("ki,ki->k", vv, d[up]) / (dd * dd)
            S[good[up]] += vy + np.swapaxes(vy, 1, 2) - vd[:, None, None] * (w[:, :, None] * w[:, None, :])
        R[good], T[good], cost[good] = R2[better], T2[better], cost2[better]
        J[good], r[good] = J2, r2
        fresh[good] = kept[good] = True
        alpha[good] = np.where(alpha[good] < 0.25, 4.0 * alpha[good], 1.0)
        apart = np.maximum(np.abs(R[good] - R0[good]).max(axis=(1, 2)),
                           np.abs(T[good] - T0[good]).max(axis=1) / np.abs(T0[good]).max(axis=1))
        gone = good[(cost[good] > abandon[good]) | (held[good] & (apart < _SAME))]
        cost[gone] = np.nan
        running[gone] = False
    return cost, R, T
