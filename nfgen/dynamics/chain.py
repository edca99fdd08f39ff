"""A chain's plant, in the world frame (inertial: the base is fixed).

Each joint k turns about (or slides along) the axis w_k through p_k of the frame before it
(`kinematics.chain_frames`, with the frames named); link k, the body it moves, carries its
frame at the end of the joint's spec entry (a DH row's end, as Corke's tables give the
parameters), so its centre of mass c_k and world inertia R_k I_k R_k^T follow.

- M(q) by the composite-rigid-body algorithm (Featherstone, Rigid Body Dynamics Algorithms,
  ch. 6) in the world frame, about the fixed pivot o of the first joint: the links beyond joint
  i have mass m_i, first moment h_i = sum m_k (c_k - o) and inertia about o, I_i = sum R I R^T
  + m_k (|c_k - o|^2 1 - (c_k - o)(c_k - o)^T).  Joint i at unit rate gives them the momentum
  P_i = w_i x (h_i - m_i (p_i - o)) and, about o, L_i = I_i w_i - h_i x (w_i x (p_i - o)) (a
  prismatic joint: P_i = m_i a_i, L_i = h_i x a_i); then M_ji = w_j . (L_i - (p_j - o) x P_i)
  for a revolute joint j <= i (a_j . P_i for a prismatic one), plus diag(G^2 J_m).  This equals
  sum_k m_k J_v,k^T J_v,k + J_w,k^T (R I R^T)_k J_w,k with n^2 / 2 dot products, not n^3.
- g(q) = -sum_k J_v,k^T m_k g: per joint, w_j . ((S_j - m_j p_j) x -g) with the first moment
  S_j = sum_{k >= j} m_k c_k and the mass m_j beyond joint j (one cross product per joint).
- C(q, qdot) qdot by one recursive Newton-Euler pass at zero joint acceleration and no
  gravity: forward the angular velocity, angular acceleration and the acceleration of each
  link's origin, backward the force and the moment about each joint, projected on its axis.
  Its work grows linearly with the joints (the Christoffel symbols of M would grow with n^3
  derivatives of M's entries).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.dynamics.plant import Named, Plant, world_inertia
from nfgen.geometry.kinematics import chain_frames, elementary, value_expr
from nfgen.spec.model import RigidBody
from nfgen.symbolic import constant, matmul


@dataclass(frozen=True)
class _Link:
    """Joint k (its coordinate q[k]) and the link it moves: ``axis`` the joint's world axis times
    its sign in the spec, through ``pivot`` (the frame before the joint), ``origin`` the link's
    reference point (the pivot, or where a prismatic joint carries it), ``com`` and ``inertia``
    (world frame) None where the link has no mass or no inertia."""

    k: int
    body: RigidBody
    revolute: bool
    axis: sp.Matrix
    pivot: sp.Matrix
    origin: sp.Matrix
    com: sp.Matrix | None
    inertia: sp.Matrix | None


def _links(cfg, dyn, q, named: Named) -> tuple:
    """(the world frames before each joint, each joint's `_Link` in chain order), the centres of mass
    and world inertias named."""
    joints = dict(zip(cfg.joints, q))
    # the world frames before each joint, named as the geometry's world pose names them
    # (`kinematics.body_jacobian`): a kernel reading both computes them once
    frames, _, axes = chain_frames(sp.eye(4), cfg.transforms, joints, prefix="link")
    at = [i for i, t in enumerate(cfg.transforms) if t.value.joint is not None]
    out = []
    for n, (ax, i) in enumerate(zip(axes, at)):
        t = cfg.transforms[i]
        k = cfg.joints.index(t.value.joint)
        body = dyn.bodies[k]
        H = sp.eye(4)
        H[:3, :3], H[:3, 3] = ax.R, ax.p
        H = matmul(H, elementary(t.kind, value_expr(t.value, joints)))
        revolute = t.kind.startswith("rot_")
        origin = ax.p if revolute else named.vector(f"dyn_origin{n}", H[:3, 3])
        for u in cfg.transforms[i + 1:cfg.entry_ends[i]]:          # to the end of the joint's entry
            H = matmul(H, elementary(u.kind, value_expr(u.value, joints)))
        R = H[:3, :3]
        com = inertia = None
        if body.mass > 0:
            com = named.vector(f"dyn_com{n}", H[:3, 3] + matmul(R, sp.Matrix([constant(c) for c in body.com])))
        if any(v != 0.0 for v in body.inertia):
            inertia = named.symmetric(f"dyn_inertia{n}", world_inertia(R, body.inertia))
        out.append(_Link(k, body, revolute, constant(ax.sign) * ax.axis, ax.p, origin, com, inertia))
    return frames, out


def chain_plant(spec, q, qd) -> Plant:
    cfg, dyn = spec.configuration, spec.dynamics
    named = Named()
    frames, links = _links(cfg, dyn, q, named)
    geometry_layer = named.layer()
    nq = len(q)

    # M(q) by the composite-rigid-body algorithm: the momentum of the links beyond joint i when
    # joint i alone moves at unit rate, projected on each joint j <= i
    M = sp.zeros(nq, nq)
    origin = links[0].pivot if links else sp.zeros(3, 1)     # fixed: the frame before the first joint
    mass, first, second = 0.0, sp.zeros(3, 1), sp.zeros(3, 3)
    momenta = [None] * len(links)
    for n in reversed(range(len(links))):
        link = links[n]
        if link.com is not None:
            m, c = link.body.mass, link.com - origin
            mass += m
            first = first + constant(m) * c
            second = second + constant(m) * (c.dot(c) * sp.eye(3) - c * c.T)
        if link.inertia is not None:
            second = second + link.inertia
        first = named.vector(f"dyn_first{n}", first)
        second = named.symmetric(f"dyn_second{n}", second)
        w = link.axis
        if link.revolute:
            lever = link.pivot - origin
            linear = w.cross(first - constant(mass) * lever)
            angular = second * w - first.cross(w.cross(lever))
        else:
            linear, angular = constant(mass) * w, first.cross(w)
        momenta[n] = (named.vector(f"dyn_L{n}", angular), named.vector(f"dyn_P{n}", linear))
    for i, link in enumerate(links):
        angular, linear = momenta[i]
        for joint in links[:i + 1]:
            if joint.revolute:
                entry = joint.axis.dot(angular - (joint.pivot - origin).cross(linear))
            else:
                entry = joint.axis.dot(linear)
            M[joint.k, link.k] = M[link.k, joint.k] = entry
    for link in links:
        M[link.k, link.k] += constant(link.body.reflected_inertia)
    mass_layer = named.layer()

    # g(q) = -J_v^T m g, through the first moments beyond each joint
    gravity = [sp.Integer(0)] * nq
    if dyn.has_gravity:
        minus_g = -sp.Matrix([constant(v) for v in dyn.gravity])
        moment, mass = sp.zeros(3, 1), 0.0
        for n, link in reversed(list(enumerate(links))):
            if link.com is not None:
                moment = moment + constant(link.body.mass) * link.com
                mass += link.body.mass
            moment = named.vector(f"dyn_moment{n}", moment)
            lever = (moment - constant(mass) * link.pivot).cross(minus_g) if link.revolute else constant(mass) * minus_g
            gravity[link.k] = link.axis.dot(lever)
    gravity_layer = named.layer()

    # C(q, qdot) qdot: Newton-Euler at qddot = 0 and no gravity; forward the rates of each link
    w, alpha, acc = sp.zeros(3, 1), sp.zeros(3, 1), sp.zeros(3, 1)
    state = []
    for n, link in enumerate(links):
        if n > 0:
            r = link.origin - links[n - 1].origin
            acc = acc + alpha.cross(r) + w.cross(w.cross(r))
        rate = link.axis * qd[link.k]
        if link.revolute:
            alpha = alpha + w.cross(rate)
            w = w + rate
        else:
            acc = acc + 2 * w.cross(rate)
        w = named.vector(f"dyn_w{n}", w)
        alpha = named.vector(f"dyn_alpha{n}", alpha)
        acc = named.vector(f"dyn_acc{n}", acc)
        force = moment = sp.zeros(3, 1)
        if link.com is not None:
            rc = link.com - link.origin
            a_com = acc + alpha.cross(rc) + w.cross(w.cross(rc))
            force = named.vector(f"dyn_f{n}", constant(link.body.mass) * a_com)
            moment = rc.cross(force)
        if link.inertia is not None:
            moment = moment + link.inertia * alpha + w.cross(link.inertia * w)
        state.append((force, named.vector(f"dyn_n{n}", moment)))
    # backward the force and the moment about each link's origin, projected on its joint's axis
    coriolis = [sp.Integer(0)] * nq
    F, N = sp.zeros(3, 1), sp.zeros(3, 1)
    for n in reversed(range(len(links))):
        link, (force, moment) = links[n], state[n]
        if n + 1 < len(links):
            N = N + (links[n + 1].origin - link.origin).cross(F)
        F, N = named.vector(f"dyn_F{n}", force + F), named.vector(f"dyn_N{n}", moment + N)
        coriolis[link.k] = link.axis.dot(N if link.revolute else F)
    velocity_layer = named.layer()

    return Plant(qd=qd, layers=(frames, geometry_layer), mass_layers=(mass_layer,), mass_matrix=M,
                 gravity_layers=(gravity_layer,), gravity=tuple(gravity), velocity_layers=(velocity_layer,),
                 coriolis=tuple(coriolis), reflected=tuple(b.reflected_inertia for b in dyn.bodies),
                 viscous=tuple(b.reflected_viscous for b in dyn.bodies))
