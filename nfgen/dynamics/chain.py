"""A chain's plant, in the world frame (inertial: the base is fixed).

Each joint k turns about (or slides along) the axis w_k through p_k of the frame before it
(`kinematics.chain_frames`, with the frames named); link k, the body it moves, carries its
frame at the end of the joint's spec entry (a DH row's end, as Corke's tables give the
parameters), so its centre of mass c_k and world inertia R_k I_k R_k^T follow.

- M(q) = sum_k m_k J_v,k^T J_v,k + J_w,k^T (R I R^T)_k J_w,k + diag(G^2 J_m), with the columns
  of J_v,k the geometric Jacobian's, w_j x (c_k - p_j) for a revolute joint j <= k.
- g(q) = -sum_k J_v,k^T m_k g: per joint, w_j . ((S_j - m_j p_j) x -g) with the first moment
  S_j = sum_{k >= j} m_k c_k and the mass m_j beyond joint j (one cross product per joint).
- C(q, qdot) qdot by one recursive Newton-Euler pass at zero joint acceleration and no
  gravity: forward the angular velocity, angular acceleration and the acceleration of each
  link's origin, backward the force and the moment about each joint, projected on its axis.
  Its work grows linearly with the joints (the Christoffel symbols of M would grow with n^3
  derivatives of M's entries).
"""

from __future__ import annotations

import sympy as sp

from nfgen.dynamics import Named, Plant, world_inertia
from nfgen.geometry.kinematics import chain_frames, elementary, value_expr
from nfgen.symbolic import constant


