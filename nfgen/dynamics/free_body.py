"""A free body's plant (se2, se3), in the camera frame (inertial: the camera is fixed).

The chart writes the pose as H = (R1(T) R2(e), T): for se3 R1 = h1(T) and R2 = R_x(phi) R_y(psi)
R_z(theta) of (31), for se2 R1 = I and R2 = R_z(theta) (Section 4.1, the body in the camera's
plane, z out of it).  The body angular velocity is then w_b = J_w qdot with J_w = [R2^T J1(T) |
E(e)], J1 the body rate of h1 per unit dT (a closed form in T) and E the Euler-angle rates
(w_b = R2^T w1 + w2, the rates of the two factors), and
the centre of mass c = T + R r_c moves with J_v = [I | 0] - R [r_c]x J_w.  So:

- M(q) = m J_v^T J_v + J_w^T I_b J_w, the body-frame inertia I_b constant;
- g(q) = -m J_v^T g;
- C(q, qdot) qdot = m J_v^T a_c + J_w^T (I_b dw_b + w_b x I_b w_b), with dw_b = d/dt (J_w qdot)
  and a_c = R (w_b x (w_b x r_c) + dw_b x r_c) at qddot = 0 (Euler's equations in the body frame).

A spatial body's frame is the one its pose q describes, at the centre p_c of the feature points;
the spec's centre of mass is in the points' own frame, shifted here by p_c.
"""

from __future__ import annotations

import sympy as sp

from nfgen.dynamics.plant import Named, Plant, body_inertia
from nfgen.geometry.kinematics import free_body_rate
from nfgen.geometry.images import FRAME_OFFSET
from nfgen.geometry.poses import h1_defined
from nfgen.symbolic import constant, matmul


def _skew(v) -> sp.Matrix:
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _chart(spec, geometry):
    """(T(q), R (the pose's own symbols for se3), the layer that binds them, J_w(q) in closed form,
    the body frame's offset p_c from the points' frame, the chart's conditions, and (R2, J1, E) of
    a spatial chart for the angular acceleration; None for the planar one)."""
    q = geometry.q
    if spec.configuration.kind == "se2":
        c, s = sp.cos(q[2]), sp.sin(q[2])
        R = sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        Jw = sp.Matrix([[0, 0, 0], [0, 0, 0], [0, 0, 1]])
        return sp.Matrix([q[0], q[1], 0]), R, (), Jw, sp.zeros(3, 1), (), None
    T = sp.Matrix(q[:3])
    Jw, parts = free_body_rate(q)
    # R from the pose's own named entries (the layer the camera map reads)
    H = {s: e for s, e in geometry.pose_bindings}
    pose = sp.Matrix(4, 4, geometry.pose)
    R = pose[:3, :3]
    layer = tuple((s, H[s]) for s in R if s in H)
    centre = sp.Matrix([constant(c) for c in FRAME_OFFSET[spec.features.kind](spec)] + [0])
    return T, R, layer, Jw, centre, tuple(h1_defined(q[:3])), parts


def free_body_plant(spec, geometry, qd) -> Plant:
    body = spec.dynamics.bodies[0]
    q = geometry.q
    nq = len(q)
    T, R, pose_layer, Jw_expr, centre, conditions, parts = _chart(spec, geometry)
    rc = sp.Matrix([constant(v) for v in body.com]) - centre
    named = Named()
    jw = sp.Matrix.hstack(*[named.vector(f"dyn_jw{k}", Jw_expr[:, k]) for k in range(nq)])
    Jv = T.jacobian(sp.Matrix(q)) - matmul(R, _skew(rc), jw)
    jv = sp.Matrix.hstack(*[named.vector(f"dyn_jv{k}", Jv[:, k]) for k in range(nq)])
    layer = named.layer()
    Ib = body_inertia(body.inertia)
    mass = constant(body.mass)
    M = mass * matmul(jv.T, jv) + matmul(jw.T, Ib, jw)
    gravity = (sp.Integer(0),) * nq
    if spec.dynamics.has_gravity:
        gravity = tuple(-mass * matmul(jv.T, sp.Matrix([constant(v) for v in spec.dynamics.gravity])))
    qdv = sp.Matrix(qd)
    w = named.vector("dyn_w", matmul(jw, qdv))
    alpha = sp.zeros(3, 1)          # a planar body's rate is theta-dot alone: no angular acceleration
    if parts is not None:
        # w_b = R2^T w1 + w2 with w1 = J1(T) Tdot, w2 = E(e) edot; at qddot = 0
        # dw_b = R2^T dw1 - w2 x (R2^T w1) + dE edot, dw1 = dJ1 Tdot (d/dt R2^T = -[w2]x R2^T)
        R2, J1, E = parts
        Td, ed = qdv[:3, :], qdv[3:, :]
        w1 = named.vector("dyn_w1", J1 * Td)
        dw1 = named.vector("dyn_dw1", sum(((J1 * Td).diff(q[i]) * qd[i] for i in range(3)), sp.zeros(3, 1)))
        w2 = named.vector("dyn_w2", E * ed)
        de = sum(((E * ed).diff(q[3 + i]) * qd[3 + i] for i in range(3)), sp.zeros(3, 1))
        alpha = named.vector("dyn_alpha", R2.T * dw1 - w2.cross(R2.T * w1) + de)
    a_c = named.vector("dyn_acc", R * (w.cross(w.cross(rc)) + alpha.cross(rc)))
    coriolis = mass * matmul(jv.T, a_c) + matmul(jw.T, matmul(Ib, alpha) + w.cross(matmul(Ib, w)))
    return Plant(qd=tuple(qd), layers=(pose_layer, layer), mass_layers=(), mass_matrix=M, gravity_layers=(),
                 gravity=tuple(gravity), velocity_layers=(named.layer(),), coriolis=tuple(coriolis),
                 conditions=conditions, reflected=(0.0,) * nq, viscous=(0.0,) * nq)
