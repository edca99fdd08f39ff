# requires: solve_spd
"""The plane translation of each row, given its rotation (the C runtime's plane_translation).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _BODY_CENTRED  # noqa: F401

# -- pasted into generated modules from here --
def _stacked_plane_translation(m):
    """_plane_translation of every row of m (N x n x 2): the maps, N x 3 x 6."""
    N, n = m.shape[:2]
    mm = (m * m).sum(axis=2)
    S = np.zeros((N, 3, 3))
    S[:, 0, 0] = S[:, 1, 1] = n
    S[:, 0, 2] = S[:, 2, 0] = -m[:, :, 0].sum(axis=1)
    S[:, 1, 2] = S[:, 2, 1] = -m[:, :, 1].sum(axis=1)
    S[:, 2, 2] = mm.sum(axis=1)
    sums = np.swapaxes(np.concatenate([m, mm[:, :, None]], axis=2), 1, 2) @ _BODY_CENTRED     # N x 3 x 2
    a, b, c, d, e, f = (sums[:, i // 2, i % 2] for i in range(6))
    Q = np.zeros((N, 3, 6))
    Q[:, 0, 4], Q[:, 0, 5], Q[:, 1, 4], Q[:, 1, 5] = -a, -b, -c, -d
    Q[:, 2] = np.stack([-a, -b, -c, -d, e, f], axis=1)
    return np.linalg.solve(S, -Q)
