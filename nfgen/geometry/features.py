"""Feature sets in body coordinates."""

from __future__ import annotations

import sympy as sp


def collinear_points(l: tuple[float, ...]) -> list[sp.Matrix]:
    """^b p_i = [l_i, 0, 1]^T, the homogeneous body coordinates of Section 4.1."""
    return [sp.Matrix([sp.Float(li), 0, 1]) for li in l]


def smallest_enclosing_circle(points) -> tuple[tuple[float, float], float]:
    """Centre p_c and radius rho of the smallest circle holding every point (footnote 9).

    Exact by enumeration: the smallest enclosing circle has two of the points on a diameter or
    three on its rim, so the smallest candidate that holds all points is it (N <= 32 here).
    """
    import itertools

    import numpy as np

    P = np.asarray(points, dtype=float)
    scale = float(np.ptp(P, axis=0).max()) or 1.0
    tol = 1e-12 * scale
    best = None

    def consider(centre, radius):
        nonlocal best
        if np.all(np.linalg.norm(P - centre, axis=1) <= radius + tol) and (best is None or radius < best[1]):
            best = (centre, radius)

    for a, b in itertools.combinations(P, 2):
        consider((a + b) / 2, float(np.linalg.norm(a - b)) / 2)
    for a, b, c in itertools.combinations(P, 3):
        d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
        if abs(d) < 1e-300:
            continue
        ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
        uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
        centre = np.array([ux, uy])
        consider(centre, float(np.linalg.norm(a - centre)))
    centre, radius = best
    return (float(centre[0]), float(centre[1])), float(radius)
