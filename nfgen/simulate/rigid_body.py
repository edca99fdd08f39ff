"""The truth plant of second-order simulations (11): a Pinocchio model of a spec's robot, built
from its YAML (as a dict), independently of nfgen's parser and derivation.  It is also the
reference of the generated `mass_matrix`, `gravity_torque` and `coriolis` in the tests.
Pinocchio is an optional dependency (`pip install -e '.[dynamics]'`).

A chain becomes one Pinocchio joint per joint transform, placed by the constant transforms
before it (a joint's own constant offset included), each link's body at the end of its spec
entry (a DH row's end) and the motor's G^2 J_m as the joint's armature.  A planar body is the
chain PX PY RZ.  A spatial body is a free flyer; the chart q -> H = h1(T) h2(phi, psi, theta) of
(31) is computed here in complex arithmetic, so its Jacobian comes by complex-step
differentiation at rounding accuracy; the frame q describes sits at the centre of the points'
smallest enclosing circle (footnote 9: nfgen's own, tested on its own in test_spatial_example).
"""

from __future__ import annotations

import numpy as np

from nfgen.geometry.features import smallest_enclosing_circle
from nfgen.simulate.truth import chain_joints, elementary as _elementary, rotation, transform_entries

def _se3(H):
    import pinocchio as pin
    return pin.SE3(np.array(H[:3, :3]), np.array(H[:3, 3]))


def _inertia(link, planar=False):
    import pinocchio as pin
    if planar:
        com = np.array([*link["com"], 0.0])
        I = np.diag([1e-3, 1e-3, link["inertia"]])      # only Izz moves a planar body
    else:
        com = np.array(link["com"], dtype=float)
        ixx, iyy, izz, ixy, iyz, ixz = link["inertia"]
        I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return pin.Inertia(float(link["mass"]), com, I)


