"""Forward kinematics: configuration coordinates to the body-to-camera transform ^cH_b."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen import exact
from nfgen.symbolic import constant, matmul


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


def _cos_sin(x: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """cos and sin of an angle; a constant multiple of pi/2 (as a DH table writes 1.5707963267948966)
    gets exact 0 and +-1, so no 6e-17 terms reach the generated code."""
    if x.is_number and (quarter := exact.quarter_turns(float(x))) is not None:
        return [sp.Integer(v) for v in ((1, 0), (0, 1), (-1, 0), (0, -1))[quarter % 4]]
    return sp.cos(x), sp.sin(x)


def elementary(kind: str, x: sp.Expr) -> sp.Matrix:
    """The 4x4 homogeneous matrix of rot_x/rot_y/rot_z(x) or trans_x/trans_y/trans_z(x)."""
    if kind.startswith("trans_"):
        H = sp.eye(4)
        H["xyz".index(kind[-1]), 3] = x
        return H
    c, s = _cos_sin(x)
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
        H = matmul(H, elementary(t.kind, value_expr(t.value, joints)))
    return H


@dataclass(frozen=True)
class JointAxis:
    """A joint of a chain as the camera sees it: the frame just before its elementary transform
    (rotation ``R`` and origin ``p``, in camera coordinates) and which axis of that frame it
    turns about (``rot_*``) or slides along (``trans_*``); ``sign`` is the joint's sign in the spec."""

    joint: sp.Symbol
    sign: float
    kind: str
    R: sp.Matrix
    p: sp.Matrix

    @property
    def axis(self) -> sp.Matrix:
        return self.R[:, "xyz".index(self.kind[-1])]


def chain_frames(left: sp.Matrix, transforms, joints: dict, prefix: str = "frame"):
    """``left`` times the chain, with the frame before each joint named (Section 5.3: h(q) for an arm).

    Returns (bindings, H, axes): the non-constant entries of the cumulative frame just before
    joint k become intermediates ``frame{k}_{ij}``, so a long chain is a sequence of small
    products; ``axes`` describe each joint for `pose_derivatives`.
    """
    H = left
    bindings, axes = [], []
    for t in transforms:
        if t.value.joint is not None:
            named = sp.Matrix(H)
            for i in range(3):
                for j in range(4):
                    if not H[i, j].is_number:
                        sym = sp.Symbol(f"{prefix}{len(axes) + 1}_{i}{j}", real=True)
                        bindings.append((sym, H[i, j]))
                        named[i, j] = sym
            H = named
            axes.append(JointAxis(joints[t.value.joint], t.value.sign, t.kind, H[:3, :3], H[:3, 3]))
        H = matmul(H, elementary(t.kind, value_expr(t.value, joints)))
    return tuple(bindings), H, tuple(axes)


def pose_derivatives(H: sp.Matrix, axes, q) -> dict[sp.Symbol, sp.Matrix]:
    """dH/dq of a chain pose H (4x4 of symbols), by the geometric Jacobian.

    For H = H_prev E(q_k) H_rest with E a rotation about the axis w = R_prev e of the frame at
    p = T_prev: dR/dq_k = [w]x R and dT/dq_k = w x (T - p); for a translation along w,
    dR/dq_k = 0 and dT/dq_k = w.  Each column costs a few cross products, where differentiating
    the expanded product would cost one product rule per link and entry.
    """
    R, T = H[:3, :3], H[:3, 3]
    rows = {H[i, j]: sp.zeros(1, len(q)) for i in range(3) for j in range(4) if isinstance(H[i, j], sp.Symbol)}
    for ax in axes:
        k = list(q).index(ax.joint)
        w = ax.axis
        if ax.kind.startswith("rot_"):
            columns = [w.cross(R[:, j]) for j in range(3)] + [w.cross(T - ax.p)]
        else:
            columns = [sp.zeros(3, 1)] * 3 + [w]
        for j in range(4):
            for i in range(3):
                if H[i, j] in rows:
                    rows[H[i, j]][k] += constant(ax.sign) * columns[j][i]
    return rows


