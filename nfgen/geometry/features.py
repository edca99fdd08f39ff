"""Feature sets in body coordinates."""

from __future__ import annotations

import sympy as sp


def collinear_points(l: tuple[float, ...]) -> list[sp.Matrix]:
    """^b p_i = [l_i, 0, 1]^T, the homogeneous body coordinates of Section 4.1."""
    return [sp.Matrix([sp.Float(li), 0, 1]) for li in l]