class TruthPlant:
    """A Pinocchio model of a spec's plant, in the spec's coordinates q (and qdot)."""

    def __init__(self, spec: dict):
        import pinocchio as pin
        self.spec, self.kind = spec, spec["configuration"]["kind"]
        dyn = spec["dynamics"]
        model = pin.Model()
        g = list(dyn.get("gravity", [0.0, 0.0, 0.0]))
        model.gravity = pin.Motion(np.array((g + [0.0])[:3], dtype=float), np.zeros(3))
        self.continuous: list[tuple[int, int]] = []      # (q index in Pinocchio, spec index): cos/sin pairs
        if self.kind == "urdf":
            model = self._urdf(spec, dyn)
            model.gravity = pin.Motion(np.array((g + [0.0])[:3], dtype=float), np.zeros(3))
        elif self.kind == "chain":
            self._chain(model, spec, dyn)
        elif self.kind == "se2":
            parent = 0
            for name, jm in (("x", pin.JointModelPX()), ("y", pin.JointModelPY()), ("theta", pin.JointModelRZ())):
                parent = model.addJoint(parent, jm, pin.SE3.Identity(), name)
            model.appendBodyToJoint(parent, _inertia(dyn["body"], planar=True), pin.SE3.Identity())
            self.order = [0, 1, 2]
        else:
            jid = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "body")
            pts = np.array(spec["features"]["points"], dtype=float)
            self.centre = np.array(smallest_enclosing_circle(pts)[0])    # the frame q describes
            body = dict(dyn["body"])
            body["com"] = list(np.array(body["com"], dtype=float) - [*self.centre, 0.0])
            model.appendBodyToJoint(jid, _inertia(body), pin.SE3.Identity())
        self.model, self.data = model, model.createData()
        self.viscous = np.zeros(model.nv)
        if self.kind in ("chain", "urdf"):
            links = dyn.get("per_joint", {}) if self.kind == "urdf" else dyn["links"]
            self.viscous = np.array([links.get(j, {}).get("gear_ratio", 1.0) ** 2 * links.get(j, {}).get("viscous", 0.0)
                                     for j in chain_joints(spec)])

    def _urdf(self, spec, dyn):
        """Pinocchio's own reading of the URDF (its parser, not nfgen's), with the spec's drives
        (`dynamics.per_joint`) as armature; a continuous joint is Pinocchio's (cos, sin) pair."""
        import pinocchio as pin
        model = pin.buildModelFromUrdf(spec["configuration"]["path"])
        joints = chain_joints(spec)
        extra = dyn.get("per_joint", {})
        self.order = []
        for jid in range(1, model.njoints):
            name = model.names[jid]
            k = joints.index(name)
            self.order.append(k)
            if model.joints[jid].nq == 2:
                self.continuous.append((model.joints[jid].idx_q, len(self.order) - 1))
            d = extra.get(name, {})
            model.armature[model.joints[jid].idx_v] = d.get("gear_ratio", 1.0) ** 2 * d.get("motor_inertia", 0.0)
        return model

    def _pin_q(self, q):
        """Pinocchio's configuration of the spec's q (a continuous joint as cos, sin)."""
        angles = self._to_pin(q)
        if not self.continuous:
            return angles
        out = []
        for jid in range(1, self.model.njoints):
            a = angles[jid - 1]
            out += [np.cos(a), np.sin(a)] if self.model.joints[jid].nq == 2 else [a]
        return np.array(out)

    def _chain(self, model, spec, dyn):
        import pinocchio as pin
        P, parent, order = np.eye(4), 0, []
        joints = spec["configuration"]["joints"]
        axes = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}
        for entry in transform_entries(spec):
            jid, rest = None, np.eye(4)
            for kind, joint, sign, c in entry:
                if joint is None:
                    if jid is None:
                        P = P @ _elementary(kind, c)
                    else:
                        rest = rest @ _elementary(kind, c)
                    continue
                P = P @ _elementary(kind, c)             # E(sign q + c) = E(c) E(sign q)
                axis = sign * axes[kind[-1]]
                jm = pin.JointModelRevoluteUnaligned(axis) if kind.startswith("rot") else \
                    pin.JointModelPrismaticUnaligned(axis)
                jid = model.addJoint(parent, jm, _se3(P), joint)
                parent, P = jid, np.eye(4)
                order.append(joints.index(joint))
                link = dyn["links"][joint]
                model.armature[jid - 1] = link.get("gear_ratio", 1.0) ** 2 * link.get("motor_inertia", 0.0)
            if jid is not None:
                model.appendBodyToJoint(jid, _inertia(dyn["links"][joints[order[-1]]]), _se3(rest))
                P = rest
        self.order = order                 # Pinocchio's joint i is the spec's joint order[i]

    # -- in the spec's coordinates ---------------------------------------------------------

    def _to_pin(self, x):
        return np.asarray(x, dtype=float)[self.order]

    def _from_pin(self, x):
        out = np.empty_like(x)
        out[self.order] = x
        return out

    def mass_matrix(self, q):
        import pinocchio as pin
        if self.kind == "se3":
            J, Mb = self.body_jacobian(q), self._free_inertia()
            return J.T @ Mb @ J
        M = pin.crba(self.model, self.data, self._pin_q(q))
        M = np.triu(M) + np.triu(M, 1).T
        return M[np.ix_(np.argsort(self.order), np.argsort(self.order))]

    def gravity_torque(self, q):
        import pinocchio as pin
        if self.kind == "se3":
            g = pin.computeGeneralizedGravity(self.model, self.data, self._ff_q(q))
            return self.body_jacobian(q).T @ g
        return self._from_pin(pin.computeGeneralizedGravity(self.model, self.data, self._pin_q(q)))

    def coriolis(self, q, qdot):
        """C(q, qdot) qdot: nonLinearEffects - g."""
        import pinocchio as pin
        if self.kind == "se3":
            J, qd = self.body_jacobian(q), np.asarray(qdot, dtype=float)
            h = 3e-4     # 4th-order differences of the complex-step J_b: truncation and rounding ~1e-12
            dJ = sum(c * self.body_jacobian(q + k * h * qd) for k, c in ((2, -1), (1, 8), (-1, -8), (-2, 1))) / (12 * h)
            v = J @ qd
            nle = pin.nonLinearEffects(self.model, self.data, self._ff_q(q), v) - \
                pin.computeGeneralizedGravity(self.model, self.data, self._ff_q(q))
            return J.T @ (self._free_inertia() @ (dJ @ qd) + nle)
        qp, vp = self._pin_q(q), self._to_pin(qdot)
        return self._from_pin(pin.nonLinearEffects(self.model, self.data, qp, vp)
                              - pin.computeGeneralizedGravity(self.model, self.data, qp))

    def acceleration(self, q, qdot, tau):
        """qddot of M qddot + C qdot + g + friction = tau: Pinocchio's ABA for chains and planar
        bodies; for the free body, M and C q' of its chart (31), solved."""
        import pinocchio as pin
        tau = np.asarray(tau, dtype=float) - self.viscous * np.asarray(qdot, dtype=float)
        if self.kind == "se3":
            rhs = tau - self.coriolis(q, qdot) - self.gravity_torque(q)
            return np.linalg.solve(self.mass_matrix(q), rhs)
        return self._from_pin(pin.aba(self.model, self.data, self._pin_q(q), self._to_pin(qdot), self._to_pin(tau)))

    # -- the spatial body's chart, in complex arithmetic -------------------------------------

    def _free_inertia(self):
        import pinocchio as pin
        return pin.crba(self.model, self.data, pin.neutral(self.model))

    def pose(self, q):
        """H = h1(T) h2(phi, psi, theta) of (31), entries complex where q is."""
        q = np.asarray(q)
        tx, ty, tz = q[:3]
        rxz, n = np.sqrt(tx * tx + tz * tz), np.sqrt(tx * tx + ty * ty + tz * tz)
        R1 = np.array([[tz / rxz, -tx * ty / (n * rxz), tx / n],
                       [0 * tx, rxz / n, ty / n],
                       [-tx / rxz, -ty * tz / (n * rxz), tz / n]])
        R2 = rotation("x", q[3]) @ rotation("y", q[4]) @ rotation("z", q[5])
        return R1 @ R2, q[:3]

    def _ff_q(self, q):
        import pinocchio as pin
        R, T = self.pose(np.asarray(q, dtype=float))
        return pin.SE3ToXYZQUAT(pin.SE3(R, T))

    def body_jacobian(self, q):
        """J_b(q): qdot -> the body-frame twist (R^T Tdot, w_b), by complex steps."""
        q = np.asarray(q, dtype=float)
        R, _ = self.pose(q)
        J = np.zeros((6, 6))
        for k in range(6):
            dq = q.astype(complex)
            dq[k] += 1e-30j
            Rc, Tc = self.pose(dq)
            dR, dT = Rc.imag / 1e-30, Tc.imag / 1e-30
            S = R.T @ dR
            J[:3, k] = R.T @ dT
            J[3:, k] = [S[2, 1], S[0, 2], S[1, 0]]
        return J
