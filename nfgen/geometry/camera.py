"""Camera models pi: camera-frame points to image coordinates (Section 2.1)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen import exact
from nfgen.symbolic import constant_matrix


@dataclass(frozen=True)
class PlanarProjection:
    """Planar pinhole camera with unit focal length, eq. (16): pi(p) = p_1 / p_2.

    The optical axis is the camera y-axis; the FOV cone W_c is arctan(p_1/p_2) in
    (alpha_min, alpha_max), so the image edges are y_min = tan(alpha_min), y_max = tan(alpha_max).
    """

    alpha_min: float
    alpha_max: float

    @property
    def y_min(self) -> float:
        return exact.tan(self.alpha_min)

    @property
    def y_max(self) -> float:
        return exact.tan(self.alpha_max)

    def depth(self, p: sp.Matrix) -> sp.Expr:
        """Distance along the optical axis; the projection is defined where it is > 0."""
        return p[1]

    def project(self, p: sp.Matrix) -> sp.Expr:
        """Eq. (16)."""
        return p[0] / p[1]


@dataclass(frozen=True)
class PerspectiveProjection:
    """Perspective camera (10): pi(p) = gamma(A Pi p), with the intrinsic matrix A of (8).

    Row 3 of A is (0, 0, 1), so the depth of a camera-frame point p is p_3.
    """

    A: tuple[tuple[float, ...], ...]

    def matrix(self) -> sp.Matrix:
        return constant_matrix(self.A)

    def depth(self, p: sp.Matrix) -> sp.Expr:
        return p[2]

    def image_point(self, p: sp.Matrix) -> list[sp.Expr]:
        """A p without the division: the homogeneous image point (a_1, a_2, p_3)."""
        a = self.matrix() * sp.Matrix(p[:3])
        return [a[0], a[1]]

    def image_direction(self, p: sp.Matrix, v: sp.Matrix) -> list[sp.Expr]:
        """A vector along [D pi(p)] v, the image of the direction v at p (eq. (24)).

        D pi(p) v = (p_3 (A v)_{1,2} - (A p)_{1,2} v_3) / p_3^2; the positive factor 1/p_3^2 is
        dropped, since only the angle of this vector is used.
        """
        a = self.matrix() * sp.Matrix(p[:3])
        b = self.matrix() * sp.Matrix(v[:3])
        return [p[2] * b[0] - a[0] * v[2], p[2] * b[1] - a[1] * v[2]]
