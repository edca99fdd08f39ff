"""The plant of (11) as named intermediates: `Plant` (M(q), g(q) and C(q, qdot) qdot), `Named`
(layers of intermediates built up one symbol at a time) and the inertia tensors the chain and
the free body share."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.symbolic import Bindings, constant, matmul

@dataclass(frozen=True)
class Plant:
    """M(q), g(q) and C(q, qdot) qdot in named intermediates.

    ``layers`` are in q (shared by the three), ``mass_layers`` and ``gravity_layers`` after them
    for M and g, ``velocity_layers`` in q and qdot (the Coriolis pass); ``conditions`` must hold for the chart to be defined (a free body's T_z > 0).
    ``reflected`` is the motor inertia G^2 J_m on each joint (already in M), ``viscous`` the
    joint-side viscous friction G^2 B of each joint (not in C: the plant adds it)."""

    qd: tuple[sp.Symbol, ...]
    layers: tuple[Bindings, ...]
    mass_layers: tuple[Bindings, ...]
    mass_matrix: sp.Matrix
    gravity_layers: tuple[Bindings, ...]
    gravity: tuple[sp.Expr, ...]
    velocity_layers: tuple[Bindings, ...]
    coriolis: tuple[sp.Expr, ...]
    conditions: tuple = ()
    reflected: tuple[float, ...] = ()
    viscous: tuple[float, ...] = ()


class Named:
    """Named intermediates ``prefix{index}``: a vector of expressions becomes a column of symbols
    (constant entries stay inline), and the bindings collect in order."""

    def __init__(self):
        self.bindings: list[tuple[sp.Symbol, sp.Expr]] = []

    def vector(self, name: str, exprs) -> sp.Matrix:
        out = []
        for i, e in enumerate(exprs):
            e = sp.sympify(e)
            if e.is_number or e.is_Symbol:
                out.append(e)
            else:
                s = sp.Symbol(f"{name}_{i}", real=True)
                self.bindings.append((s, e))
                out.append(s)
        return sp.Matrix(out)

    def symmetric(self, name: str, S: sp.Matrix) -> sp.Matrix:
        """A symmetric 3 x 3 matrix with its six entries named (``vector`` of S_00, S_11, S_22,
        S_01, S_12, S_02), rebuilt from them."""
        e = self.vector(name, [S[0, 0], S[1, 1], S[2, 2], S[0, 1], S[1, 2], S[0, 2]])
        return sp.Matrix([[e[0], e[3], e[5]], [e[3], e[1], e[4]], [e[5], e[4], e[2]]])

    def layer(self) -> Bindings:
        out, self.bindings = tuple(self.bindings), []
        return out



def world_inertia(R: sp.Matrix, inertia) -> sp.Matrix:
    """R I R^T: a body's inertia about its centre of mass in the frame R is written in."""
    ixx, iyy, izz, ixy, iyz, ixz = (constant(v) for v in inertia)
    I = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return matmul(R, I, R.T)


def body_inertia(inertia) -> sp.Matrix:
    return world_inertia(sp.eye(3), inertia)
