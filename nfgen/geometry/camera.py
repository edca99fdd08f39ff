"""Camera models pi: camera-frame points to image coordinates (Section 2.1)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class Pinhole1D:
    """Planar pinhole camera with unit focal length, eq. (16): pi(p) = p_1 / p_2.

    The optical axis is the camera y-axis; the FOV cone W_c is arctan(p_1/p_2) in
    (alpha_min, alpha_max), so the image edges are y_min = tan(alpha_min), y_max = tan(alpha_max).
    """

    alpha_min: float
    alpha_max: float

    @property
    def y_min(self) -> float:
        return math.tan(self.alpha_min)

    @property
    def y_max(self) -> float:
        return math.tan(self.alpha_max)

    def depth(self, p: sp.Matrix) -> sp.Expr:
        """Distance along the optical axis; the projection is defined where it is > 0."""
        return p[1]

    def project(self, p: sp.Matrix) -> sp.Expr:
        """Eq. (16)."""
        return p[0] / p[1]
