"""The pose of the body from the configuration, one builder per configuration kind (Section 2:
c = pi o h, this is h).

Each builder returns a `Pose`: the configuration symbols q, the joint-limit conditions, the pose
H as a matrix (symbols where it varies with q, constants where it does not) with the bindings
that give those symbols from q, and its derivatives in closed form.  The image of a feature
kind under a camera (`nfgen.geometry.images`) is then written in H alone.  ``POSES`` is the
registry, looked up by ``configuration.kind``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from nfgen.geometry.conditions import Condition, limit_conditions
from nfgen.geometry.kinematics import (BodyJacobian, body_jacobian, chain_frames, free_pose_derivatives, h1, h2,
                                       pose_derivatives, se2_pose)
from nfgen.spec.model import Elementary, Spec, Value
from nfgen.symbolic import Bindings, constant_matrix, symbols


@dataclass(frozen=True)
class WorldPose:
    """A chain's pose in the world, ^wH_b(q) (no extrinsics): ``bindings`` of its intermediates
    in q, ``W`` the 4x4 matrix in them, ``body_jacobian`` J_b(q) (6 x NQ) in the same."""

    bindings: Bindings
    W: sp.Matrix
    body_jacobian: BodyJacobian


@dataclass(frozen=True)
class Pose:
    """h(q): ``H`` the pose of the body frame in the camera frame (3x3 in SE(2), 4x4 in SE(3));
    ``symbols`` the 16 entries' symbols of a spatial pose (row-major); ``bindings`` give the
    varying entries (and a chain's frames) from q; ``jacobian`` their derivatives in closed form
    (a chain's geometric Jacobian; empty where the chain rule through ``bindings`` serves);
    ``body_jacobian`` J_b of a chain in the same symbols; ``conditions`` must hold for h to be
    defined (checked first); ``limits`` the joint ranges; ``transforms`` and ``world`` a chain's
    elementary transforms to the body frame and its pose in the world."""

    q: tuple[sp.Symbol, ...]
    H: sp.Matrix
    symbols: tuple[sp.Symbol, ...] = ()
    bindings: Bindings = ()
    jacobian: dict = field(default_factory=dict)
    body_jacobian: BodyJacobian | None = None
    conditions: tuple[Condition, ...] = ()
    limits: tuple[Condition, ...] = ()
    transforms: tuple = ()
    world: WorldPose | None = None
    is_chain: bool = False


def pose_symbols() -> tuple[sp.Symbol, ...]:
    return tuple(sp.Symbol(f"H{i}{j}", real=True) for i in range(4) for j in range(4))


def h1_defined(T) -> list[Condition]:
    """T_z > 0, and T_x^2 + T_z^2 > 0 as computed (a denormal T_z squares to 0): h1(T) divides by
    sqrt(T_x^2 + T_z^2)."""
    return [Condition(T[2], "the body in front of the camera, T_z > 0", -1),
            Condition(T[0] ** 2 + T[2] ** 2, "h1(T) defined, T_x^2 + T_z^2 > 0", -1)]


def centred_chain(transforms, centre) -> tuple:
    """The chain to the last link, then a constant translation to the features' centre p_c
    (Section 4.3: "assume without loss of generality that F_b is located at p_c")."""
    offsets = tuple(Elementary(kind, Value(float(c))) for kind, c in zip(("trans_x", "trans_y"), centre) if c != 0.0)
    return tuple(transforms) + offsets


def seen_from_the_tip(transforms, features) -> tuple:
    """Eye-in-hand (issue 33): the target's pose in the frame of the chain's tip,
    ^tipH_w(q) ^wH_f = (^wH_tip(q))^-1 ^wH_f, as a chain of elementary transforms -- the arm's
    in reverse order, each inverted (E(s q + c)^-1 = E(-s q - c)), then the target's xyz and rpy.
    The camera's ^cH_tip is the left factor, as ^cH_w is for a fixed camera, so H = ^cH_f(q) and
    its geometric Jacobian and body Jacobian follow unchanged."""
    inverted = tuple(Elementary(t.kind, Value(-t.value.constant, t.value.joint, -t.value.sign))
                     for t in reversed(tuple(transforms)))
    xyz, rpy = features.world_pose
    target = [Elementary(f"trans_{a}", Value(float(v))) for a, v in zip("xyz", xyz) if v != 0.0]
    target += [Elementary(f"rot_{a}", Value(float(v))) for a, v in (("z", rpy[2]), ("y", rpy[1]), ("x", rpy[0]))
               if v != 0.0]
    return inverted + tuple(target)


def _named(H_q: sp.Matrix, frames: Bindings) -> tuple[tuple, Bindings, sp.Matrix]:
    """The 16 pose symbols, their bindings (the varying entries) and H with constant entries inline."""
    pose = pose_symbols()
    varying = [k for k in range(16) if not H_q[k // 4, k % 4].is_number]
    bindings = frames + tuple((pose[k], H_q[k // 4, k % 4]) for k in varying)
    H = sp.Matrix(4, 4, [pose[k] if k in varying else H_q[k // 4, k % 4] for k in range(16)])
    return pose, bindings, H


def se2(spec: Spec, centre=None) -> Pose:
    """Section 4.1: q = (T_x, T_y, theta), H = psi(q) in SE(2)."""
    q = symbols("q", 3)
    return Pose(q=q, H=se2_pose(sp.Matrix(q)))


def se3(spec: Spec, centre=None) -> Pose:
    """Section 4.3: q is the pose of the body frame (at p_c) in the chart h of (31),
    H = h1(T) h2(phi, psi, theta)."""
    q = symbols("q", spec.configuration.dimension)
    pose, bindings, H = _named(h1(q[:3]) * h2(*q[3:]), ())
    return Pose(q=q, H=H, symbols=pose, bindings=bindings, jacobian=free_pose_derivatives(H, q, bindings),
                conditions=tuple(h1_defined(q[:3])))


def chain(spec: Spec, centre=None) -> Pose:
    """Sections 4.2 and 5.3: H = ^cH_w ^wH_b(q), the chain's frames named before each joint so the
    work grows linearly with the chain, and H's derivatives the geometric Jacobian's closed form
    (the expanded product, or the chain rule through the frames, grows much faster).  A feature
    kind that puts the body frame at an offset (the centre p_c of coplanar points) passes it as
    ``centre``: one constant translation after the last link."""
    cfg, cam = spec.configuration, spec.camera
    q = symbols("q", cfg.dimension)
    joints = dict(zip(cfg.joints, q))
    carried = tuple(cfg.transforms) if cam.mounted_on is None else seen_from_the_tip(cfg.transforms, spec.features)
    transforms = centred_chain(carried, centre) if centre is not None else carried
    frames, H_q, axes = chain_frames(constant_matrix(cam.extrinsics), transforms, joints)
    pose, bindings, H = _named(H_q, frames)
    # eye-in-hand: the target seen from the tip is the arm reversed, whose frames must not take the
    # names of the plant's (`dynamics.chain`, "link"), which the control from the image shares
    prefix = "link" if cam.mounted_on is None else "seen"
    world = WorldPose(*body_jacobian(transforms, joints, q, prefix)) if centre is not None else None
    return Pose(q=q, H=H, symbols=pose, bindings=bindings, jacobian=pose_derivatives(H, axes, q),
                body_jacobian=BodyJacobian(H, axes, tuple(q)) if centre is not None else None,
                limits=limit_conditions(q, cfg.limits, cfg.joints), transforms=transforms, world=world,
                is_chain=True)


def joint_space(spec: Spec, centre=None) -> Pose:
    """Joints measured directly: no body, q is the measurement."""
    return Pose(q=symbols("q", spec.configuration.dimension), H=sp.zeros(0, 0))


#: configuration.kind -> the builder of its pose.
POSES = {"se2": se2, "se3": se3, "chain": chain, "joint_space": joint_space}
