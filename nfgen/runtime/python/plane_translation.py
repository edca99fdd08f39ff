# requires: solve_spd
"""The translation that best aligns the body with the image rays, given R (the C runtime's
plane_translation).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _BODY_CENTRED  # noqa: F401
from nfgen.runtime.python.solve_spd import _solve_spd3

# -- pasted into generated modules from here --

def _plane_translation(m):
    """The translation t, as a function of the rotation R, that best aligns the centred body points
    x_i with the rays of m: least squares in the algebraic error [I | -m_i] (R x_i + t) = 0, that
    is S t = -sum C_i^T C_i R x_i with C_i = [I | -m_i], a 3 x 3 positive definite system (None
    where it is singular).  S is the same for every R and the right side linear in R's first two
    columns (the x_i sum to zero), so both are formed once."""
    M = np.empty((len(m), 3))
    M[:, :2] = m
    M[:, 2] = m[:, 0] * m[:, 0] + m[:, 1] * m[:, 1]
    (sx, sy, smm), ((a, b), (c, d), (e, f)) = M.sum(axis=0).tolist(), (M.T @ _BODY_CENTRED).tolist()
    n = float(len(m))
    S = [n, 0.0, -sx, 0.0, n, -sy, -sx, -sy, smm]

    def translation(R):
        (r00, r01, _), (r10, r11, _), (r20, r21, _) = R.tolist()
        return _solve_spd3(S, [a * r20 + b * r21, c * r20 + d * r21, a * r00 + b * r01 + c * r10 + d * r11 - e * r20
                               - f * r21], 0.0)
    return translation
