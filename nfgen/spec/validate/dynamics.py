"""The `dynamics` section: the rigid bodies, motors and gravity of the plant (11) (docs/spec.md,
"`dynamics`")."""

from __future__ import annotations

from nfgen import exact
from nfgen.spec.model import Dynamics, RigidBody
from nfgen.spec.reader import Invalid, Reader
from nfgen.spec.source import Located
from nfgen.spec.validate.controller import read_gain

#: Keys of one rigid body; a chain's link also has its joint's motor.
BODY_KEYS = ("mass", "com", "inertia")


MOTOR_KEYS = ("motor_inertia", "gear_ratio", "viscous", "consistent")


def read_dynamics(r: Reader, node: Located, configuration):
    """The `dynamics:` section (docs/spec.md, "dynamics"): links of a chain, the body of se2/se3,
    or the constant mass matrix of joints measured directly."""
    kind = configuration.kind
    if kind == "joint_space":
        m = r.mapping(node, "dynamics", ["mass_matrix"])
        n = configuration.dimension
        mat = read_gain(r, m["mass_matrix"], "dynamics.mass_matrix", n)
        return Dynamics(mass_matrix=mat)
    if kind == "chain":
        m = r.mapping(node, "dynamics", ["links"], ["gravity"])
        gravity = _gravity(r, m, 3)
        _one_link_per_joint(r, node, configuration)
        links = m["links"]
        r.remember(links, "dynamics.links")
        if not isinstance(links.value, dict):
            r.fail(links.mark, "dynamics.links", f"expected a mapping from joint name to its link, got a {links.kind}",
                   f"write one entry per joint, e.g. `{configuration.joints[0]}: {{mass: 1.0, com: [0, 0, 0], "
                   "inertia: [0.01, 0.01, 0.01, 0, 0, 0]}`")
        lm = r.mapping(links, "dynamics.links", configuration.joints)
        bodies, bad = [], False
        for j in configuration.joints:
            try:
                bodies.append(_body(r, lm[j], f"dynamics.links.{j}", planar=False, motor=True))
            except Invalid:
                bad = True
        if bad:
            raise Invalid("dynamics.links")
        return Dynamics(bodies=tuple(bodies), gravity=gravity)
    m = r.mapping(node, "dynamics", ["body"], ["gravity"])
    planar = kind == "se2"
    gravity = _gravity(r, m, 2 if planar else 3)
    return Dynamics(bodies=(_body(r, m["body"], "dynamics.body", planar=planar, motor=False),), gravity=gravity)


def _gravity(r: Reader, m: dict, n: int):
    if "gravity" not in m:
        return None
    g = [float(v) for v in r.numbers(m["gravity"], "dynamics.gravity", length=n)]
    return tuple(g + [0.0] * (3 - n))


def _one_link_per_joint(r: Reader, node: Located, chain) -> None:
    """A link is the body between two joints: each joint must move one transform, one per entry."""
    seen: dict[str, int] = {}
    for i, t in enumerate(chain.transforms):
        if t.value.joint is None:
            continue
        if t.value.joint in seen:
            r.fail(node.mark, "dynamics", f"joint {t.value.joint!r} moves two transforms, so no one link is its own",
                   "give each joint one transform when the spec has `dynamics:`")
        others = [u.value.joint for u in chain.transforms[i + 1:chain.entry_ends[i]] if u.value.joint is not None]
        if others:
            r.fail(node.mark, "dynamics", f"joints {t.value.joint!r} and {others[0]!r} move the same transform entry",
                   "write the second joint's motion as its own elementary transform")
        seen[t.value.joint] = i


def _body(r: Reader, node: Located, path: str, planar: bool, motor: bool):
    """One rigid body: mass > 0 (a chain's link may be massless: 0), centre of mass, inertia
    about it, positive definite (positive semi-definite for a massless link) and within the
    triangle inequality of principal moments, unless ``consistent: false``."""
    m = r.mapping(node, path, BODY_KEYS, MOTOR_KEYS if motor else ())
    mass = r.number(m["mass"], f"{path}.mass", **({"ge": 0.0} if motor else {"gt": 0.0}), what="a mass [kg]",
                    fix="give the mass in kg" + (" (0 for a massless link)" if motor else ", greater than 0"))
    com = [float(v) for v in r.numbers(m["com"], f"{path}.com", length=2 if planar else 3)]
    if planar:
        izz = r.number(m["inertia"], f"{path}.inertia", gt=0.0, what="the inertia Izz about the centre of mass [kg m^2]",
                       fix="give the planar body's moment of inertia about its centre of mass, e.g. 0.01")
        return RigidBody(float(mass), (com[0], com[1], 0.0), (0.0, 0.0, float(izz), 0.0, 0.0, 0.0))
    inertia = tuple(float(v) for v in r.numbers(m["inertia"], f"{path}.inertia", length=6))
    consistent = r.boolean(m["consistent"], f"{path}.consistent", fix="write `consistent: false` to accept an "
                           "identified tensor that breaks the triangle inequality") if "consistent" in m else True
    ixx, iyy, izz, ixy, iyz, ixz = inertia
    tensor = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    moments = exact.eigenvalues_symmetric(tensor)
    # with mass: three positive moments; massless: none negative (decided exactly, so an
    # ill-conditioned but definite tensor such as a thin rod's passes on every machine)
    definite = exact.is_positive_definite(tensor, semi=mass == 0)
    if mass > 0 or any(v != 0.0 for v in inertia):
        if not definite:
            r.fail(m["inertia"].mark, f"{path}.inertia",
                   f"the inertia tensor is not positive definite: principal moments {_moments(moments)}",
                   "give [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] about the centre of mass; a rigid body with mass has three "
                   "positive principal moments (a thin rod's smallest is tiny, not 0)")
        if consistent:
            a, b, c = sorted(moments)
            if a + b < c * (1 - 1e-9):
                r.fail(m["inertia"].mark, f"{path}.inertia",
                       f"the principal moments {_moments(moments)} break the triangle inequality "
                       f"({a:.6g} + {b:.6g} < {c:.6g}): no rigid body has this inertia",
                       "correct the tensor, or, for identified parameters known not to be physically consistent, "
                       "add `consistent: false` to accept them")
    if mass == 0.0 and any(v != 0.0 for v in com):
        r.fail(m["com"].mark, f"{path}.com", "a massless link has no centre of mass",
               "give the link its mass, or write com: [0, 0, 0]")
    out = {"motor_inertia": 0.0, "gear_ratio": 1.0, "viscous": 0.0}
    for key in ("motor_inertia", "viscous"):
        if key in m:
            out[key] = float(r.number(m[key], f"{path}.{key}", ge=0.0, what="a non-negative number",
                                      fix="give the motor's rotor inertia [kg m^2] or viscous friction [N m s/rad]"))
    if "gear_ratio" in m:
        ratio = r.number(m["gear_ratio"], f"{path}.gear_ratio", what="a gear ratio")
        if ratio == 0:
            r.fail(m["gear_ratio"].mark, f"{path}.gear_ratio", "a gear ratio of 0 connects no motor",
                   "give the ratio of motor to joint speed (its sign is the motor's direction), e.g. 62.6")
        out["gear_ratio"] = float(ratio)
    return RigidBody(float(mass), (com[0], com[1], com[2]), inertia, consistent=consistent, **out)


def _moments(moments) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in moments) + "]"
