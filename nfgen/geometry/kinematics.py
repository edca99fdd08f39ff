"""Forward kinematics: configuration coordinates to the body-to-camera transform ^cH_b."""

from __future__ import annotations

import sympy as sp

from nfgen.symbolic import constant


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


def value_expr(value, joints: dict) -> sp.Expr:
    """sign * joint + constant of a spec `Value`, as an expression."""
    expr = constant(value.constant)
    if value.joint is not None:
        expr = expr + (joints[value.joint] if value.sign > 0 else -joints[value.joint])
    return expr


def elementary(kind: str, x: sp.Expr) -> sp.Matrix:
    """The 4x4 homogeneous matrix of rot_x/rot_y/rot_z(x) or trans_x/trans_y/trans_z(x)."""
    if kind.startswith("trans_"):
        H = sp.eye(4)
        H["xyz".index(kind[-1]), 3] = x
        return H
    c, s = sp.cos(x), sp.sin(x)
    R = {
        "rot_x": [[1, 0, 0], [0, c, -s], [0, s, c]],
        "rot_y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
        "rot_z": [[c, -s, 0], [s, c, 0], [0, 0, 1]],
    }[kind]
    H = sp.eye(4)
    H[:3, :3] = sp.Matrix(R)
    return H


def chain_transform(transforms, joints: dict) -> sp.Matrix:
    """Product of elementary transforms, left to right (Section 4.2.1: ^wH_b(q))."""
    H = sp.eye(4)
    for t in transforms:
        H = H * elementary(t.kind, value_expr(t.value, joints))
    return H


def h1(T) -> sp.Matrix:
    """h1(T) of (31): the frame whose z-axis points along T and whose x-axis is e2 x T.

    e2 x T = (T_z, 0, -T_x) and T x (e2 x T) = (-T_x T_y, T_x^2 + T_z^2, -T_y T_z), of norm
    |T| sqrt(T_x^2 + T_z^2); defined wherever T is not along e2 (always when T_z > 0).
    """
    tx, ty, tz = T
    rxz = sp.sqrt(tx ** 2 + tz ** 2)
    norm = sp.sqrt(tx ** 2 + ty ** 2 + tz ** 2)
    H = sp.eye(4)
    H[:3, 0] = sp.Matrix([tz, 0, -tx]) / rxz
    H[:3, 1] = sp.Matrix([-tx * ty, tx ** 2 + tz ** 2, -ty * tz]) / (norm * rxz)
    H[:3, 2] = sp.Matrix([tx, ty, tz]) / norm
    H[:3, 3] = sp.Matrix([tx, ty, tz])
    return H


def h2(phi, psi, theta) -> sp.Matrix:
    """h2 of (31): the rotation R_x(phi) R_y(psi) R_z(theta)."""
    return elementary("rot_x", phi) * elementary("rot_y", psi) * elementary("rot_z", theta)
