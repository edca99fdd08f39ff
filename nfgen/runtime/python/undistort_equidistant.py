# requires:
"""Undistortion of raw pixels under the equidistant (fisheye) lens model (the C runtime's
undistort_equidistant; the model is nfgen.lens.models').

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import math

# -- pasted into generated modules from here --

def _undistort_equidistant(u, v, camera, k4, theta_max, newton, step, tolerance):
    """The ideal pixel (u, v) of a raw one: Newton's method on theta (1 + k1 theta^2 + ... +
    k4 theta^8) = theta_d = |((u - cx) / fx, (v - cy) / fy)| from theta = theta_d, at most ``newton``
    steps, stopping once a step is below ``step``; the ideal point is tan(theta) / theta_d times the
    distorted one.  None unless the result's theta_d is within ``tolerance`` px of the raw one and
    0 <= theta <= theta_max (where the model is one-to-one)."""
    fx, fy, cx, cy = camera
    k1, k2, k3, k4_ = k4
    xd, yd = (u - cx) / fx, (v - cy) / fy
    theta_d = math.sqrt(xd * xd + yd * yd)
    theta = theta_d
    try:
        for _ in range(newton):
            t2 = theta * theta
            f = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4_)))) - theta_d
            d = f / (1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4_))))
            theta -= d
            if abs(d) <= step:
                break
        t2 = theta * theta
        f = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4_)))) - theta_d
    except (OverflowError, ZeroDivisionError):
        return None
    if not (abs(f) * max(abs(fx), abs(fy)) <= tolerance and 0.0 <= theta <= theta_max):
        return None
    scale = math.tan(theta) / theta_d if theta_d > 0.0 else 1.0
    return fx * xd * scale + cx, fy * yd * scale + cy
