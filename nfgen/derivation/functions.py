"""The generated functions of the contract, as symbolic expressions (Section 4).

Derivatives are built through the structure the paper gives, each factor from its own small
expression:  D_q phi^T = Dc^T Dg^T Dphi~^T  (Section 4), with Dc the Jacobian of the camera map
alone and Dphi~ the gradient of the model NF alone; the composition is a matrix product and
CSE (in `kernel.lower`) shares what the factors have in common.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from nfgen.derivation.kernel import Arg, Check, FunctionDef, Kernel, lower
from nfgen.geometry import Geometry
from nfgen.geometry.camera_map import symbols
from nfgen.model_space import ModelSpace
from nfgen.spec.model import Spec


@dataclass(frozen=True)
class Derivation:
    """Everything the render stage needs: the kernels and the dimensions."""

    kernels: tuple[Kernel, ...]
    nq: int
    ny: int
    nz: int


def _column(exprs) -> tuple[sp.Expr, ...]:
    return tuple(sp.Matrix(exprs))


def _matrix(m: sp.Matrix) -> tuple[sp.Expr, ...]:
    return tuple(m[i, j] for i in range(m.rows) for j in range(m.cols))


def _const(rows) -> sp.Matrix:
    return sp.Matrix([[sp.Float(v) if v != 0 else sp.Integer(0) for v in row] for row in rows])


def _checks(conditions, error: str, subs=None) -> list[Check]:
    """One guard per stage of ``conditions`` (in stage order), each returning ``error``."""
    stages = sorted({c.stage for c in conditions})
    return [Check(tuple(c.expr.xreplace(subs) if subs else c.expr for c in conditions if c.stage == s), error)
            for s in stages]


def derive(spec: Spec, geometry: Geometry, model: ModelSpace) -> Derivation:
    q = geometry.q
    nq, ny, nz = geometry.nq, geometry.ny, model.nz
    qd = symbols("qd", nq)
    arg_q = Arg("q", (nq,), q)
    arg_qd = Arg("qdot", (nq,), qd)
    arg_y = Arg("y", (ny,), model.y)
    arg_z = Arg("z", (nz,), model.z)

    c = geometry.camera_map                                  # c(q), eq. (17)
    Dc = c.jacobian(sp.Matrix(q))                            # Dc(q)
    g = model.image_to_model                                 # g(y)
    Dg = g.jacobian(sp.Matrix(model.y))                      # Dg(y)
    at_c = dict(zip(model.y, c))
    g_c = g.xreplace(at_c)                                   # g(c(q))
    Dg_c = Dg.xreplace(at_c)
    D_gc = Dg_c * Dc                                         # D(g o c) = Dg Dc
    grad_model = sp.Matrix([model.nf]).jacobian(sp.Matrix(model.z)).T   # Dphi~^T
    at_gc = dict(zip(model.z, g_c))
    nf_q = model.nf.xreplace(at_gc)                           # phi = phi~ o g o c
    grad_q = Dc.T * (Dg_c.T * grad_model.xreplace(at_gc))     # D_q phi^T = Dc^T Dg^T Dphi~^T

    visible = _checks(geometry.visible, "NOT_VISIBLE")
    in_image = _checks(model.image_space, "OUTSIDE_DOMAIN")
    in_d = _checks(model.image_space, "OUTSIDE_DOMAIN", at_c)
    in_z = _checks(model.interior, "OUTSIDE_MODEL")

    minv = _const(np.linalg.inv(np.array(spec.controller.metric)))
    kd = _const(spec.controller.Kd)
    step = -minv * grad_q                                     # (12)
    control = -grad_q - kd * sp.Matrix(qd)                    # (13)

    def fn(name, doc, inputs, checks, outputs, returns_bool=False):
        return FunctionDef(name, doc, tuple(inputs), tuple(c for group in checks for c in group), tuple(outputs),
                           returns_bool)

    defs = [
        fn("camera_map", "Camera map y = c(q), eqs. (5), (17).", [arg_q], [visible],
           [(Arg("y", (ny,)), _column(c))]),
        fn("camera_jacobian", "Camera Jacobian Dc(q), shape (NY, NQ).", [arg_q], [visible],
           [(Arg("J", (ny, nq)), _matrix(Dc))]),
        fn("image_to_model", "Change of coordinates z = g(y) from the image space I_rho to the model space Z.",
           [arg_y], [in_image], [(Arg("z", (nz,)), _column(g))]),
        fn("model_map", "Model coordinates z = g(c(q)).", [arg_q], [visible, in_d],
           [(Arg("z", (nz,)), _column(g_c))]),
        fn("model_map_jacobian", "D(g o c)(q) = Dg Dc, shape (NZ, NQ).", [arg_q], [visible, in_d],
           [(Arg("J", (nz, nq)), _matrix(D_gc))]),
        fn("model_nf", "Model navigation function phi~(z), eq. (21) (ordered interval) or (37) (box-torus).",
           [arg_z], [in_z], [(Arg("phi", (1,)), (model.nf,))]),
        fn("model_nf_gradient", "Gradient Dphi~(z)^T of the model navigation function.", [arg_z], [in_z],
           [(Arg("grad", (nz,)), _column(grad_model))]),
        fn("nf", "Navigation function phi(q) = phi~(g(c(q))) on D.", [arg_q], [visible, in_d],
           [(Arg("phi", (1,)), (nf_q,))]),
        fn("nf_gradient", "D_q phi^T = Dc^T Dg^T Dphi~^T.", [arg_q], [visible, in_d],
           [(Arg("grad", (nq,)), _column(grad_q))]),
        fn("in_domain", "True iff q lies in the interior of the safe set D = c^-1(I_rho), eq. (19).",
           [arg_q], [visible, in_d], [], returns_bool=True),
        fn("gradient_step", "First-order field qdot = -M^-1 D_q phi^T, eq. (12).", [arg_q], [visible, in_d],
           [(Arg("qdot", (nq,)), _column(step))]),
        fn("control", "Control u = -D_q phi^T - K_d qdot, eq. (13).", [arg_q, arg_qd], [visible, in_d],
           [(Arg("u", (nq,)), _column(control))]),
    ]
    return Derivation(kernels=tuple(lower(d) for d in defs), nq=nq, ny=ny, nz=nz)
