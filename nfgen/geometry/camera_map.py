"""The camera map c = pi o h (eq. (5)) and the visible set V = F ∩ W for each example."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.geometry.camera import Pinhole1D
from nfgen.geometry.features import collinear_points
from nfgen.geometry.kinematics import se2_facing, se2_pose
from nfgen.spec.model import Spec
from nfgen.symbolic import Bindings, inline, symbols, total_jacobian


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
class Geometry:
    """Symbolic camera map and visible set of one spec.

    ``q`` are the configuration symbols (q0, q1, ...).  ``bindings`` are the named
    intermediates of the camera map, in q and each other: camera-frame coordinates, depths, and
    last the image coordinates ``y`` (y0, y1, ...) themselves, so y = c(q) reads through them.
    ``visible`` holds the conditions of V in the order they are checked: depths first (they
    make the projection defined), then facing, then the field of view.
    """

    q: tuple[sp.Symbol, ...]
    coordinates: tuple[str, ...]
    bindings: Bindings
    y: tuple[sp.Symbol, ...]
    visible: tuple[Condition, ...]
    image_edges: tuple[float, float]

    @property
    def nq(self) -> int:
        return len(self.q)

    @property
    def ny(self) -> int:
        return len(self.y)

    @property
    def camera_map(self) -> sp.Matrix:
        """c(q) as one column of expressions in q alone."""
        return sp.Matrix([inline(s, self.bindings) for s in self.y])

    @property
    def camera_jacobian(self) -> sp.Matrix:
        """Dc(q), by the chain rule through the named intermediates."""
        return total_jacobian(self.y, self.q, self.bindings)


def build_geometry(spec: Spec) -> Geometry:
    """Dispatch on the spec's kinds (only Example 1, Section 4.1, so far)."""
    return _planar(spec)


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
    return Geometry(q=q, coordinates=spec.configuration.coordinates, bindings=bindings, y=y,
                    visible=tuple(visible), image_edges=(camera.y_min, camera.y_max))
