"""The camera map c = pi o h (eq. (5)) and the visible set V = F ∩ W: the pose h of the
configuration (`poses`) composed with the image pi of the features (`images`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import sympy as sp

from nfgen.geometry.conditions import Condition
from nfgen.geometry.images import FRAME_OFFSET, IMAGES
from nfgen.geometry.kinematics import BodyJacobian  # noqa: F401  (the type of Geometry.body_jacobian)
from nfgen.geometry.poses import POSES, WorldPose  # noqa: F401  (WorldPose: the type of Geometry.world)
from nfgen.spec.model import Spec
from nfgen.symbolic import Bindings, inline, total_jacobian


@dataclass(frozen=True)
class Geometry:
    """Symbolic camera map and visible set of one spec.

    ``q`` are the configuration symbols (q0, q1, ...).  ``bindings`` are the named
    intermediates of the camera map, in q and each other: camera-frame coordinates, depths, and
    last the image coordinates ``y`` (y0, y1, ...) themselves, so y = c(q) reads through them.
    ``visible`` holds the conditions of V in the order they are checked: depths first (they
    make the projection defined), then facing, then the field of view.  ``limits`` are the
    joint ranges that restrict Q to the set R on which c is one-to-one (Section 4.2.2).
    ``image_box`` lists (index, lower, upper) of the image coordinates bounded by the image
    edges and ``image_angles`` the indices of image coordinates on a circle.  For point
    features on a body (Example 3), ``pose`` are the 16 symbols of H = ^cH_b (row-major),
    ``pose_bindings`` give them from q, ``pose_jacobian`` their derivatives in closed form
    (a chain's geometric Jacobian), ``body_jacobian`` the chain's body Jacobian J_b (6 x NQ,
    rows v then w) in the same symbols, and ``bindings`` give the image from the pose.
    ``world`` is a chain's pose ^wH_b(q) to that body frame (the spec's chain, then the
    translation to the features' centre p_c) and its body Jacobian, without the extrinsics.  ``rho`` is
    the radius of the features' smallest enclosing circle (footnote 9), ``body_points`` the
    points centred at its centre p_c, ``is_chain`` whether q are the joints of a chain.
    """

    q: tuple[sp.Symbol, ...]
    coordinates: tuple[str, ...]
    bindings: Bindings
    y: tuple[sp.Symbol, ...]
    visible: tuple[Condition, ...]
    limits: tuple[Condition, ...] = ()
    image_edges: tuple[float, float] = (0.0, 0.0)
    image_box: tuple[tuple[int, float, float], ...] = ()
    image_angles: tuple[int, ...] = ()
    pose: tuple[sp.Symbol, ...] = ()
    pose_bindings: Bindings = ()
    pose_jacobian: dict = field(default_factory=dict)
    body_jacobian: BodyJacobian | None = None
    rho: float = 0.0
    body_points: tuple[tuple[float, float], ...] = ()
    is_chain: bool = False
    world: "WorldPose | None" = None

    @property
    def nq(self) -> int:
        return len(self.q)

    @property
    def ny(self) -> int:
        return len(self.y)

    @property
    def q_bindings(self) -> Bindings:
        """Every intermediate from q to y: the pose (if any), then the image."""
        return self.pose_bindings + self.bindings

    @property
    def camera_map(self) -> sp.Matrix:
        """c(q) as one column of expressions in q alone."""
        return sp.Matrix([inline(s, self.q_bindings) for s in self.y])

    @cached_property
    def camera_jacobian(self) -> sp.Matrix:
        """Dc(q), by the chain rule through the named intermediates (computed once: the goal's
        Hessian and the image chart both read it; immutable, as it is shared)."""
        return sp.ImmutableMatrix(total_jacobian(self.y, self.q, self.q_bindings, self.pose_jacobian))

    def pose_derivatives(self) -> tuple[Bindings, dict]:
        """(a layer naming dH/dq, the rows of dH/dq in those names): the derivatives of the pose's
        entries (in closed form for a chain, by the chain rule through h otherwise) as named
        intermediates dpose<k>_<j> = d H_k / d q_j, for the chain rule of Dc to read instead of
        repeating them (the image of n points moves with the same 12 NQ numbers).
        Empty where there is no pose."""
        entries = [h for h in self.pose if any(b == h for b, _ in self.pose_bindings)]
        if not entries:
            return (), {}
        rows = total_jacobian(entries, self.q, self.pose_bindings, self.pose_jacobian)
        layer, known = [], {}
        for k, entry in enumerate(entries):
            names = []
            for j in range(len(self.q)):
                d = rows[k, j]
                if d.is_number:
                    names.append(d)
                else:
                    name = sp.Symbol(f"dpose{k}_{j}", real=True)
                    layer.append((name, d))
                    names.append(name)
            known[entry] = sp.Matrix([names])
        return tuple(layer), known

    def factored_camera_jacobian(self) -> tuple[Bindings, sp.Matrix]:
        """(the layer of `pose_derivatives`, Dc(q) in it)."""
        layer, known = self.pose_derivatives()
        if not layer:
            return (), self.camera_jacobian
        return layer, total_jacobian(self.y, self.q, self.q_bindings, known)


def build_geometry(spec: Spec) -> Geometry:
    """c = pi o h: the pose h(q) of the configuration kind (`poses.POSES`), then the image of the
    feature kind under its camera (`images.IMAGES`), the body frame where the feature kind puts it."""
    cfg = spec.configuration
    feature = spec.features.kind if spec.features is not None else "joints"
    offset = FRAME_OFFSET.get(feature)
    pose = POSES[cfg.kind](spec, offset(spec) if offset is not None else None)
    image = IMAGES[feature](spec, pose)
    coordinates = cfg.joints if (pose.is_chain and feature == "pointer") else cfg.coordinates
    return Geometry(q=pose.q, coordinates=coordinates, bindings=image.bindings, y=image.y,
                    visible=pose.conditions + image.visible, limits=pose.limits, image_edges=image.edges,
                    image_box=image.box, image_angles=image.angles, pose=pose.symbols,
                    pose_bindings=pose.bindings, pose_jacobian=pose.jacobian, body_jacobian=pose.body_jacobian,
                    rho=image.rho, body_points=image.body_points,
                    is_chain=pose.is_chain, world=pose.world)
