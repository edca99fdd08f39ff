# requires:
"""Undistortion of raw pixels under the equidistant (fisheye) lens model, row by row (the C
runtime's undistort_equidistant; the model is nfgen.lens.models').

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np

# -- pasted into generated modules from here --
def _undistort_equidistant(u, v, camera, k4, theta_max, newton, step, tolerance):
    """The ideal pixels of raw pixels (u, v) (arrays of one shape): Newton's method on
    theta (1 + k1 theta^2 + ... + k4 theta^8) = theta_d = |((u - cx) / fx, (v - cy) / fy)| from
    theta = theta_d, at most ``newton`` steps; the ideal point is tan(theta) / theta_d times the
    distorted one.  Returns (u, v, ok), ok where the result's theta_d is within ``tolerance`` px
    of the raw one and 0 <= theta <= theta_max (where the model is one-to-one); NaN elsewhere."""
    fx, fy, cx, cy = camera
    k1, k2, k3, k4_ = k4
    xd = (np.asarray(u, dtype=float) - cx) / fx
    yd = (np.asarray(v, dtype=float) - cy) / fy
    theta_d = np.sqrt(xd * xd + yd * yd)
    theta = theta_d.copy()
    moving = np.isfinite(theta)
    with np.errstate(all="ignore"):
        for _ in range(newton):
            if not moving.any():
                break
            t2 = theta * theta
            f = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4_)))) - theta_d
            df = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4_)))
            d = np.where(moving, f / df, 0.0)
            theta = theta - d
            moving &= ~(np.abs(d) <= step)
        t2 = theta * theta
        f = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4_)))) - theta_d
        ok = (np.abs(f) * max(abs(fx), abs(fy)) <= tolerance) & (theta >= 0.0) & (theta <= theta_max)
        scale = np.where(theta_d > 0.0, np.tan(theta) / np.where(theta_d > 0.0, theta_d, 1.0), 1.0)
    return np.where(ok, fx * xd * scale + cx, np.nan), np.where(ok, fy * yd * scale + cy, np.nan), ok