@dataclass(frozen=True)
class BodyJacobian:
    """The body Jacobian J_b (6 x nq, rows v then w) of a chain pose ``H`` whose joints are
    ``axes`` (from `chain_frames`, in the frame H is written in): w_b = R^T w_k, v_b = R^T (w_k x
    (T - p_k)) for a revolute joint, w_b = 0, v_b = R^T w_k for a prismatic one.  It is the same
    in any fixed frame, (C W)^-1 d(C W) = W^-1 dW, so the camera frame serves."""

    H: sp.Matrix
    axes: tuple
    q: tuple

    @property
    def matrix(self) -> sp.Matrix:
        R, T = self.H[:3, :3], self.H[:3, 3]
        J = sp.zeros(6, len(self.q))
        for ax in self.axes:
            k = list(self.q).index(ax.joint)
            w = ax.axis
            if ax.kind.startswith("rot_"):
                v_b, w_b = R.T * w.cross(T - ax.p), R.T * w
            else:
                v_b, w_b = R.T * w, sp.zeros(3, 1)
            J[:3, k] += constant(ax.sign) * v_b
            J[3:, k] += constant(ax.sign) * w_b
        return J

    def transpose_times(self, xi: sp.Matrix) -> sp.Matrix:
        """J_b^T xi for a body-frame covector xi = (f_b, tau_b), without forming J_b: the wrench
        (R f_b, R tau_b) in the frame H is written in, projected on each joint (`_projected`)."""
        R = self.H[:3, :3]
        return self._projected(matmul(R, xi[:3, :]), matmul(R, xi[3:, :]))

    def projected(self, wrench: sp.Matrix) -> sp.Matrix:
        """J_s^T (f, tau): a wrench in the frame H and the joint axes are written in (`pose_wrench`)
        projected on each joint, with no rotation to the body frame and back."""
        return self._projected(wrench[:3, :], wrench[3:, :])

    def _projected(self, f: sp.Matrix, tau: sp.Matrix) -> sp.Matrix:
        """Each joint's share of the wrench (f, tau about T): w_k . ((T - p_k) x f + tau) for a
        revolute joint, w_k . f for a prismatic one (times its sign in the spec), each entry
        built as one sum of its products (SymPy's Matrix cross and dot re-flatten each partial
        sum: a tenth of a second for the PUMA's three pull-backs)."""
        T = self.H[:3, 3]
        out = [sp.Integer(0)] * len(self.q)
        for ax in self.axes:
            k = list(self.q).index(ax.joint)
            w, moment = ax.axis, f
            if ax.kind.startswith("rot_"):
                d = [T[i] - ax.p[i] for i in range(3)]
                moment = [sp.Add(d[b] * f[c], -(d[c] * f[b]), tau[a]) for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1))]
            entry = sp.Add(*(w[a] * moment[a] for a in range(3) if w[a] != 0))
            out[k] += entry if ax.sign == 1 else constant(ax.sign) * entry
        return sp.Matrix(out)


def pose_wrench(H: sp.Matrix, C: sp.Matrix) -> tuple[sp.Matrix, sp.Matrix]:
    """(f, tau): the force and the moment about T that a covector ``C`` on the entries of H (3 x
    4, the partial derivatives in R and T) is.  A joint turning about w through p moves the pose
    by dR = [w]x R, dT = w x (T - p), so C's rate is sum_c C_c . (w x R_c) + C_T . (w x (T - p))
    = w . (sum_c R_c x C_c + (T - p) x C_T): f = C_T and tau = sum_c R_c x C_c (R_c, C_c the
    columns of R and of C's rotation part)."""
    R = H[:3, :3]
    tau = sp.zeros(3, 1)
    for c in range(3):
        tau += R[:, c].cross(C[:, c])
    return C[:, 3], tau


def body_jacobian(transforms, joints: dict, q, prefix: str = "link"):
    """The chain's world pose W = ^wH_b(q) and its body Jacobian J_b (6 x nq, rows v then w).

    J_b maps joint rates to the body twist xi = (v, w) with dW = W [xi]^ (Section 5.3: "Dh maps
    from the robot joint space to the body screw axis"); it does not depend on a constant left
    factor such as the extrinsics.  Returns (bindings, W as a 4x4 of symbols and constants, J_b).
    """
    frames, W_expr, axes = chain_frames(sp.eye(4), transforms, joints, prefix)
    W = sp.Matrix(W_expr)
    bindings = list(frames)
    for i in range(3):
        for j in range(4):
            if not W_expr[i, j].is_number:
                W[i, j] = sp.Symbol(f"W{i}{j}", real=True)
                bindings.append((W[i, j], W_expr[i, j]))
    return tuple(bindings), W, BodyJacobian(W, axes, tuple(q))


