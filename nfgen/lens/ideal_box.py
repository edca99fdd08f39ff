"""The rectangle of the ideal image whose distorted image lies inside the sensor (issue 34).

The model space's image box I (Section 4.2.2: its edges and collars make the visibility
obstacle) is a rectangle of the ideal (pinhole) image, but "in view" must hold on the physical
sensor.  Let S be the sensor's rectangle of raw pixels and d the lens's map from ideal to raw
pixels, one-to-one on a disk holding d^-1(S).  Then d^-1(S) is a disk bounded by the preimages of
S's four edges.  The box [u_min, u_max] x [v_min, v_max] with u_min the largest u on the
preimage of S's left edge (and alike for the three others) meets none of the four preimage
curves in its interior, and holds the principal point, so it lies inside d^-1(S): its
distorted image is inside S.  This is the box nfgen computes, by undistorting each edge of S
every 1/8 px, refining each extremum by golden section, and moving every side inward by
`MARGIN` px, rounded inward to 1e-6 px.  It then checks (`check_box`) the radial map monotone
out to the farthest preimage point and the distortion of the box's boundary, every 1/64 px,
inside S: the same test that tests/test_lens.py repeats independently with OpenCV.

(OpenCV's getOptimalNewCameraMatrix with alpha = 0 answers a similar question from a 9 x 9
grid of points; its rectangle leaks out of the sensor by up to 1.5e-3 px.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from nfgen import exact
from nfgen.lens.models import distort, radial_slope, rational8
from nfgen.runtime import python_routine
from nfgen.runtime.settings import LENS

#: Pixels each side of the box is moved inward after its extremum is found.
MARGIN = 1e-4
#: Spacing of the samples of the sensor's edges [px], and of the box's boundary in the check.
EDGE_STEP, CHECK_STEP = 1 / 8, 1 / 64
#: The disk where the model is checked one-to-one reaches this much beyond the farthest point used.
REACH = 1.02


class LensError(ValueError):
    """The lens model cannot serve this sensor (it folds over inside it, or an edge cannot be
    undistorted); the message says where."""


@dataclass(frozen=True)
class IdealBox:
    """``box`` (u_min, v_min, u_max, v_max) of the ideal image; ``bound`` the radius (r^2 of the
    normalised ideal point for the rational models, theta for the equidistant one) up to which
    the model was checked one-to-one: the generated undistortion refuses points beyond it."""

    box: tuple[float, float, float, float]
    bound: float


def camera_of(A) -> tuple[float, float, float, float]:
    return float(A[0][0]), float(A[1][1]), float(A[0][2]), float(A[1][2])


def undistort(model: str, k, camera, u, v, bound: float):
    """The runtime's undistortion (python-batch form) of raw pixels, for any of the models."""
    if model == "equidistant":
        return python_routine("python_batch", "undistort_equidistant")(u, v, camera, tuple(k), bound, LENS.newton,
                                                                      LENS.step, LENS.tolerance)
    return python_routine("python_batch", "undistort_rational")(u, v, camera, rational8(model, k), bound, LENS.newton,
                                                               LENS.step, LENS.tolerance)


def distort_pixels(model: str, k, camera, u, v):
    fx, fy, cx, cy = camera
    xd, yd = distort(model, k, (np.asarray(u, dtype=float) - cx) / fx, (np.asarray(v, dtype=float) - cy) / fy)
    return fx * xd + cx, fy * yd + cy


def ideal_image_box(A, model: str, k, sensor_box) -> IdealBox:
    """The box above for the camera matrix A, the lens (model, k) and the raw rectangle
    ``sensor_box`` (u0, v0, u1, v1); LensError where the lens cannot serve it."""
    camera = camera_of(A)
    u0, v0, u1, v1 = (float(b) for b in sensor_box)
    loose = math.pi / 2 * (1 - 1e-9) if model == "equidistant" else math.inf
    edges = {   # side -> (fixed coordinate, along which axis, the extremum wanted)
        "left": (("u", u0), (v0, v1), max), "right": (("u", u1), (v0, v1), min),
        "top": (("v", v0), (u0, u1), max), "bottom": (("v", v1), (u0, u1), min),
    }
    sides, farthest = {}, 0.0
    for side, ((axis, fixed), (lo, hi), best) in edges.items():
        n = max(2, int(math.ceil((hi - lo) / EDGE_STEP)) + 1)
        t = np.linspace(lo, hi, n)
        u, v = (np.full(n, fixed), t) if axis == "u" else (t, np.full(n, fixed))
        iu, iv, ok = undistort(model, k, camera, u, v, loose)
        if not ok.all():
            i = int(np.argmin(ok))
            raise LensError(f"the lens model cannot be undistorted at the sensor's {side} edge, pixel "
                            f"({u[i]:.2f}, {v[i]:.2f}): its polynomial folds over before reaching there")
        coord = iu if axis == "u" else iv
        i = int(np.argmax(coord) if best is max else np.argmin(coord))
        value = _refine(model, k, camera, axis, fixed, t, i, best, loose)
        sides[side] = value
        farthest = max(farthest, float(np.max(_reach(model, camera, iu, iv))))
    box = (_inward(sides["left"] + MARGIN, up=True), _inward(sides["top"] + MARGIN, up=True),
           _inward(sides["right"] - MARGIN, up=False), _inward(sides["bottom"] - MARGIN, up=False))
    if not (box[0] < camera[2] < box[2] and box[1] < camera[3] < box[3]):
        raise LensError(f"the ideal image box {box} does not hold the principal point ({camera[2]}, {camera[3]})")
    corners = np.array([[box[0], box[1]], [box[2], box[1]], [box[0], box[3]], [box[2], box[3]]])
    farthest = max(farthest, float(np.max(_reach(model, camera, corners[:, 0], corners[:, 1]))))
    bound = _checked_bound(model, k, farthest)
    check_box(model, k, camera, box, sensor_box)
    return IdealBox(box=box, bound=bound)


