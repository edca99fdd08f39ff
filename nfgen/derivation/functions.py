"""The generated functions of the contract, as symbolic expressions (Section 4).

Each function is written through the paper's named intermediates: y = c(q), z = g(y), and the
model space's own (the collar gaps), which `kernel.lower` keeps as atoms.  Derivatives follow
the structure the paper gives, each factor from its own small expression:
D_q phi^T = Dc^T Dg^T Dphi~^T (Section 4), with Dc the Jacobian of the camera map alone and
Dphi~ the gradient of the model NF alone; the composition is a matrix product.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from nfgen.derivation.kernel import Arg, Check, FunctionDef, Kernel, lower
from nfgen.geometry import Geometry
from nfgen.model_space import ModelSpace
from nfgen.spec.model import Spec
from nfgen.symbolic import constant_matrix, symbols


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


def _checks(conditions, error: str) -> list[Check]:
    """One guard per stage of ``conditions`` (in stage order), each returning ``error``."""
    stages = sorted({c.stage for c in conditions})
    return [Check(tuple(c.expr for c in conditions if c.stage == s), error) for s in stages]


def derive(spec: Spec, geometry: Geometry, model: ModelSpace) -> Derivation:
    q = geometry.q
    nq, ny, nz = geometry.nq, geometry.ny, model.nz
    qd = symbols("qd", nq)
    arg_q = Arg("q", (nq,), q)
    arg_qd = Arg("qdot", (nq,), qd)
    arg_y = Arg("y", (ny,), model.y)
    arg_z = Arg("z", (nz,), model.z)

    y, z = sp.Matrix(model.y), sp.Matrix(model.z)
    Dc = geometry.camera_jacobian                            # Dc(q), in q and c's intermediates
    g = model.image_to_model                                 # g(y)
    Dg = g.jacobian(y)                                       # Dg(y), in y
    grad_model = model.nf_gradient                           # Dphi~^T, in z
    grad_q = Dc.T * (Dg.T * grad_model)                      # D_q phi^T = Dc^T Dg^T Dphi~^T

    # layers of named intermediates: y = c(q); the image space's; z = g(y); the model space's
    camera = (geometry.bindings,)
    image = camera + (model.image_bindings,)
    of_q = image + (tuple(zip(model.z, g)), model.model_bindings)

    visible = _checks(geometry.visible, "NOT_VISIBLE")
    in_image = _checks(model.image_space, "OUTSIDE_DOMAIN")
    in_d = _checks(geometry.limits, "OUTSIDE_DOMAIN") + visible + in_image   # D = c^-1(I_rho) in V and R
    in_z = _checks(model.interior, "OUTSIDE_MODEL")

    minv = constant_matrix(np.linalg.inv(np.array(spec.controller.metric)))
    kd = constant_matrix(spec.controller.Kd)
    step = -minv * grad_q                                    # (12)
    control = -grad_q - kd * sp.Matrix(qd)                   # (13)

    def fn(name, doc, inputs, bindings, checks, outputs, returns_bool=False):
        return FunctionDef(name, doc, tuple(inputs), tuple(bindings), tuple(checks), tuple(outputs), returns_bool)

    defs = [
        fn("camera_map", "Camera map y = c(q), eqs. (5), (17).", [arg_q], camera, visible,
           [(Arg("y", (ny,)), _column(y))]),
        fn("camera_jacobian", "Camera Jacobian Dc(q), shape (NY, NQ).", [arg_q], camera, visible,
           [(Arg("J", (ny, nq)), _matrix(Dc))]),
        fn("image_to_model", "Change of coordinates z = g(y) from the image space I_rho to the model space Z.",
           [arg_y], (model.image_bindings,), in_image, [(Arg("z", (nz,)), _column(g))]),
        fn("model_map", "Model coordinates z = g(c(q)).", [arg_q], image, in_d,
           [(Arg("z", (nz,)), _column(g))]),
        fn("model_map_jacobian", "D(g o c)(q) = Dg Dc, shape (NZ, NQ).", [arg_q], image, in_d,
           [(Arg("J", (nz, nq)), _matrix(Dg * Dc))]),
        fn("model_nf", "Model navigation function phi~(z), eq. (21) (ordered interval) or (37) (box-torus).",
           [arg_z], (model.model_bindings,), in_z, [(Arg("phi", (1,)), (model.nf,))]),
        fn("model_nf_gradient", "Gradient Dphi~(z)^T of the model navigation function.", [arg_z],
           (model.model_bindings,), in_z, [(Arg("grad", (nz,)), _column(grad_model))]),
        fn("nf", "Navigation function phi(q) = phi~(g(c(q))) on D.", [arg_q], of_q, in_d,
           [(Arg("phi", (1,)), (model.nf,))]),
        fn("nf_gradient", "D_q phi^T = Dc^T Dg^T Dphi~^T.", [arg_q], of_q, in_d,
           [(Arg("grad", (nq,)), _column(grad_q))]),
        fn("in_domain", "True iff q lies in the interior of the safe set D = c^-1(I_rho), eq. (19).",
           [arg_q], image, in_d, [], returns_bool=True),
        fn("gradient_step", "First-order field qdot = -M^-1 D_q phi^T, eq. (12).", [arg_q], of_q, in_d,
           [(Arg("qdot", (nq,)), _column(step))]),
        fn("control", "Control u = -D_q phi^T - K_d qdot, eq. (13).", [arg_q, arg_qd], of_q, in_d,
           [(Arg("u", (nq,)), _column(control))]),
    ]
    return Derivation(kernels=tuple(lower(d) for d in defs), nq=nq, ny=ny, nz=nz)
