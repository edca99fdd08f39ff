# requires:
"""The two IPPE plane rotations of each homography (the C runtime's ippe).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np


# -- pasted into generated modules from here --
def _stacked_ippe(h):
    """_ippe of every homography h (N x 3 x 3): (the two rotations, N x 2 x 3 x 3; found)."""
    p, q = h[:, 0, 2], h[:, 1, 2]
    j00, j01 = h[:, 0, 0] - h[:, 2, 0] * p, h[:, 0, 1] - h[:, 2, 1] * p
    j10, j11 = h[:, 1, 0] - h[:, 2, 0] * q, h[:, 1, 1] - h[:, 2, 1] * q
    norm = np.sqrt(p * p + q * q + 1.0)
    dx, dy, dz = p / norm, q / norm, 1.0 / norm
    k = 1.0 / (1.0 + dz)
    rv = np.stack([1.0 - k * dx * dx, -k * dx * dy, dx, -k * dx * dy, 1.0 - k * dy * dy, dy, -dx, -dy, dz],
                  axis=1).reshape(-1, 3, 3)
    b00, b01 = rv[:, 0, 0] - p * rv[:, 2, 0], rv[:, 0, 1] - p * rv[:, 2, 1]
    b10, b11 = rv[:, 1, 0] - q * rv[:, 2, 0], rv[:, 1, 1] - q * rv[:, 2, 1]
    det = b00 * b11 - b01 * b10
    found = np.abs(det) > 0.0
    det = np.where(found, det, 1.0)
    a00, a01 = (b11 * j00 - b01 * j10) / det, (b11 * j01 - b01 * j11) / det
    a10, a11 = (b00 * j10 - b10 * j00) / det, (b00 * j11 - b10 * j01) / det
    s00, s01, s11 = a00 * a00 + a10 * a10, a00 * a01 + a10 * a11, a01 * a01 + a11 * a11
    gamma = np.sqrt(0.5 * (s00 + s11 + np.sqrt((s00 - s11) ** 2 + 4.0 * s01 * s01)))
    found &= gamma > 0.0
    gamma = np.where(found, gamma, 1.0)
    a00, a01, a10, a11 = a00 / gamma, a01 / gamma, a10 / gamma, a11 / gamma
    c0 = np.sqrt(np.maximum(0.0, 1.0 - a00 * a00 - a10 * a10))
    c1 = np.sqrt(np.maximum(0.0, 1.0 - a01 * a01 - a11 * a11))
    c1 = np.where(a00 * a01 + a10 * a11 > 0.0, -c1, c1)
    out = np.empty((len(h), 2, 3, 3))
    for i, sign in enumerate((1.0, -1.0)):
        z0, z1 = sign * c0, sign * c1
        block = np.stack([a00, a01, a10 * z1 - z0 * a11, a10, a11, z0 * a01 - a00 * z1, z0, z1, a00 * a11 - a10 * a01],
                         axis=1).reshape(-1, 3, 3)
        out[:, i] = rv @ block
    return out, found
