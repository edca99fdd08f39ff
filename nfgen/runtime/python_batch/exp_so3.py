# requires:
"""exp([w]x) of each row by Rodrigues' formula (the C runtime's exp_so3).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _SMALL_ANGLE  # noqa: F401

# -- pasted into generated modules from here --
def _stacked_exp_so3(w):
    """_exp_so3 of each row of w (K x 3): K x 3 x 3."""
    w0, w1, w2 = w[:, 0], w[:, 1], w[:, 2]
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    small = t2 < _SMALL_ANGLE
    t = np.sqrt(np.where(small, 1.0, t2))
    a = np.where(small, 1.0 - t2 / 6.0, np.sin(t) / t)
    b = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / np.where(small, 1.0, t2))
    return np.stack([1.0 - b * (w1 * w1 + w2 * w2), -a * w2 + b * w0 * w1, a * w1 + b * w0 * w2,
                     a * w2 + b * w0 * w1, 1.0 - b * (w0 * w0 + w2 * w2), -a * w0 + b * w1 * w2,
                     -a * w1 + b * w0 * w2, a * w0 + b * w1 * w2, 1.0 - b * (w0 * w0 + w1 * w1)],
                    axis=1).reshape(-1, 3, 3)
