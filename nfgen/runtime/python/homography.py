# requires: solve_spd
"""The DLT homography from the centred body to the normalised image (the C runtime's homography).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import math

import numpy as np

from nfgen.runtime.python.standalone import _BODY_SCALE, _DLT_BODY, _DLT_ROWS, _SINGULAR  # noqa: F401
from nfgen.runtime.python.solve_spd import _solve_spd8

# -- pasted into generated modules from here --

def _homography(m):
    """The homography (3x3, h_22 = 1) from the centred body to the normalised image points m: the
    DLT in Hartley's normalisation, least squares by the 8 x 8 normal equations; None when a
    Cholesky pivot is not above _SINGULAR of its diagonal entry (the points fix no homography)."""
    n = len(m)
    cm = m.sum(axis=0) / n
    e = m - cm
    sm = math.sqrt(2.0) * n / float(np.sqrt((e * e).sum(axis=1)).sum())
    M = sm * e
    rows = _DLT_ROWS.copy()
    rows[:, 6:] = -M.reshape(-1, 1) * _DLT_BODY
    g = _solve_spd8(np.dot(rows.T, rows).ravel().tolist(), np.dot(M.ravel(), rows).tolist(), _SINGULAR)
    if g is None:
        return None
    s, t = _BODY_SCALE / sm, _BODY_SCALE
    cx, cy = cm.tolist()
    return [[g[0] * s + cx * g[6] * t, g[1] * s + cx * g[7] * t, g[2] / sm + cx],
            [g[3] * s + cy * g[6] * t, g[4] * s + cy * g[7] * t, g[5] / sm + cy],
            [g[6] * t, g[7] * t, 1.0]]
