"""The camera map c = pi o h (eq. (5)) and the visible set V = F ∩ W for each example."""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from nfgen.geometry.camera import Pinhole, Pinhole1D
from nfgen.geometry.features import collinear_points, smallest_enclosing_circle
from nfgen.geometry.kinematics import (body_jacobian, body_jacobian_of, chain_frames, h1, h2, pose_derivatives,
                                       se2_facing, se2_pose)
from nfgen.spec.model import Elementary, Spec, Value
from nfgen.symbolic import Bindings, constant, constant_matrix, inline, symbols, total_jacobian


@dataclass(frozen=True)
class Condition:
    """A strict inequality ``expr > 0`` that a point must satisfy; ``what`` names it.

    Conditions of a lower ``stage`` are checked first: a later one may only be defined where the
    earlier ones hold (a projection p_1/p_2 only once the depth p_2 > 0 is known).
    """

    expr: sp.Expr
    what: str
    stage: int = 0


@dataclass(frozen=True)
class WorldPose:
    """A chain's pose in the world, ^wH_b(q) (no extrinsics): ``bindings`` of its intermediates
    in q, ``W`` the 4x4 matrix in them, ``body_jacobian`` J_b(q) (6 x NQ) in the same."""

    bindings: Bindings
    W: sp.Matrix
    body_jacobian: sp.Matrix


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
    ``chain_transforms`` are a chain's elementary transforms from the world to that body frame
    (the spec's chain, then the translation to the features' centre p_c), and ``world`` that
    chain's pose ^wH_b(q) and body Jacobian without the extrinsics (`WorldPose`).  ``rho`` is
    the radius of the features' smallest enclosing circle (footnote 9), ``body_points`` the
    points centred at its centre p_c, ``is_chain`` whether q are the joints of a chain.
    ``paper`` holds the quantities the manifest reports; no later stage reads it.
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
    paper: dict = field(default_factory=dict)
    pose: tuple[sp.Symbol, ...] = ()
    pose_bindings: Bindings = ()
    pose_jacobian: dict = field(default_factory=dict)
    body_jacobian: sp.Matrix | None = None
    chain_transforms: tuple = ()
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

    @property
    def camera_jacobian(self) -> sp.Matrix:
        """Dc(q), by the chain rule through the named intermediates."""
        return total_jacobian(self.y, self.q, self.q_bindings, self.pose_jacobian)


def build_geometry(spec: Spec) -> Geometry:
    """Dispatch on the spec's configuration kind."""
    kind = spec.configuration.kind
    if kind == "se2":
        return _planar(spec)
    if kind == "se3" or (spec.features is not None and spec.features.kind == "coplanar_points"):
        return _points_on_body(spec)
    if kind == "chain":
        return _pointer_on_chain(spec)
    return _joint_space(spec)


def h1_defined(T) -> list[Condition]:
    """T_z > 0, and T_x^2 + T_z^2 > 0 as computed (a denormal T_z squares to 0): h1(T) divides by
    sqrt(T_x^2 + T_z^2)."""
    return [Condition(T[2], "the body in front of the camera, T_z > 0", -1),
            Condition(T[0] ** 2 + T[2] ** 2, "h1(T) defined, T_x^2 + T_z^2 > 0", -1)]


def pose_symbols() -> tuple[sp.Symbol, ...]:
    return tuple(sp.Symbol(f"H{i}{j}", real=True) for i in range(4) for j in range(4))


