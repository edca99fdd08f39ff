"""Elementary kinematics of the truth model, from the spec as docs/spec.md defines it: the
rotations about the frame axes and the elementary transforms (`rot_x` ... `trans_z`, and a
constant 4x4 "matrix" for a URDF origin), in numpy, batched."""

from __future__ import annotations

import numpy as np


def rotation(axis: str, a) -> np.ndarray:
    """The 3x3 rotation about the x, y or z axis by a radians (complex where a is, for complex steps)."""
    c, s = np.cos(a), np.sin(a)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    R = np.eye(3, dtype=complex if np.iscomplexobj(a) else float)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def elementary(kind: str, x) -> np.ndarray:
    """The 4x4 transform of `rot_x` ... `trans_z` by x; x may be a batch (B,), giving (B, 4, 4)."""
    if kind == "matrix":                       # a constant transform, given whole (a URDF origin)
        return np.asarray(x, dtype=float)
    x = np.asarray(x, dtype=float)
    H = np.zeros(x.shape + (4, 4))
    H[..., 0, 0] = H[..., 1, 1] = H[..., 2, 2] = H[..., 3, 3] = 1.0
    if kind.startswith("trans_"):
        H[..., "xyz".index(kind[-1]), 3] = x
        return H
    c, s = np.cos(x), np.sin(x)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[kind[-1]]
    H[..., i, i], H[..., i, j], H[..., j, i], H[..., j, j] = c, -s, s, c
    return H
