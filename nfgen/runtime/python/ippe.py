# requires:
"""The two plane rotations a homography allows, by IPPE (the C runtime's ippe).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import math

import numpy as np

# -- pasted into generated modules from here --

def _ippe(h):
    """The two plane rotations the homography h allows, by Collins and Bartoli's infinitesimal
    plane-based pose (IPPE): at the body's centroid, imaged at v = (h_02, h_12), the homography's
    Jacobian J equals gamma [I | -v] R_v Rt, where R_v turns the optical axis onto the ray of v and
    Rt is the top-left 2x2 block of R_v^T R; Rt's third row follows up to one sign."""
    p, q = h[0][2], h[1][2]
    j00, j01 = h[0][0] - h[2][0] * p, h[0][1] - h[2][1] * p
    j10, j11 = h[1][0] - h[2][0] * q, h[1][1] - h[2][1] * q
    norm = math.sqrt(p * p + q * q + 1.0)
    dx, dy, dz = p / norm, q / norm, 1.0 / norm
    k = 1.0 / (1.0 + dz)
    rv = ((1.0 - k * dx * dx, -k * dx * dy, dx), (-k * dx * dy, 1.0 - k * dy * dy, dy), (-dx, -dy, dz))
    (rv00, rv01, _), (rv10, rv11, _), (rv20, rv21, _) = rv
    b00, b01 = rv00 - p * rv20, rv01 - p * rv21
    b10, b11 = rv10 - q * rv20, rv11 - q * rv21
    det = b00 * b11 - b01 * b10
    if not abs(det) > 0.0:
        return []
    a00, a01 = (b11 * j00 - b01 * j10) / det, (b11 * j01 - b01 * j11) / det
    a10, a11 = (b00 * j10 - b10 * j00) / det, (b00 * j11 - b10 * j01) / det
    s00, s01, s11 = a00 * a00 + a10 * a10, a00 * a01 + a10 * a11, a01 * a01 + a11 * a11
    gamma = math.sqrt(0.5 * (s00 + s11 + math.sqrt((s00 - s11) ** 2 + 4.0 * s01 * s01)))
    if not gamma > 0.0:
        return []
    a00, a01, a10, a11 = a00 / gamma, a01 / gamma, a10 / gamma, a11 / gamma
    c0 = math.sqrt(max(0.0, 1.0 - a00 * a00 - a10 * a10))
    c1 = math.sqrt(max(0.0, 1.0 - a01 * a01 - a11 * a11))
    if a00 * a01 + a10 * a11 > 0.0:
        c1 = -c1          # the columns of R_v^T R are orthogonal: c0 c1 = -(a00 a01 + a10 a11)
    out = []
    for z0, z1 in ((c0, c1), (-c0, -c1)):
        # R = R_v Rt, Rt = [[a00, a01, e02], [a10, a11, e12], [z0, z1, e22]], e = the cross product
        e02, e12, e22 = a10 * z1 - z0 * a11, z0 * a01 - a00 * z1, a00 * a11 - a10 * a01
        out.append(np.array([[u0 * a00 + u1 * a10 + u2 * z0, u0 * a01 + u1 * a11 + u2 * z1,
                              u0 * e02 + u1 * e12 + u2 * e22] for u0, u1, u2 in rv]))
    return out
