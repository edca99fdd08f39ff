"""OpenCV's lens models on normalised image points (x, y) = (X/Z, Y/Z), as `cv::projectPoints`
and `cv::fisheye::projectPoints` apply them; the pixel is then (fx x_d + cx, fy y_d + cy).

- ``plumb_bob`` (ROS; Kalibr's ``radtan``; OpenCV's 4 or 5 coefficients): (k1, k2, p1, p2, k3),
  x_d = x a(r^2) + 2 p1 x y + p2 (r^2 + 2 x^2), y_d = y a(r^2) + p1 (r^2 + 2 y^2) + 2 p2 x y
  with a = 1 + k1 r^2 + k2 r^4 + k3 r^6.
- ``rational_polynomial`` (OpenCV's 8): (k1, k2, p1, p2, k3, k4, k5, k6), the same with
  a = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6).
- ``equidistant`` (OpenCV's fisheye, Kalibr's and ROS's ``equidistant``): (k1, k2, k3, k4),
  theta = atan(r), theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
  (x_d, y_d) = (theta_d / r) (x, y).

Every function works elementwise on floats or numpy arrays with + - * / and sqrt only (IEEE,
correctly rounded, so the same on every machine), except the equidistant model's atan/tan,
which `atan`/`tan` arguments let a caller take from `nfgen.exact` where a number is printed.
"""

from __future__ import annotations

import math

import numpy as np

#: The models, with their coefficients in OpenCV's order.
COEFFICIENTS = {
    "plumb_bob": ("k1", "k2", "p1", "p2", "k3"),
    "rational_polynomial": ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"),
    "equidistant": ("k1", "k2", "k3", "k4"),
}


def rational8(model: str, k) -> tuple[float, ...]:
    """plumb_bob's or rational_polynomial's coefficients as the eight of the rational model."""
    k = tuple(float(v) for v in k)
    return k + (0.0,) * (8 - len(k)) if model == "plumb_bob" else k


def radial_factor(k8, s):
    """a(s) of the rational model at s = r^2, and its derivative da/ds."""
    k1, k2, _, _, k3, k4, k5, k6 = k8
    num = 1.0 + s * (k1 + s * (k2 + s * k3))
    den = 1.0 + s * (k4 + s * (k5 + s * k6))
    dnum = k1 + s * (2.0 * k2 + s * 3.0 * k3)
    dden = k4 + s * (2.0 * k5 + s * 3.0 * k6)
    return num / den, (dnum * den - num * dden) / (den * den)


def distort_rational(k8, x, y):
    """(x_d, y_d) and the Jacobian entries (j11, j12, j22) (j21 = j12) of the rational model."""
    _, _, p1, p2 = k8[:4]
    s = x * x + y * y
    a, da = radial_factor(k8, s)
    xd = x * a + 2.0 * p1 * x * y + p2 * (s + 2.0 * x * x)
    yd = y * a + p1 * (s + 2.0 * y * y) + 2.0 * p2 * x * y
    j11 = a + 2.0 * x * x * da + 2.0 * p1 * y + 6.0 * p2 * x
    j12 = 2.0 * x * y * da + 2.0 * p1 * x + 2.0 * p2 * y
    j22 = a + 2.0 * y * y * da + 6.0 * p1 * y + 2.0 * p2 * x
    return xd, yd, j11, j12, j22


def theta_distorted(k4, theta):
    """theta_d(theta) of the equidistant model and its derivative."""
    k1, k2, k3, k4_ = k4
    t2 = theta * theta
    poly = 1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4_)))
    dpoly = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4_)))
    return theta * poly, dpoly


def distort(model: str, k, x, y, atan=None):
    """(x_d, y_d): the distorted normalised point of the ideal one (x, y)."""
    if model == "equidistant":
        atan = atan or (np.arctan if isinstance(x, np.ndarray) else math.atan)
        r = (x * x + y * y) ** 0.5
        theta = atan(r)
        td, _ = theta_distorted(k, theta)
        if isinstance(r, np.ndarray):
            scale = np.where(r > 0, td / np.where(r > 0, r, 1.0), 1.0)
        else:
            scale = td / r if r > 0 else 1.0
        return x * scale, y * scale
    xd, yd, _, _, _ = distort_rational(rational8(model, k), x, y)
    return xd, yd


def radial_slope(model: str, k, r):
    """d r_d / d r of the radial part at ideal radius r (the tangential terms aside): the model
    is one-to-one on a disk where this stays positive (`ideal_box.check_monotone`)."""
    if model == "equidistant":
        theta = np.arctan(r) if isinstance(r, np.ndarray) else math.atan(r)
        td, dtd = theta_distorted(k, theta)
        return dtd           # d theta_d / d theta; theta is increasing in r
    a, da = radial_factor(rational8(model, k), r * r)
    return a + 2.0 * r * r * da
