"""Elementary transforms as numbers: exactly (cos and sin rounded once, the rest in rationals:
`exact`) where the result is printed into generated code, as the camera's extrinsics are; with
numpy, vectorised over a grid of angles, where it only decides something about the spec."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from nfgen import exact


def exact_elementary(kind: str, x: float):
    """The 4x4 matrix of an elementary transform at x, its cos and sin rounded once (`exact`): the
    camera's extrinsics are printed into the generated code, so they are the same on every machine."""
    H = [[Fraction(int(i == j)) for j in range(4)] for i in range(4)]
    if kind.startswith("trans_"):
        H["xyz".index(kind[-1])][3] = exact.rational(x)
        return H
    c, s = exact.cos(x), exact.sin(x)
    i, j = {"rot_x": (1, 2), "rot_y": (2, 0), "rot_z": (0, 1)}[kind]
    H[i][i], H[i][j], H[j][i], H[j][j] = c, -s, s, c
    return H


def numeric_elementary(kind: str, x) -> np.ndarray:
    """The 4x4 matrix of an elementary transform at x, or a stack of them (shape x.shape + (4, 4))."""
    x = np.asarray(x, dtype=float)
    H = np.broadcast_to(np.eye(4), x.shape + (4, 4)).copy()
    if kind.startswith("trans_"):
        H[..., "xyz".index(kind[-1]), 3] = x
        return H
    c, s = np.cos(x), np.sin(x)
    i, j = {"rot_x": (1, 2), "rot_y": (2, 0), "rot_z": (0, 1)}[kind]
    H[..., i, i], H[..., i, j], H[..., j, i], H[..., j, j] = c, -s, s, c
    return H
