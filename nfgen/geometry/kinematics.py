"""Forward kinematics: configuration coordinates to the body-to-camera transform ^cH_b."""

from __future__ import annotations

import sympy as sp


def se2_pose(q: sp.Matrix) -> sp.Matrix:
    """psi(q) of Section 4.1: the homogeneous matrix of (T_x, T_y, theta) in SE(2)."""
    tx, ty, th = q
    return sp.Matrix([
        [sp.cos(th), -sp.sin(th), tx],
        [sp.sin(th), sp.cos(th), ty],
        [0, 0, 1],
    ])


def se2_facing(q: sp.Matrix) -> sp.Expr:
    """v(H) = T_y cos(theta) - T_x sin(theta) of Section 4.1.1: > 0 iff the features face the camera.

    It is the camera-frame position dotted with the body y-axis, which points "into" the body.
    """
    tx, ty, th = q
    return ty * sp.cos(th) - tx * sp.sin(th)