def body_twist_derivatives(H: sp.Matrix) -> dict[sp.Symbol, sp.Matrix]:
    """d H / d xi at xi = 0 for H exp([xi]^), xi = (v, w): dT = R v, dR = R [w]x (rows over xi)."""
    R, e = H[:3, :3], sp.eye(3)
    rows = {}
    for a in range(3):
        rows[H[a, 3]] = sp.Matrix([[R[a, j] for j in range(3)] + [0, 0, 0]])
        for c in range(3):
            # (R [e_j]x)[a, c] = R[a, :] (e_j x e_c)
            rows[H[a, c]] = sp.Matrix([[0, 0, 0] + [(R[a, :] * e[:, j].cross(e[:, c]))[0] for j in range(3)]])
    return rows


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
    return matmul(elementary("rot_x", phi), elementary("rot_y", psi), elementary("rot_z", theta))


def h1_body_rate(T) -> sp.Matrix:
    """J1(T): the body angular velocity of h1 (31) per unit dT, vee(R1^T dR1/dT_k) in column k.

    With R1 = [a b c], c = T/n, a = (T_z, 0, -T_x)/r and b = c x a (n = |T|, r = |(T_x, T_z)|),
    the rates are w_x = c.db = -b.dc, w_y = a.dc, w_z = b.da, and dc = (I - c c^T) dT / n, while
    da is (dT_z, 0, -dT_x)/r plus a multiple of a (b is orthogonal to a and c): so

        J1 = [[T_x T_y / (r n^2), -r / n^2, T_y T_z / (r n^2)],
              [T_z / (r n),        0,       -T_x / (r n)],
              [T_y T_z / (r^2 n),  0,       -T_x T_y / (r^2 n)]],

    the closed form that simplifying vee(R1^T dR1) reaches only in part (and in a second).
    """
    tx, ty, tz = T
    r = sp.sqrt(tx ** 2 + tz ** 2)
    n = sp.sqrt(tx ** 2 + ty ** 2 + tz ** 2)
    return sp.Matrix([[tx * ty / (r * n ** 2), -r / n ** 2, ty * tz / (r * n ** 2)],
                      [tz / (r * n), 0, -tx / (r * n)],
                      [ty * tz / (r ** 2 * n), 0, -tx * ty / (r ** 2 * n)]])


def h2_body_rate(phi, psi, theta) -> sp.Matrix:
    """E: the body angular velocity of h2 = R_x(phi) R_y(psi) R_z(theta) per unit rate of
    (phi, psi, theta), [R_z^T R_y^T e_1 | R_z^T e_2 | e_3] (each factor's axis seen from the body)."""
    Ry, Rz = elementary("rot_y", psi)[:3, :3], elementary("rot_z", theta)[:3, :3]
    return sp.Matrix.hstack(matmul(Rz.T, Ry.T, sp.Matrix([1, 0, 0])), matmul(Rz.T, sp.Matrix([0, 1, 0])),
                            sp.Matrix([0, 0, 1]))


def free_body_rate(q) -> tuple[sp.Matrix, tuple[sp.Matrix, sp.Matrix, sp.Matrix]]:
    """J_w = [h2^T J1(T) | E(phi, psi)], the body angular velocity of the chart (31) per unit dq
    (`h1_body_rate`, `h2_body_rate`), and its parts (R2 = h2, J1, E), which the plant's angular
    acceleration reads."""
    q = list(q)
    J1, R2, E = h1_body_rate(sp.Matrix(q[:3])), h2(*q[3:])[:3, :3], h2_body_rate(*q[3:])
    return sp.Matrix.hstack(matmul(R2.T, J1), E), (R2, J1, E)


def free_pose_derivatives(H: sp.Matrix, q, bindings) -> dict[sp.Symbol, sp.Matrix]:
    """dH/dq of the free body's chart H = (h1(T) h2(phi, psi, theta), T) of (31), H 4x4 of symbols
    with ``bindings`` their definitions in q (the translation's rows are their derivatives).

    With the body angular velocity J_w per unit dq (`free_body_rate`), dR/dq_k = R [J_w e_k]x,
    whose column j is R (J_w e_k x e_j), and dT/dq = [I | 0]: the rotation's entries move by
    products of R's own (named) entries, where differentiating h1(T) h2 entry by entry gives long
    expressions in q (and took half a second)."""
    q = list(q)
    definitions = dict(bindings)
    R = H[:3, :3]
    Jw, _ = free_body_rate(q)
    e = sp.eye(3)
    rows = {}
    for i in range(3):
        for j in range(4):
            if not isinstance(H[i, j], sp.Symbol):
                continue
            if j == 3:
                rows[H[i, j]] = sp.Matrix([[definitions[H[i, j]].diff(x) for x in q]])
            else:
                rows[H[i, j]] = sp.Matrix([[sp.Add(*[R[i, l] * c for l, c in enumerate(Jw[:, k].cross(e[:, j]))])
                                            for k in range(len(q))]])
    return rows
