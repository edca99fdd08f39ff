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

from nfgen.derivation.composites import Composite
from nfgen.derivation.kernel import Arg, Check, FunctionDef, Kernel, lower
from nfgen.geometry import Geometry
from nfgen.geometry.kinematics import body_jacobian, body_twist_derivatives
from nfgen.geometry import Condition
from nfgen.model_space import ModelSpace
from nfgen.model_space.spatial import RECOVERY_BAND, STEP_MARGIN, TRUST_RADIUS
from nfgen.runtime import closure
from nfgen.spec.model import Spec
from nfgen.symbolic import constant_matrix, symbols, total_jacobian


#: How the docstring of nf names the joint-limit terms.
LIMITS_DOC = ", with the joint limits as obstacles: phi = sigma(phi-bar + beta(q)) (37)."


@dataclass(frozen=True)
class Derivation:
    """Everything the render stage needs: the kernels, the composite functions built on them
    (`composites`) and the dimensions.  Every name a composite calls must exist: a kernel of
    this derivation, a composite before it, or a runtime routine (checked here, at generation)."""

    kernels: tuple[Kernel, ...]
    nq: int
    ny: int
    nz: int
    spatial: bool = False
    composites: tuple[Composite, ...] = ()

    def __post_init__(self):
        kernels = {k.name for k in self.kernels}
        before: set[str] = set()
        for c in self.composites:
            missing = [k for k in c.kernels if k not in kernels] + [k for k in c.composites if k not in before]
            if missing:
                raise ValueError(f"composite {c.name} calls {', '.join(missing)}, which the derivation does not define")
            closure(c.runtime)              # KeyError naming an unknown runtime routine
            before.add(c.name)

    def kernel(self, name: str) -> Kernel:
        return next(k for k in self.kernels if k.name == name)


def _column(exprs) -> tuple[sp.Expr, ...]:
    return tuple(sp.Matrix(exprs))


def _matrix(m: sp.Matrix) -> tuple[sp.Expr, ...]:
    return tuple(m[i, j] for i in range(m.rows) for j in range(m.cols))


def _checks(conditions, error: str) -> list[Check]:
    """One guard per stage of ``conditions`` (in stage order), each returning ``error``."""
    stages = sorted({c.stage for c in conditions})
    return [Check(tuple(c.expr for c in conditions if c.stage == s), error) for s in stages]


def fn(name, doc, inputs, bindings, checks, outputs, returns_bool=False, public=True) -> FunctionDef:
    """A FunctionDef from lists (``checks`` in the order they are tested)."""
    return FunctionDef(name, doc, tuple(inputs), tuple(bindings), tuple(checks), tuple(outputs), returns_bool, public)


def domain_of_q(geometry: Geometry, model: ModelSpace):
    """The layers of intermediates from q and the ordered conditions of the safe set D.

    Examples 1 and 2: D = c^-1(I_rho) within V (and the joint limits), read through y = c(q).
    Example 3: D = F' ∩ W'' = (f o h)^-1 of the interior of Z (Section 4.3.3).
    """
    if model.spatial is not None:
        layers = model.spatial.from_q + (model.model_bindings,)
        conditions = model.spatial.q_front + model.interior
        return layers, _checks(model.spatial.q_front, "OUTSIDE_DOMAIN") + _checks(model.interior, "OUTSIDE_DOMAIN"), \
            conditions
    # then the interior of Z as the NF computes it from z = g(y): where g rounds a point of I_rho
    # onto the face z_i = +-1 (y_1 = 20.000000000000011 gave z_1 = -1 exactly), D's test agrees
    # with the NF to the last bit instead of letting it divide by sqrt(0)
    layers = (geometry.q_bindings, model.image_bindings, tuple(zip(model.z, model.image_to_model)), model.model_bindings)
    checks = _checks(geometry.limits, "OUTSIDE_DOMAIN") + _checks(geometry.visible, "NOT_VISIBLE") + \
        _checks(model.image_space, "OUTSIDE_DOMAIN") + _checks(model.interior, "OUTSIDE_DOMAIN")
    return layers, checks, geometry.limits + geometry.visible + model.image_space + model.interior


