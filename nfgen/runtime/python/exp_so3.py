# requires:
"""exp([w]x) by Rodrigues' formula (the C runtime's exp_so3).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import math

import numpy as np

from nfgen.runtime.python.standalone import _SMALL_ANGLE  # noqa: F401

# -- pasted into generated modules from here --

def _exp_so3(w0, w1, w2):
    """exp([w]x) by Rodrigues' formula, its series where |w|^2 < _SMALL_ANGLE."""
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    if t2 < _SMALL_ANGLE:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    return np.array([[1.0 - b * (w1 * w1 + w2 * w2), -a * w2 + b * w0 * w1, a * w1 + b * w0 * w2],
                     [a * w2 + b * w0 * w1, 1.0 - b * (w0 * w0 + w2 * w2), -a * w0 + b * w1 * w2],
                     [-a * w1 + b * w0 * w2, a * w0 + b * w1 * w2, 1.0 - b * (w0 * w0 + w1 * w1)]])
