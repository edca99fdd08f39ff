# requires:
"""Undistortion of raw pixels under the rational (and plumb_bob) lens model (the C runtime's
undistort_rational; the model is nfgen.lens.models').

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

# -- pasted into generated modules from here --

def _undistort_rational(u, v, camera, k8, r2_max, newton, step, tolerance):
    """The ideal pixel (u, v) of a raw one: Newton's method on distort(x, y) = ((u - cx) / fx,
    (v - cy) / fy) from that point, at most ``newton`` steps, each solving the 2 x 2 Jacobian,
    stopping once a step is below ``step``.  None unless the distortion of the result lands within
    ``tolerance`` px of the raw pixel and x^2 + y^2 <= r2_max (where the model is one-to-one)."""
    fx, fy, cx, cy = camera
    k1, k2, p1, p2, k3, k4, k5, k6 = k8
    xd, yd = (u - cx) / fx, (v - cy) / fy
    x, y = xd, yd
    try:
        for _ in range(newton):
            s = x * x + y * y
            num = 1.0 + s * (k1 + s * (k2 + s * k3))
            den = 1.0 + s * (k4 + s * (k5 + s * k6))
            a = num / den
            da = ((k1 + s * (2.0 * k2 + s * 3.0 * k3)) * den - num * (k4 + s * (2.0 * k5 + s * 3.0 * k6))) / (den * den)
            ex = x * a + 2.0 * p1 * x * y + p2 * (s + 2.0 * x * x) - xd
            ey = y * a + p1 * (s + 2.0 * y * y) + 2.0 * p2 * x * y - yd
            j11 = a + 2.0 * x * x * da + 2.0 * p1 * y + 6.0 * p2 * x
            j12 = 2.0 * x * y * da + 2.0 * p1 * x + 2.0 * p2 * y
            j22 = a + 2.0 * y * y * da + 6.0 * p1 * y + 2.0 * p2 * x
            det = j11 * j22 - j12 * j12
            dx, dy = (j22 * ex - j12 * ey) / det, (j11 * ey - j12 * ex) / det
            x, y = x - dx, y - dy
            if abs(dx) + abs(dy) <= step:
                break
        s = x * x + y * y
        a = (1.0 + s * (k1 + s * (k2 + s * k3))) / (1.0 + s * (k4 + s * (k5 + s * k6)))
        ex = fx * (x * a + 2.0 * p1 * x * y + p2 * (s + 2.0 * x * x) - xd)
        ey = fy * (y * a + p1 * (s + 2.0 * y * y) + 2.0 * p2 * x * y - yd)
    except (OverflowError, ZeroDivisionError):
        return None
    if not (abs(ex) <= tolerance and abs(ey) <= tolerance and s <= r2_max):
        return None
    return fx * x + cx, fy * y + cy