def nf_of_q(model: ModelSpace, pull, at=None):
    """phi(q) and D_q phi^T, with a chain's joint-limit terms (`model_space.joint_limits`).

    ``pull`` takes a column in z to its pull-back in q (D(g o c)^T times it, however factored).
    Without limits phi = phi~ o g o c and D_q phi^T = pull(Dphi~^T) (Section 4).  With limits
    phi = sigma(phi-bar + beta) and D_q phi^T = (pull(Dphi-bar^T) + D_q beta^T) / (1 + phi-bar +
    beta)^2.  ``at`` renames the model coordinates (to those measured through the image).
    Returns (the extra layers of intermediates, after the model's, phi, D_q phi^T).
    """
    if model.limits is None:
        return (), model.nf, pull(model.nf_gradient.xreplace(at or {}))
    total = sp.Symbol("phi_total", real=True)
    layers, gradient_bar = phi_bar_gradient_of_q(model, pull, at)
    layers += (((total, model.phi_bar + model.limits.beta),),)
    return layers, total / (1 + total), gradient_bar / (1 + total) ** 2


def phi_bar_gradient_of_q(model: ModelSpace, pull, at=None):
    """D_q phi-bar^T = pull(Dphi-bar^T) (+ D_q beta^T for joint limits), the numerator of D_q phi^T
    in `nf_of_q`, and the layers of the limit terms it reads.  ``pull`` and ``at`` as there."""
    gradient = pull(model.phi_bar_gradient.xreplace(at or {}))
    if model.limits is None:
        return (), gradient
    return (model.limits.bindings,), gradient + model.limits.gradient


def _controllers(spec: Spec, grad_q: sp.Matrix, qd) -> tuple[sp.Matrix, sp.Matrix]:
    """The first-order field (12) and the damped control (13)."""
    minv = constant_matrix(np.linalg.inv(np.array(spec.controller.metric)))
    kd = constant_matrix(spec.controller.Kd)
    return -minv * grad_q, -grad_q - kd * sp.Matrix(qd)


def derive(spec: Spec, geometry: Geometry, model: ModelSpace) -> Derivation:
    if model.spatial is not None:
        return _derive_spatial(spec, geometry, model)
    q = geometry.q
    nq, ny, nz = geometry.nq, geometry.ny, model.nz
    qd = symbols("qd", nq)
    arg_q = Arg("q", (nq,), q)
    arg_qd = Arg("qdot", (nq,), qd)
    arg_y = Arg("y", (ny,), model.y)
    arg_z = Arg("z", (nz,), model.z)

    y = sp.Matrix(model.y)
    Dc = geometry.camera_jacobian                            # Dc(q), in q and c's intermediates
    g = model.image_to_model                                 # g(y)
    Dg = g.jacobian(y)                                       # Dg(y), in y
    grad_model = model.nf_gradient                           # Dphi~^T, in z
    limit_layers, nf_q, grad_q = nf_of_q(model, lambda col: Dc.T * (Dg.T * col))   # D_q phi^T = Dc^T Dg^T Dphi~^T

    # layers of named intermediates: y = c(q); the image space's; z = g(y); the model space's
    camera = (geometry.q_bindings,)
    image, in_d, _ = domain_of_q(geometry, model)           # D = c^-1(I_rho) in V and R, z = g(y) in Z
    of_q = image + limit_layers

    visible = _checks(geometry.visible, "NOT_VISIBLE")
    in_image = _checks(model.image_space, "OUTSIDE_DOMAIN")
    in_z = _checks(model.interior, "OUTSIDE_MODEL")

    step, control = _controllers(spec, grad_q, qd)

    defs = [
        fn("camera_map", "Camera map y = c(q), eqs. (5), (17).", [arg_q], camera, visible,
           [(Arg("y", (ny,)), _column(y))]),
        fn("camera_jacobian", "Camera Jacobian Dc(q), shape (NY, NQ).", [arg_q], camera, visible,
           [(Arg("J", (ny, nq)), _matrix(Dc))]),
        fn("image_to_model", "Change of coordinates z = g(y) from the image space I_rho to the model space Z.",
           [arg_y], (model.image_bindings, tuple(zip(model.z, g)), model.model_bindings),
           in_image + _checks(model.interior, "OUTSIDE_DOMAIN"), [(Arg("z", (nz,)), _column(g))]),
        fn("model_map", "Model coordinates z = g(c(q)).", [arg_q], image, in_d,
           [(Arg("z", (nz,)), _column(g))]),
        fn("model_map_jacobian", "D(g o c)(q) = Dg Dc, shape (NZ, NQ).", [arg_q], image, in_d,
           [(Arg("J", (nz, nq)), _matrix(Dg * Dc))]),
        fn("model_nf", "Model navigation function phi~(z), eq. (21) (ordered interval) or (37) (box-torus).",
           [arg_z], (model.model_bindings,), in_z, [(Arg("phi", (1,)), (model.nf,))]),
        fn("model_nf_gradient", "Gradient Dphi~(z)^T of the model navigation function.", [arg_z],
           (model.model_bindings,), in_z, [(Arg("grad", (nz,)), _column(grad_model))]),
        fn("nf", "Navigation function phi(q) = phi~(g(c(q))) on D" + (LIMITS_DOC if model.limits else "."),
           [arg_q], of_q, in_d, [(Arg("phi", (1,)), (nf_q,))]),
        fn("nf_gradient", "D_q phi^T = Dc^T Dg^T Dphi~^T" + (" (+ the limit terms)." if model.limits else "."),
           [arg_q], of_q, in_d,
           [(Arg("grad", (nq,)), _column(grad_q))]),
        fn("in_domain", "True iff q lies in the interior of the safe set D = c^-1(I_rho), eq. (19).",
           [arg_q], image, in_d, [], returns_bool=True),
        fn("gradient_step", "First-order field qdot = -M^-1 D_q phi^T, eq. (12).", [arg_q], of_q, in_d,
           [(Arg("qdot", (nq,)), _column(step))]),
        fn("control", "Control u = -D_q phi^T - K_d qdot, eq. (13).", [arg_q, arg_qd], of_q, in_d,
           [(Arg("u", (nq,)), _column(control))]),
    ]
    return Derivation(kernels=tuple(lower(d) for d in defs), nq=nq, ny=ny, nz=nz)


