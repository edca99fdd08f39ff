"""The links' inertials of a URDF chain (issue 33), lumped along fixed joints into the link of
the moving joint above them: masses added, the centre of mass their mean, each inertia turned
by its <inertial> origin's rpy and the fixed joints' rotations and moved to the common centre
(parallel axes) -- at 50 digits with mpmath, one rounding per number the spec then holds, so the
generated code is the same on every machine (as `nfgen.exact`)."""

from __future__ import annotations

import mpmath

from nfgen import exact


def _rotation(rpy) -> mpmath.matrix:
    """R = Rz(yaw) Ry(pitch) Rx(roll), a quarter turn exact (as the chain's transforms treat it)."""
    return mpmath.matrix(exact.rotation_rpy(rpy))


def _pose(origin) -> tuple[mpmath.matrix, mpmath.matrix]:
    return _rotation(origin.rpy), mpmath.matrix([mpmath.mpf(v) for v in origin.xyz])


def lumped_links(robot, path) -> dict[str, dict]:
    """Per moving joint of the chain, its child link with every link fixed to it (on the chain
    or not): mass, centre of mass and inertia about it, in the child link's frame."""
    children: dict[str, list] = {}
    for joint in robot.joints.values():
        children.setdefault(joint.parent, []).append(joint)
    out = {}
    with mpmath.workdps(50):
        for joint in path:
            if joint.type == "fixed":
                continue
            parts = []          # (mass, com, inertia) in the joint's child frame
            stack = [(joint.child, mpmath.eye(3), mpmath.matrix([0, 0, 0]))]
            while stack:
                name, rotation, offset = stack.pop()
                inertial = robot.links[name].inertial
                if inertial is not None:
                    r, p = _pose(inertial.origin)
                    inertia = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in inertial.inertia])
                    rr = rotation * r
                    parts.append((mpmath.mpf(inertial.mass), rotation * p + offset, rr * inertia * rr.T))
                for child in children.get(name, []):
                    if child.type == "fixed":
                        r, p = _pose(child.origin)
                        stack.append((child.child, rotation * r, rotation * p + offset))
            out[joint.name] = _combined(parts)
    return out


def _combined(parts) -> dict:
    mass = sum((m for m, _, _ in parts), mpmath.mpf(0))
    inertia = mpmath.zeros(3, 3)
    if mass == 0:
        for _, _, i in parts:
            inertia += i
        return {"mass": 0.0, "com": [0.0, 0.0, 0.0], "inertia": _six(inertia)}
    com = sum((m * c for m, c, _ in parts), mpmath.matrix([0, 0, 0])) / mass
    for m, c, i in parts:
        d = c - com
        inertia += i + m * ((d.T * d)[0] * mpmath.eye(3) - d * d.T)
    return {"mass": float(mass), "com": [float(com[k]) for k in range(3)], "inertia": _six(inertia)}


def _six(i) -> list[float]:
    """[Ixx, Iyy, Izz, Ixy, Iyz, Ixz], the order of the spec's `inertia`."""
    return [float(i[0, 0]), float(i[1, 1]), float(i[2, 2]), float(i[0, 1]), float(i[1, 2]), float(i[0, 2])]