def _points_on_body(spec: Spec) -> Geometry:
    """Section 4.3: coplanar points on a body, the body frame at the centre p_c of their smallest
    enclosing circle, seen by a perspective camera: Y = A Pi H Lambda^T B (28).

    The pose H = ^cH_b is h(q) = h1(T) h2(phi, psi, theta) (31) for a free body, or
    ^cH_w ^wH_b(q) for a body carried by a chain (Section 5.3).
    """
    cfg, cam = spec.configuration, spec.camera
    q = symbols("q", cfg.dimension)
    (cx, cy), rho = smallest_enclosing_circle(spec.features.points)
    if cfg.kind == "se3":
        # q is the pose of the frame at p_c itself (the chart h of (31))
        H_q = h1(q[:3]) * h2(*q[3:])
        frames, limits, axes, transforms = (), (), (), ()
    else:
        # the spec's points are in the last link's frame; the body frame F_b of Section 4.3 sits
        # at their centre p_c, one constant translation further along the chain
        transforms = centred_chain(cfg.transforms, (cx, cy))
        frames, H_q, axes = chain_frames(constant_matrix(cam.extrinsics), transforms, dict(zip(cfg.joints, q)))
        limits = _limit_conditions(q, cfg.limits, cfg.joints)
    H = pose_symbols()
    Hm = sp.Matrix(4, 4, H)
    pose_bindings = frames + tuple((H[k], H_q[k // 4, k % 4]) for k in range(16))
    pose_jacobian = pose_derivatives(Hm, axes, q) if axes else {}
    body_jac = body_jacobian_of(Hm, axes, q) if axes else None
    body = [(x - cx, y - cy) for x, y in spec.features.points]
    camera = Pinhole(cam.A)
    n = len(body)
    p = [symbols(f"p{i}_", 3) for i in range(n)]
    y = symbols("y", 2 * n)
    bindings = []
    for i, (bx, by) in enumerate(body):
        point = Hm * sp.Matrix([constant(bx), constant(by), 0, 1])
        bindings += list(zip(p[i], point[:3]))
    for i in range(n):
        u, v = camera.image_point(sp.Matrix(p[i]))
        bindings += [(y[2 * i], u / p[i][2]), (y[2 * i + 1], v / p[i][2])]
    facing = Hm[0, 2] * Hm[0, 3] + Hm[1, 2] * Hm[1, 3] + Hm[2, 2] * Hm[2, 3]      # v(H) = r_3^T T
    visible = [Condition(p[i][2], f"feature {i + 1} in front of the camera") for i in range(n)]
    if cfg.kind == "se3":  # h1(T) is defined (and the body ahead) once T_z > 0 and T_x^2 + T_z^2 > 0
        visible[:0] = h1_defined(q[:3])
    visible.append(Condition(facing, "the face towards the camera, v(H) = r_3^T T > 0", 1))
    for i in range(n):
        for j in range(2):
            visible.append(Condition(y[2 * i + j] - sp.Float(cam.y_min[j]), f"feature {i + 1} inside y_min[{j}]", 2))
            visible.append(Condition(sp.Float(cam.y_max[j]) - y[2 * i + j], f"feature {i + 1} inside y_max[{j}]", 2))
    paper = {"alpha": list(cam.alpha), "A": [list(row) for row in cam.A], "features": [list(b) for b in body],
             "y_min": list(cam.y_min), "y_max": list(cam.y_max), "rho": rho}
    world = None
    if cfg.kind == "chain":
        world = WorldPose(*body_jacobian(transforms, dict(zip(cfg.joints, q)), q))
    return Geometry(q=q, coordinates=cfg.coordinates, bindings=tuple(bindings), y=y, visible=tuple(visible),
                    limits=limits, paper=paper, pose=H, pose_bindings=pose_bindings, pose_jacobian=pose_jacobian,
                    body_jacobian=body_jac, chain_transforms=transforms, rho=rho, body_points=tuple(body),
                    is_chain=cfg.kind == "chain", world=world)


def centred_chain(transforms, centre) -> tuple:
    """The chain's transforms followed by Trans(p_c): the frame F_b at the centre of the features
    (Section 4.3: "assume without loss of generality that F_b is located at p_c")."""
    offsets = tuple(Elementary(kind, Value(float(c))) for kind, c in zip(("trans_x", "trans_y"), centre) if c != 0.0)
    return tuple(transforms) + offsets


def _limit_conditions(q, limits, names) -> tuple[Condition, ...]:
    out = []
    for qi, lim, name in zip(q, limits, names):
        if lim is not None:
            out.append(Condition(qi - sp.Float(lim[0]), f"joint {name} above its lower limit {lim[0]:g}"))
            out.append(Condition(sp.Float(lim[1]) - qi, f"joint {name} below its upper limit {lim[1]:g}"))
    return tuple(out)


def _pointer_on_chain(spec: Spec) -> Geometry:
    """Section 4.2: a pointer on a serial chain seen by a perspective camera.

    H = ^cH_w ^wH_b(q); the pointer is r = H ^b r, v = R ^b v in the camera frame, and the camera
    map (24) is c(q) = (pi(r), angle of [D pi(r)] v), the angle by atan2, in (-pi, pi].
    """
    cfg, cam, ptr = spec.configuration, spec.camera, spec.features
    q = symbols("q", cfg.dimension)
    joints = dict(zip(cfg.joints, q))
    # the frame before each joint is a named intermediate and the pose H's derivatives are the
    # geometric Jacobian's closed form, so the work grows linearly with the chain (the expanded
    # product, or the chain rule through the frames, grows much faster)
    frames, H_q, axes = chain_frames(constant_matrix(cam.extrinsics), cfg.transforms, joints)
    pose = pose_symbols()
    H = sp.Matrix(4, 4, pose)
    pose_bindings = frames + tuple((pose[k], H_q[k // 4, k % 4]) for k in range(16) if not H_q[k // 4, k % 4].is_number)
    H = sp.Matrix(4, 4, [pose[k] if not H_q[k // 4, k % 4].is_number else H_q[k // 4, k % 4] for k in range(16)])
    pose_jacobian = pose_derivatives(H, axes, q)
    camera = Pinhole(cam.A)
    R = H[:3, :3]
    r_expr = H * sp.Matrix([*map(constant, ptr.position), 1])
    v_expr = R * sp.Matrix(list(map(constant, ptr.direction)))
    n_expr = R * sp.Matrix(list(map(constant, ptr.normal)))
    r, v, w, y = symbols("r", 3), symbols("v", 3), symbols("w", 2), symbols("y", 3)
    a = camera.image_point(sp.Matrix(r))
    direction = camera.image_direction(sp.Matrix(r), sp.Matrix(v))
    bindings = (tuple(zip(r, r_expr[:3])) + tuple(zip(v, v_expr)) +
                ((y[0], a[0] / r[2]), (y[1], a[1] / r[2]), (w[0], direction[0]), (w[1], direction[1]),
                 (y[2], sp.atan2(w[1], w[0]))))
    facing = sum((ri * ni for ri, ni in zip(r, n_expr)), sp.Integer(0))
    visible = [Condition(camera.depth(sp.Matrix(r)), "the pointer in front of the camera"),
               Condition(facing, "the tip facing the camera, r^T R n > 0 (23)", 1)]
    for i in range(2):
        visible.append(Condition(y[i] - sp.Float(cam.y_min[i]), f"the pointer inside the image edge y_min[{i}]", 2))
        visible.append(Condition(sp.Float(cam.y_max[i]) - y[i], f"the pointer inside the image edge y_max[{i}]", 2))
    paper = {"y_min": list(cam.y_min), "y_max": list(cam.y_max), "A": [list(row) for row in cam.A],
             "alpha": list(cam.alpha)}
    return Geometry(q=q, coordinates=cfg.joints, bindings=bindings, y=y, visible=tuple(visible),
                    limits=_limit_conditions(q, cfg.limits, cfg.joints),
                    image_box=((0, cam.y_min[0], cam.y_max[0]), (1, cam.y_min[1], cam.y_max[1])),
                    image_angles=(2,), paper=paper, pose_bindings=pose_bindings, pose_jacobian=pose_jacobian,
                    is_chain=True)


def _joint_space(spec: Spec) -> Geometry:
    """Joints measured directly: y = q; bounded joints make the image box, the others circles."""
    cfg = spec.configuration
    q = symbols("q", cfg.dimension)
    y = symbols("y", cfg.dimension)
    box = tuple((i, b[0], b[1]) for i, b in enumerate(cfg.bounds) if b is not None)
    angles = tuple(i for i, b in enumerate(cfg.bounds) if b is None)
    return Geometry(q=q, coordinates=cfg.coordinates, bindings=tuple(zip(y, q)), y=y, visible=(),
                    image_box=box, image_angles=angles)


def _planar(spec: Spec) -> Geometry:
    """Section 4.1: SE(2) body, three collinear features, planar pinhole camera.

    ^c p_i = H ^b p_i = (T_x + l_i cos theta, T_y + l_i sin theta), and the camera map (17) is
    y_i = pi(^c p_i) = (T_x + l_i cos theta) / (T_y + l_i sin theta).
    """
    q = symbols("q", 3)
    camera = Pinhole1D(spec.camera.alpha_min, spec.camera.alpha_max)
    H = se2_pose(sp.Matrix(q))
    points = [H * p for p in collinear_points(spec.features.l)]
    n = len(points)
    lateral, depth, y = symbols("lateral", n), symbols("depth", n), symbols("y", n)
    bindings = tuple((lateral[i], p[0]) for i, p in enumerate(points)) + \
        tuple((depth[i], camera.depth(p)) for i, p in enumerate(points)) + \
        tuple((y[i], camera.project(sp.Matrix([lateral[i], depth[i]]))) for i in range(n))
    visible = [Condition(depth[i], f"feature {i + 1} in front of the camera") for i in range(n)]
    visible.append(Condition(se2_facing(sp.Matrix(q)), "features facing the camera, v(H) > 0", 1))
    for i in range(n):
        visible.append(Condition(y[i] - sp.Float(camera.y_min), f"feature {i + 1} right of the FOV edge y_min", 2))
        visible.append(Condition(sp.Float(camera.y_max) - y[i], f"feature {i + 1} left of the FOV edge y_max", 2))
    paper = {"l": list(spec.features.l), "alpha": [camera.alpha_min, camera.alpha_max],
             "y_min": camera.y_min, "y_max": camera.y_max}
    return Geometry(q=q, coordinates=spec.configuration.coordinates, bindings=bindings, y=y,
                    visible=tuple(visible), image_edges=(camera.y_min, camera.y_max), paper=paper)