def _derive_spatial(spec: Spec, geometry: Geometry, model: ModelSpace) -> Derivation:
    """Example 3: g = f o c^-1 holds the inverse camera map, so the functions of the image go
    through the pose (`pose_from_image`, numeric, in the templates) and the functions of q
    through f o h, whose Jacobian D_q(f o h) = Df Dh needs no extrinsics (Section 5.3)."""
    sm = model.spatial
    q = geometry.q
    nq, ny, nz = geometry.nq, geometry.ny, model.nz
    qd = symbols("qd", nq)
    zm = symbols("zm", nz)   # model coordinates measured through the image, beside z = f(h(q))
    arg_q, arg_qd = Arg("q", (nq,), q), Arg("qdot", (nq,), qd)
    arg_z = Arg("z", (nz,), model.z)
    arg_H = Arg("H", (4, 4), geometry.pose)

    z = sp.Matrix(model.z)
    D_fh = sm.jacobian                                        # D_q(f o h) = Df Dh
    grad_model = model.nf_gradient
    Df_body = None
    if geometry.body_jacobian is not None:
        # Df along the body twist, H exp([xi]^): D_q(f o h) = Df_body J_b, and the gradient is
        # J_b^T (Df_body^T Dphi~^T), the 6-vector first (cheaper than D_q(f o h)^T Dphi~^T)
        Hm = sp.Matrix(4, 4, geometry.pose)
        pseudo = tuple((h, h) for h in Hm[:3, :])
        Df_body = total_jacobian(z, symbols("xi", 6), pseudo + sm.from_pose, body_twist_derivatives(Hm))
        limit_layers, nf_q, grad_q = nf_of_q(model, lambda col: geometry.body_jacobian.T * (Df_body.T * col))
    else:
        limit_layers, nf_q, grad_q = nf_of_q(model, lambda col: D_fh.T * col)   # D_q phi^T
    step, control = _controllers(spec, grad_q, qd)
    # The functions of the image take the pose H = c^-1(y) and z = f(H) from it (named zm, beside
    # the z = f(h(q)) of the chart).  For a chain, D_q(f o h) = Df Dh with Dh the body Jacobian
    # J_b(q) and Df taken along the body twist at the measured H, so the extrinsics are not
    # needed (Section 5.3); for a free body h is the chart of f^-1 and D_q(f o h)(q) is used.
    at_zm = dict(zip(model.z, zm))
    measured_bindings = tuple((b, e.xreplace(at_zm)) for b, e in model.model_bindings)
    from_pose_m = tuple((at_zm.get(b, b), e) for b, e in sm.from_pose)
    world = None
    if Df_body is not None:
        cfg = spec.configuration
        world = body_jacobian(geometry.chain_transforms, dict(zip(cfg.joints, q)), q)
        # -J_b^T (Df^T Dphi-bar^T): the gradient along the body twist first (6 numbers), then J_b^T
        pull = lambda col: world[2].T * (Df_body.T * col)   # noqa: E731
        limit_m, _, grad_m = nf_of_q(model, pull, at_zm)
        push = -grad_m
        measured_layers = (world[0], from_pose_m, measured_bindings) + limit_m
        measured_q = _checks(geometry.limits, "OUTSIDE_DOMAIN")
    else:
        pull = lambda col: D_fh.T * col   # noqa: E731
        limit_m, _, grad_m = nf_of_q(model, pull, at_zm)
        push = -grad_m
        measured_layers = sm.from_q + (from_pose_m, measured_bindings) + limit_m
        measured_q = _checks(sm.q_front, "OUTSIDE_DOMAIN")
    # The position command (Section 5.3): -M^-1 D_q phi-bar^T, the gradient of phi in the metric M
    # times (1 + phi-bar)^2 > 0 (same direction as (12)).  From the measured z, and for a measured
    # pose just outside D from z clamped into the box (recovery), the model coordinates renamed zc.
    model_metric = constant_matrix(sm.model_metric)
    zc = symbols("zc", nz)
    inner = [sp.Float(1 - m) for m in STEP_MARGIN]
    clamp = tuple((zc[i], sp.Min(sp.Max(zm[i], -inner[i]), inner[i]) if i < 5 else zm[i]) for i in range(nz))
    at_zc = dict(zip(model.z, zc))
    clamped_bindings = tuple((b, e.xreplace(at_zc)) for b, e in model.model_bindings)

    # the metric M = D(f o h)^T Hess phi~(z*) D(f o h) at the measured pose (Hess phi(q*) at the
    # goal; far from it each model coordinate heads for its goal value), with D(f o h) = Df J_b
    # (Df along the body twist at the measured H) for an arm, the chart's Jacobian for a free body
    J_measured = Df_body * world[2] if world is not None else D_fh
    M_measured = J_measured.T * model_metric * J_measured

    def metric_and_gradient(at, model_layer):
        """[M (row-major) | D_q phi-bar^T]: the template solves M dq = D_q phi-bar^T (Cholesky)
        and commands q - alpha dq."""
        limit_layers_m, grad_bar = phi_bar_gradient_of_q(model, pull, at)
        return _matrix(M_measured) + _column(grad_bar), (model_layer,) + limit_layers_m

    pose_layers = (sm.from_pose, model.model_bindings) + limit_layers
    step_m, extra_m = metric_and_gradient(at_zm, measured_bindings)
    step_c, extra_c = metric_and_gradient(at_zc, clamped_bindings)
    base_layers = measured_layers[:-(len(limit_m) + 1)]          # up to the measured model coordinates
    band = [Condition(sp.Float(RECOVERY_BAND[i]) - sp.Abs(zm[i]), f"measured |x_{i + 1}| < {RECOVERY_BAND[i]:g}")
            for i in range(5)]
    # a step may carry a coordinate into its margin band at most halfway to the face from where it
    # was measured, |x_i| < max(1 - m_i, (1 + |x_i measured|) / 2), and move none by more than the
    # trust radius: a noisy measured orientation errs by a lever arm times the motion
    margin = [Condition(sp.Max(inner[i], (1 + sp.Abs(zm[i])) / 2) - sp.Abs(model.z[i]), f"x_{i + 1} in its margin")
              for i in range(5)] + \
        [Condition(sp.Float(TRUST_RADIUS) - sp.Abs(model.z[i] - zm[i]), f"x_{i + 1} within the trust radius")
         for i in range(5)]
    arg_zm = Arg("zm", (nz,), zm)
    # push is u_k of Section 5.3, from the image
    layers, in_d, _ = domain_of_q(geometry, model)
    of_q = layers + limit_layers
    camera = (geometry.q_bindings,)
    visible = _checks(geometry.visible, "NOT_VISIBLE")
    pose_visible = _checks(tuple(c for c in geometry.visible if not (c.expr.free_symbols & set(q))), "NOT_VISIBLE")
    in_z = _checks(model.interior, "OUTSIDE_MODEL")
    front = _checks(sm.front, "OUTSIDE_DOMAIN") + _checks(model.interior, "OUTSIDE_DOMAIN")

    defs = [
        fn("camera_map", "Camera map y = c(q): the image of the coplanar points, (28).", [arg_q], camera, visible,
           [(Arg("y", (ny,)), _column(geometry.y))]),
        fn("camera_jacobian", "Camera Jacobian Dc(q), shape (NY, NQ).", [arg_q], camera, visible,
           [(Arg("J", (ny, nq)), _matrix(geometry.camera_jacobian))]),
        fn("model_map", "Model coordinates z = f(h(q)), (33).", [arg_q], layers, in_d,
           [(Arg("z", (nz,)), _column(z))]),
        fn("model_map_jacobian", "D_q(f o h) = Df Dh, shape (NZ, NQ) (Section 5.3).", [arg_q], layers, in_d,
           [(Arg("J", (nz, nq)), _matrix(D_fh))]),
        fn("model_nf", "Model navigation function phi~(z), eq. (37) with n = 5, m = 1.", [arg_z],
           (model.model_bindings,), in_z, [(Arg("phi", (1,)), (model.nf,))]),
        fn("model_nf_gradient", "Gradient Dphi~(z)^T of the model navigation function, (38).", [arg_z],
           (model.model_bindings,), in_z, [(Arg("grad", (nz,)), _column(grad_model))]),
        fn("nf", "Navigation function phi(q) = phi~(f(h(q))) on D, (34)" + (LIMITS_DOC if model.limits else "."),
           [arg_q], of_q, in_d, [(Arg("phi", (1,)), (nf_q,))]),
        fn("nf_gradient", "D_q phi^T = D_q(f o h)^T Dphi~^T" + (" (+ the limit terms)." if model.limits else "."),
           [arg_q], of_q, in_d, [(Arg("grad", (nq,)), _column(grad_q))]),
        fn("in_domain", "True iff q lies in the interior of the safe set D = F' ∩ W'' (Section 4.3.3).",
           [arg_q], layers, in_d, [], returns_bool=True),
        fn("gradient_step", "First-order field qdot = -M^-1 D_q phi^T, eq. (12).", [arg_q], of_q, in_d,
           [(Arg("qdot", (nq,)), _column(step))]),
        fn("control", "Control u = -D_q phi^T - K_d qdot, eq. (13).", [arg_q, arg_qd], of_q, in_d,
           [(Arg("u", (nq,)), _column(control))]),
        fn("pose_to_model", "f(H): the model coordinates of a pose in D, (33).", [arg_H],
           (sm.from_pose, model.model_bindings), front, [(Arg("z", (nz,)), _column(z))]),
        fn("model_to_pose", "f^-1(z) = h1(f_1^-1(x)) h2(x_4 theta_max, x_5 theta_max, theta), (33).", [arg_z],
           (model.model_bindings,),
           in_z, [(Arg("H", (4, 4)), _matrix(sm.to_pose))]),
        fn("pose_to_image", "c(H): the image of the features at a pose, (28).", [arg_H], (geometry.bindings,),
           pose_visible, [(Arg("y", (ny,)), _column(geometry.y))]),
        fn("control_from_pose", "-D_q(f o h)^T Dphi~(f(H))^T - K_d qdot with H measured (c^-1 of the image).",
           [arg_H, arg_q, arg_qd], measured_layers, measured_q + front,
           [(Arg("u", (nq,)), _column(push - constant_matrix(spec.controller.Kd) * sp.Matrix(qd)))], public=False),
        fn("position_from_pose", "[M | D_q phi-bar^T] of the position command with H measured (Section 5.3).",
           [arg_H, arg_q], base_layers + extra_m, measured_q + front,
           [(Arg("metric_gradient", (nq * nq + nq,)), tuple(step_m))], public=False),
        fn("recovery_from_pose", "[M | D_q phi-bar^T] from the measured z clamped into the box (a pose just "
           "outside D).", [arg_H, arg_q], base_layers[:-1] + (from_pose_m, clamp) + extra_c,
           measured_q + _checks(sm.front, "OUTSIDE_DOMAIN") + _checks(tuple(band), "OUTSIDE_DOMAIN"),
           [(Arg("metric_gradient", (nq * nq + nq,)), tuple(step_c))], public=False),
        fn("pose_nf", "phi at a pose H (and q, for the joint-limit terms): the test of the position command's "
           "line search.", [arg_H, arg_q], pose_layers, (_checks(geometry.limits, "OUTSIDE_DOMAIN") if world is not None
                                                        else []) + front, [(Arg("phi", (1,)), (nf_q,))], public=False),
    ]
    if world is not None:
        defs.append(fn("pose_inside_margin", "True iff f(H) keeps the step margin and trust radius from zm (measured).",
                       [arg_H, arg_zm],
                       (sm.from_pose,), _checks(sm.front, "OUTSIDE_DOMAIN") + _checks(tuple(margin), "OUTSIDE_DOMAIN"),
                       [], returns_bool=True, public=False))
    else:
        defs.append(fn("inside_margin", "True iff f(h(q)) keeps the step margin and trust radius from zm (measured).",
                       [arg_q, arg_zm], sm.from_q,
                       _checks(sm.q_front, "OUTSIDE_DOMAIN") + _checks(tuple(margin), "OUTSIDE_DOMAIN"), [],
                       returns_bool=True, public=False))
    if world is not None:
        w_bindings, W, _ = world
        defs += [
            fn("world_pose", "The chain's pose ^wH_b(q) (no extrinsics), to predict H at a new q.", [arg_q],
               (w_bindings,), [], [(Arg("W", (4, 4)), _matrix(W))], public=False),
            fn("within_limits", "True iff every limited joint is strictly within its limits.", [arg_q], (),
               _checks(geometry.limits, "OUTSIDE_DOMAIN"), [], returns_bool=True, public=False),
        ]
    return Derivation(kernels=tuple(lower(d) for d in defs), nq=nq, ny=ny, nz=nz, spatial=True,
                      composites=image_composites(geometry, nq, ny, nz, chain=world is not None))


