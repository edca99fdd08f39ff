# requires: solve_spd
"""The DLT homography of each image row (the C runtime's homography).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import math
import numpy as np

from nfgen.runtime.python.standalone import _BODY_SCALE, _DLT_BODY, _DLT_ROWS, _SINGULAR  # noqa: F401
from nfgen.runtime.python_batch.solve_spd import _stacked_spd_solve

# -- pasted into generated modules from here --
def _stacked_homography(m):
    """_homography of every row of m (N x n x 2): (h, N x 3 x 3; solved)."""
    N, n = m.shape[:2]
    cm = m.mean(axis=1)
    e = m - cm[:, None]
    sm = math.sqrt(2.0) * n / np.sqrt((e * e).sum(axis=2)).sum(axis=1)
    M = (sm[:, None, None] * e).reshape(N, 2 * n)
    rows = np.repeat(_DLT_ROWS[None], N, axis=0)
    rows[:, :, 6:] = -M[:, :, None] * _DLT_BODY
    rows_t = np.swapaxes(rows, 1, 2)
    g, solved = _stacked_spd_solve(rows_t @ rows, (rows_t @ M[:, :, None])[:, :, 0], _SINGULAR)
    s, t = _BODY_SCALE / sm, _BODY_SCALE
    h = np.empty((N, 3, 3))
    for i in (0, 1):
        h[:, i, 0] = g[:, 3 * i] * s + cm[:, i] * g[:, 6] * t
        h[:, i, 1] = g[:, 3 * i + 1] * s + cm[:, i] * g[:, 7] * t
        h[:, i, 2] = g[:, 3 * i + 2] / sm + cm[:, i]
    h[:, 2, 0], h[:, 2, 1], h[:, 2, 2] = g[:, 6] * t, g[:, 7] * t, 1.0
    return h, solved
