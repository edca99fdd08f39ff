# requires:
"""The reprojection error of a pose, its residual and Jacobian (the C runtime's reprojection).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _A_ROWS, _BODY_ROWS  # noqa: F401

# -- pasted into generated modules from here --

def _reprojection(points, R, T):
    """(cost, J, r): the squared reprojection error of the pose (R, T) against the image points
    (n pairs of floats), its residual r (2n) and the residual's Jacobian J (2n x 6) in (w, dT) for
    R <- exp([w]x) R, T <- T + dT (one pass: nearly every trial is kept and needs J); None when a
    point is behind the camera.  In floats, the C runtime's nfr_reprojection step for step: for a
    few points Python's arithmetic costs less than numpy's calls on arrays this small."""
    (r0, r1, _), (r3, r4, _), (r6, r7, _) = R.tolist()
    t0, t1, t2 = T.tolist()
    (a0, a1, a2), (a3, a4, a5) = _A_ROWS
    cost = 0.0
    jac, r = [], []                              # J row by row, flat (np.fromiter reads it fastest)
    for (b0, b1), (y0, y1) in zip(_BODY_ROWS, points):
        rb0, rb1, rb2 = r0 * b0 + r1 * b1, r3 * b0 + r4 * b1, r6 * b0 + r7 * b1
        p0, p1, p2 = rb0 + t0, rb1 + t1, rb2 + t2
        if not p2 > 0.0:
            return None
        iz = 1.0 / p2
        u = (a0 * p0 + a1 * p1 + a2 * p2) * iz
        v = (a3 * p0 + a4 * p1 + a5 * p2) * iz
        eu, ev = u - y0, v - y1
        cost += eu * eu
        cost += ev * ev
        # the rows of J: d image / d p times [-[R b]x | I]
        d0, d1, d2 = a0 * iz, a1 * iz, (a2 - u) * iz
        jac += (d2 * rb1 - d1 * rb2, d0 * rb2 - d2 * rb0, d1 * rb0 - d0 * rb1, d0, d1, d2)
        d0, d1, d2 = a3 * iz, a4 * iz, (a5 - v) * iz
        jac += (d2 * rb1 - d1 * rb2, d0 * rb2 - d2 * rb0, d1 * rb0 - d0 * rb1, d0, d1, d2)
        r += (eu, ev)
    return cost, np.fromiter(jac, float, len(jac)).reshape(-1, 6), np.array(r)