def image_composites(geometry: Geometry, nq: int, ny: int, nz: int, chain: bool) -> tuple[Composite, ...]:
    """The functions of the image of Example 3, through the numeric c^-1 (Section 4.3.2)."""
    y, q, qd = Arg("y", (ny,)), Arg("q", (nq,)), Arg("qdot", (nq,))
    predicted = ("within_limits", "world_pose", "pose_inside_margin") if chain else ("inside_margin", "nf")
    return (
        Composite("pose_from_image", "c^-1: the pose H (4x4) from the image (Section 4.3.2).", (y,),
                  (Arg("H", (4, 4)),), runtime=("pose_from_points", "finite", "fill_nan")),
        Composite("image_to_model", "g(y) = f(c^-1(y)) (Section 4.3.4).", (y,), (Arg("z", (nz,)),),
                  kernels=("pose_to_model",), composites=("pose_from_image",), runtime=("fill_nan",)),
        Composite("control_from_image", "-D_q(f o h)^T Dphi~(g(y))^T - K_d qdot, D_q(f o h) from the measured pose.",
                  (y, q, qd), (Arg("u", (nq,)),), kernels=("control_from_pose",), composites=("pose_from_image",),
                  runtime=("finite", "fill_nan")),
        Composite("position_step", "q - alpha M^-1 D_q phi-bar^T, M = Hess phi(q*), the position command of Section "
                  "5.3, the step halved until q_next stays a margin inside D; returns RECOVERED (finite q_next) for a "
                  "pose measured just outside D.", (y, q), (Arg("q_next", (nq,)),),
                  kernels=("position_from_pose", "recovery_from_pose", "pose_to_model", "pose_nf") + predicted,
                  composites=("pose_from_image",), runtime=("solve6", "finite", "fill_nan")),
    )