def chain_plant(spec, q, qd) -> Plant:
    cfg, dyn = spec.configuration, spec.dynamics
    joints = dict(zip(cfg.joints, q))
    order = {name: k for k, name in enumerate(cfg.joints)}
    # the world frames before each joint, named as the geometry's world pose names them
    # (`kinematics.body_jacobian`): a kernel reading both computes them once
    frames, _, axes = chain_frames(sp.eye(4), cfg.transforms, joints, prefix="link")
    at = [i for i, t in enumerate(cfg.transforms) if t.value.joint is not None]
    named = Named()

    links = []          # per joint in chain order: (axis, q index, body, origin O after the joint, com, inertia)
    for n, (ax, i) in enumerate(zip(axes, at)):
        t = cfg.transforms[i]
        body = dyn.bodies[order[t.value.joint]]
        H = sp.eye(4)
        H[:3, :3], H[:3, 3] = ax.R, ax.p
        H = H * elementary(t.kind, value_expr(t.value, joints))
        origin = ax.p if t.kind.startswith("rot_") else named.vector(f"dyn_origin{n}", H[:3, 3])
        for u in cfg.transforms[i + 1:cfg.entry_ends[i]]:
            H = H * elementary(u.kind, value_expr(u.value, joints))
        R = H[:3, :3]
        com = inertia = None
        if body.mass > 0:
            com = named.vector(f"dyn_com{n}", H[:3, 3] + R * sp.Matrix([constant(c) for c in body.com]))
        if any(v != 0.0 for v in body.inertia):
            Iw = world_inertia(R, body.inertia)
            e = named.vector(f"dyn_inertia{n}", [Iw[0, 0], Iw[1, 1], Iw[2, 2], Iw[0, 1], Iw[1, 2], Iw[0, 2]])
            inertia = sp.Matrix([[e[0], e[3], e[5]], [e[3], e[1], e[4]], [e[5], e[4], e[2]]])
        links.append((ax, list(q).index(ax.joint), body, origin, com, inertia))
    geometry_layer = named.layer()

    nq = len(q)
    revolute = [ax.kind.startswith("rot_") for ax, *_ in links]
    axis = [constant(ax.sign) * ax.axis for ax, *_ in links]        # d(joint value)/dq times the axis

    # M(q): the Jacobian columns of each centre of mass, named, then the sums
    M = sp.zeros(nq, nq)
    for n, (ax, k, body, origin, com, inertia) in enumerate(links):
        cols = {}
        for j in range(n + 1):
            kj = links[j][1]
            if com is not None:
                col = axis[j].cross(com - links[j][0].p) if revolute[j] else axis[j]
                cols[kj] = named.vector(f"dyn_jv{n}_{j}", col)
        for a in range(n + 1):
            for b in range(a, n + 1):
                ka, kb = links[a][1], links[b][1]
                term = sp.Integer(0)
                if com is not None:
                    term += constant(body.mass) * cols[ka].dot(cols[kb])
                if inertia is not None and revolute[a] and revolute[b]:
                    term += (axis[a].T * inertia * axis[b])[0]
                M[ka, kb] += term
                if ka != kb:
                    M[kb, ka] += term
    for ax, k, body, *_ in links:
        if body.reflected_inertia:
            M[k, k] += constant(body.reflected_inertia)
    mass_layer = named.layer()

    # g(q) = -J_v^T m g, through the first moments beyond each joint
    gravity = [sp.Integer(0)] * nq
    if dyn.has_gravity:
        minus_g = -sp.Matrix([constant(v) for v in dyn.gravity])
        moment, mass = sp.zeros(3, 1), 0.0
        for n in reversed(range(len(links))):
            ax, k, body, origin, com, inertia = links[n]
            if com is not None:
                moment = moment + constant(body.mass) * com
                mass += body.mass
            moment = named.vector(f"dyn_moment{n}", moment)
            if revolute[n]:
                gravity[k] = axis[n].dot((moment - constant(mass) * ax.p).cross(minus_g))
            else:
                gravity[k] = axis[n].dot(constant(mass) * minus_g)
    gravity_layer = named.layer()

    # C(q, qdot) qdot: Newton-Euler at qddot = 0 and no gravity
    w, alpha, acc = sp.zeros(3, 1), sp.zeros(3, 1), sp.zeros(3, 1)
    prev_origin = None
    state = []
    for n, (ax, k, body, origin, com, inertia) in enumerate(links):
        if prev_origin is not None:
            r = origin - prev_origin
            acc = acc + alpha.cross(r) + w.cross(w.cross(r))
        rate = axis[n] * qd[k]
        if revolute[n]:
            alpha = alpha + w.cross(rate)
            w = w + rate
        else:
            acc = acc + 2 * w.cross(rate)
        w = named.vector(f"dyn_w{n}", w)
        alpha = named.vector(f"dyn_alpha{n}", alpha)
        acc = named.vector(f"dyn_acc{n}", acc)
        prev_origin = origin
        force = moment = sp.zeros(3, 1)
        if com is not None:
            rc = com - origin
            a_com = acc + alpha.cross(rc) + w.cross(w.cross(rc))
            force = named.vector(f"dyn_f{n}", constant(body.mass) * a_com)
            moment = rc.cross(force)
        if inertia is not None:
            moment = moment + inertia * alpha + w.cross(inertia * w)
        state.append((origin, force, named.vector(f"dyn_n{n}", moment)))
    coriolis = [sp.Integer(0)] * nq
    F, N, next_origin = sp.zeros(3, 1), sp.zeros(3, 1), None
    for n in reversed(range(len(links))):
        origin, force, moment = state[n]
        N = moment + N + ((next_origin - origin).cross(F) if next_origin is not None else sp.zeros(3, 1))
        F = force + F
        F, N = named.vector(f"dyn_F{n}", F), named.vector(f"dyn_N{n}", N)
        k = links[n][1]
        coriolis[k] = axis[n].dot(N if revolute[n] else F)
        next_origin = origin
    velocity_layer = named.layer()

    reflected = [0.0] * nq
    viscous = [0.0] * nq
    for ax, k, body, *_ in links:
        reflected[k], viscous[k] = body.reflected_inertia, body.reflected_viscous
    return Plant(qd=qd, layers=(frames, geometry_layer), mass_layers=(mass_layer,), mass_matrix=M,
                 gravity_layers=(gravity_layer,), gravity=tuple(gravity), velocity_layers=(velocity_layer,), coriolis=tuple(coriolis),
                 reflected=tuple(reflected), viscous=tuple(viscous))
