# requires:
"""The reprojection error of each row's pose and its Jacobian (the C runtime's reprojection).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _BODY  # noqa: F401

from nfgen.runtime.python.standalone import _A2, _E3, _MINUS_HAT_I, _ZERO_I  # noqa: F401

# -- pasted into generated modules from here --
def _stacked_reprojection(P, R, T):
    """_reprojection of every pose (R, T) (K x 3 x 3, K x 3) against the images P (K x n x 2):
    (cost, NaN where a point is behind the camera; the parts of its Gauss-Newton system)."""
    rb = _BODY @ np.swapaxes(R[:, :, :2], 1, 2)                 # R b_i, K x n x 3
    p = rb + T[:, None, :]
    z = p[:, :, 2]
    iz = 1.0 / z
    image = (p @ _A2.T) * iz[:, :, None]                         # K x n x 2
    r = (image - P).reshape(len(P), 2 * P.shape[1])
    cost = np.where(np.all(z > 0.0, axis=1), np.einsum("ki,ki->k", r, r), np.nan)
    return cost, (rb, iz, image, r)


def _stacked_jacobian(parts):
    """_jacobian of every row: K x 2n x 6."""
    rb, iz, image, r = parts
    K, n = iz.shape
    D = (_A2 - image[:, :, :, None] * _E3) * iz[:, :, None, None]       # K x n x 2 x 3
    return (D @ (rb @ _MINUS_HAT_I + _ZERO_I).reshape(K, n, 3, 6)).reshape(K, 2 * n, 6)
