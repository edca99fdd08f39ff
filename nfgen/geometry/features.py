"""Feature sets in body coordinates."""

from __future__ import annotations

import sympy as sp

from nfgen import exact


def collinear_points(l: tuple[float, ...]) -> list[sp.Matrix]:
    """^b p_i = [l_i, 0, 1]^T, the homogeneous body coordinates of Section 4.1."""
    return [sp.Matrix([sp.Float(li), 0, 1]) for li in l]


def smallest_enclosing_circle(points) -> tuple[tuple[float, float], float]:
    """Centre p_c and radius rho of the smallest circle holding every point (footnote 9).

    Exact by enumeration: the smallest enclosing circle has two of the points on a diameter or
    three on its rim, so the smallest candidate that holds all points is it (N <= 32 here).  The
    candidates' centres and squared radii are rational in the points, so they are compared exactly
    (`exact`); the centre is rounded once and the radius is the square root of the exact squared
    radius, rounded once: both are printed into the generated code.
    """
    import itertools

    P = [tuple(exact.rational(v) for v in p) for p in points]
    best = None

    def squared(a, b):
        return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2

    def consider(centre, r2):
        nonlocal best
        if all(squared(p, centre) <= r2 for p in P) and (best is None or r2 < best[1]):
            best = (centre, r2)

    for a, b in itertools.combinations(P, 2):
        consider(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), squared(a, b) / 4)
    for a, b, c in itertools.combinations(P, 3):
        d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
        if d == 0:
            continue
        aa, bb, cc = (exact.dot(p, p) for p in (a, b, c))
        centre = ((aa * (b[1] - c[1]) + bb * (c[1] - a[1]) + cc * (a[1] - b[1])) / d,
                  (aa * (c[0] - b[0]) + bb * (a[0] - c[0]) + cc * (b[0] - a[0])) / d)
        consider(centre, squared(a, centre))
    centre, r2 = best
    return (float(centre[0]), float(centre[1])), exact.sqrt(r2)
