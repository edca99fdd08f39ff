"""The camera map c = pi o h (eq. (5)) and the visible set V = F ∩ W for each example."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.geometry.camera import Pinhole1D
from nfgen.geometry.features import collinear_points
from nfgen.geometry.kinematics import se2_facing, se2_pose
from nfgen.spec.model import Spec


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

    ``q`` are the configuration symbols (q0, q1, ...), ``camera_map`` the column c(q), and
    ``visible`` the conditions of V in the order they are checked: depths first (they make the
    projection defined), then facing, then the field of view.
    """

    q: tuple[sp.Symbol, ...]
    coordinates: tuple[str, ...]
    camera_map: sp.Matrix
    visible: tuple[Condition, ...]
    image_edges: tuple[float, float]

    @property
    def nq(self) -> int:
        return len(self.q)

    @property
    def ny(self) -> int:
        return self.camera_map.rows


def symbols(prefix: str, n: int) -> tuple[sp.Symbol, ...]:
    return tuple(sp.Symbol(f"{prefix}{i}", real=True) for i in range(n))


def build_geometry(spec: Spec) -> Geometry:
    """Dispatch on the spec's kinds (only Example 1, Section 4.1, so far)."""
    return _planar(spec)


def _planar(spec: Spec) -> Geometry:
    """Section 4.1: SE(2) body, three collinear features, planar pinhole camera.

    c(H) = [pi(H ^b p_1), pi(H ^b p_2), pi(H ^b p_3)], eq. (17), with
    pi(H ^b p_i) = (T_x + l_i cos theta) / (T_y + l_i sin theta).
    """
    q = symbols("q", 3)
    camera = Pinhole1D(spec.camera.alpha_min, spec.camera.alpha_max)
    H = se2_pose(sp.Matrix(q))
    points = [H * p for p in collinear_points(spec.features.l)]
    y = sp.Matrix([camera.project(p) for p in points])
    visible = [Condition(camera.depth(p), f"feature {i + 1} in front of the camera") for i, p in enumerate(points)]
    visible.append(Condition(se2_facing(sp.Matrix(q)), "features facing the camera, v(H) > 0", 1))
    for i in range(y.rows):
        visible.append(Condition(y[i] - sp.Float(camera.y_min), f"feature {i + 1} right of the FOV edge y_min", 2))
        visible.append(Condition(sp.Float(camera.y_max) - y[i], f"feature {i + 1} left of the FOV edge y_max", 2))
    return Geometry(q=q, coordinates=spec.configuration.coordinates, camera_map=y, visible=tuple(visible),
                    image_edges=(camera.y_min, camera.y_max))
