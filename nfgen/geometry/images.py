"""The image of a feature kind under its camera, written in the pose H of `nfgen.geometry.poses`
(Section 2: c = pi o h, this is pi with the visible set V = F ∩ W).

Each builder returns a `FeatureImage`: the named intermediates from H to the image coordinates
y, the conditions of V in the order they are checked (depths first, then facing, then the
field of view), and what the model space reads: the image coordinates bounded by the image
edges (``box``) and those on a circle (``angles``).  ``IMAGES`` is the registry, looked up by
``features.kind``; ``FRAME_OFFSET`` names the kinds that put the body frame at their centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.geometry.camera import PerspectiveProjection, PlanarProjection
from nfgen.geometry.conditions import Condition
from nfgen.geometry.features import collinear_points as collinear_body_points, smallest_enclosing_circle
from nfgen.geometry.poses import Pose
from nfgen.spec.model import Spec
from nfgen.symbolic import Bindings, constant, symbols


@dataclass(frozen=True)
class FeatureImage:
    """``bindings`` from the pose to ``y`` (last); ``visible`` the conditions of V; ``box`` the
    (index, lower, upper) of image coordinates bounded by the image edges, ``angles`` the
    indices on a circle, ``edges`` a 1-D camera's (y_min, y_max); ``rho`` and ``body_points``
    coplanar points' enclosing radius and points centred at p_c."""

    bindings: Bindings
    y: tuple[sp.Symbol, ...]
    visible: tuple[Condition, ...]
    box: tuple[tuple[int, float, float], ...] = ()
    angles: tuple[int, ...] = ()
    edges: tuple[float, float] = (0.0, 0.0)
    rho: float = 0.0
    body_points: tuple[tuple[float, float], ...] = ()


def collinear_points(spec: Spec, pose: Pose) -> FeatureImage:
    """Section 4.1: three collinear features on an SE(2) body, planar pinhole camera: ^c p_i =
    H ^b p_i, y_i = pi(^c p_i) = (T_x + l_i cos theta) / (T_y + l_i sin theta) (17)."""
    camera = PlanarProjection(spec.camera.alpha_min, spec.camera.alpha_max)
    H = pose.H
    points = [H * p for p in collinear_body_points(spec.features.l)]
    n = len(points)
    lateral, depth, y = symbols("lateral", n), symbols("depth", n), symbols("y", n)
    bindings = tuple((lateral[i], p[0]) for i, p in enumerate(points)) + \
        tuple((depth[i], camera.depth(p)) for i, p in enumerate(points)) + \
        tuple((y[i], camera.project(sp.Matrix([lateral[i], depth[i]]))) for i in range(n))
    visible = [Condition(depth[i], f"feature {i + 1} in front of the camera") for i in range(n)]
    # v(H) = T . (body y-axis) = T_y cos(theta) - T_x sin(theta) > 0 iff the features face the camera
    facing = H[0, 1] * H[0, 2] + H[1, 1] * H[1, 2]
    visible.append(Condition(facing, "features facing the camera, v(H) > 0", 1))
    for i in range(n):
        visible.append(Condition(y[i] - sp.Float(camera.y_min), f"feature {i + 1} right of the FOV edge y_min", 2))
        visible.append(Condition(sp.Float(camera.y_max) - y[i], f"feature {i + 1} left of the FOV edge y_max", 2))
    return FeatureImage(bindings, y, tuple(visible), edges=(camera.y_min, camera.y_max))


def pointer(spec: Spec, pose: Pose) -> FeatureImage:
    """Section 4.2: a pointer on the body, r = H ^b r and v = R ^b v in the camera frame; the camera
    map (24) is c = (pi(r), angle of [D pi(r)] v), the angle by atan2, in (-pi, pi]."""
    cam, ptr = spec.camera, spec.features
    camera = PerspectiveProjection(cam.A)
    H = pose.H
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
    return FeatureImage(bindings, y, tuple(visible), box=((0, cam.y_min[0], cam.y_max[0]),
                                                          (1, cam.y_min[1], cam.y_max[1])), angles=(2,))


def coplanar_centre(spec: Spec) -> tuple[float, float]:
    """p_c, the centre of the points' smallest enclosing circle, where the body frame sits."""
    return smallest_enclosing_circle(spec.features.points)[0]


def coplanar_points(spec: Spec, pose: Pose) -> FeatureImage:
    """Section 4.3: N >= 4 coplanar points on the body, the body frame at the centre p_c of their
    smallest enclosing circle, seen by a perspective camera: Y = A Pi H Lambda^T B (28)."""
    cam = spec.camera
    (cx, cy), rho = smallest_enclosing_circle(spec.features.points)
    H = pose.H
    body = [(x - cx, y - cy) for x, y in spec.features.points]
    camera = PerspectiveProjection(cam.A)
    n = len(body)
    p = [symbols(f"p{i}_", 3) for i in range(n)]
    y = symbols("y", 2 * n)
    bindings = []
    for i, (bx, by) in enumerate(body):
        point = H * sp.Matrix([constant(bx), constant(by), 0, 1])
        bindings += list(zip(p[i], point[:3]))
    for i in range(n):
        u, v = camera.image_point(sp.Matrix(p[i]))
        bindings += [(y[2 * i], u / p[i][2]), (y[2 * i + 1], v / p[i][2])]
    facing = H[0, 2] * H[0, 3] + H[1, 2] * H[1, 3] + H[2, 2] * H[2, 3]      # v(H) = r_3^T T
    visible = [Condition(p[i][2], f"feature {i + 1} in front of the camera") for i in range(n)]
    visible.append(Condition(facing, "the face towards the camera, v(H) = r_3^T T > 0", 1))
    for i in range(n):
        for j in range(2):
            visible.append(Condition(y[2 * i + j] - sp.Float(cam.y_min[j]), f"feature {i + 1} inside y_min[{j}]", 2))
            visible.append(Condition(sp.Float(cam.y_max[j]) - y[2 * i + j], f"feature {i + 1} inside y_max[{j}]", 2))
    return FeatureImage(tuple(bindings), y, tuple(visible), rho=rho, body_points=tuple(body))


def joints(spec: Spec, pose: Pose) -> FeatureImage:
    """Joints measured directly: y = q; bounded joints make the image box, the others circles."""
    cfg = spec.configuration
    y = symbols("y", cfg.dimension)
    box = tuple((i, b[0], b[1]) for i, b in enumerate(cfg.bounds) if b is not None)
    angles = tuple(i for i, b in enumerate(cfg.bounds) if b is None)
    return FeatureImage(tuple(zip(y, pose.q)), y, (), box=box, angles=angles)


#: features.kind -> the builder of its image ("joints": a joint_space configuration, no features).
IMAGES = {"collinear_points": collinear_points, "pointer": pointer, "coplanar_points": coplanar_points,
          "joints": joints}
#: The feature kinds whose body frame sits at their centre (the pose c^-1 recovers is that frame's).
FRAME_OFFSET = {"coplanar_points": coplanar_centre}