def _reach(model, camera, u, v):
    """How far ideal pixels are from the axis: r^2 of the normalised point (+ - * / only, so the
    same bits on every machine; the equidistant bound takes its angle from the largest, exactly)."""
    fx, fy, cx, cy = camera
    x, y = (np.asarray(u) - cx) / fx, (np.asarray(v) - cy) / fy
    return x * x + y * y


def _refine(model, k, camera, axis, fixed, t, i, best, loose) -> float:
    """The extremum of the preimage coordinate along one edge, by golden section on the bracket
    of the best sample (the coordinate is smooth along the edge)."""
    lo, hi = t[max(i - 1, 0)], t[min(i + 1, len(t) - 1)]

    def coordinate(s):
        u, v = (np.array([fixed]), np.array([s])) if axis == "u" else (np.array([s]), np.array([fixed]))
        iu, iv, _ = undistort(model, k, camera, u, v, loose)
        value = float((iu if axis == "u" else iv)[0])
        return value if best is min else -value

    g = (math.sqrt(5) - 1) / 2
    a, b = float(lo), float(hi)
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = coordinate(c), coordinate(d)
    for _ in range(60):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = coordinate(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = coordinate(d)
    found = min(fc, fd, coordinate(float(t[i])), coordinate(float(lo)), coordinate(float(hi)))
    return found if best is min else -found


def _inward(x: float, up: bool) -> float:
    """x rounded to 1e-6 px, towards the box's inside (exactly: Fraction of the double)."""
    scaled = Fraction(x) * 1_000_000
    n = math.ceil(scaled) if up else math.floor(scaled)
    return float(Fraction(n, 1_000_000))


def _up(x: float) -> float:
    """x rounded up to 1e-12 (exactly): the printed bound does not carry the last bits of the
    search's arithmetic (an equidistant lens's tan comes from numpy, whose vector units may differ
    from machine to machine in the last place)."""
    return float(Fraction(math.ceil(Fraction(x) * 10 ** 12), 10 ** 12))


def _checked_bound(model: str, k, farthest: float) -> float:
    """The reach REACH beyond the farthest point used (``farthest`` its r^2), with the radial map checked increasing
    (d r_d / d r > 0) on 20,000 radii up to it; LensError where it folds."""
    if model == "equidistant":       # theta = atan(r), correctly rounded (`exact.atan`), then the reach
        bound = _up(min(exact.atan(math.sqrt(farthest)) * REACH, math.pi / 2 * (1 - 1e-9)))
        radius = math.tan(bound)
    else:
        bound = _up(farthest * REACH ** 2)
        radius = math.sqrt(bound)
    r = np.linspace(0.0, radius, 20_001)
    slope = radial_slope(model, k, r)
    if not np.all(slope > 0):
        i = int(np.argmin(slope > 0))
        raise LensError(f"the radial distortion folds over at normalised radius {r[i]:.4g} (d r_d / d r = "
                        f"{slope[i]:.3g}), inside the part of the image the sensor sees: the calibration's "
                        "polynomial is not valid there")
    return float(bound)


def check_box(model: str, k, camera, box, sensor_box) -> None:
    """The distortion of the box's boundary, every CHECK_STEP px, lies inside ``sensor_box``."""
    u0, v0, u1, v1 = box
    pts = []
    for a, b, fixed, axis in ((u0, u1, v0, "v"), (u0, u1, v1, "v"), (v0, v1, u0, "u"), (v0, v1, u1, "u")):
        t = np.linspace(a, b, max(2, int(math.ceil((b - a) / CHECK_STEP)) + 1))
        pts.append(np.stack([np.full_like(t, fixed), t], 1) if axis == "u" else np.stack([t, np.full_like(t, fixed)], 1))
    p = np.concatenate(pts)
    du, dv = distort_pixels(model, k, camera, p[:, 0], p[:, 1])
    s0, t0, s1, t1 = sensor_box
    outside = ~((du >= s0) & (du <= s1) & (dv >= t0) & (dv <= t1))
    if outside.any():
        i = int(np.argmax(outside))
        raise LensError(f"internal: the ideal box's point ({p[i, 0]:.4f}, {p[i, 1]:.4f}) distorts to "
                        f"({du[i]:.6f}, {dv[i]:.6f}), outside the sensor {tuple(sensor_box)}")
