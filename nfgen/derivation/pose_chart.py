"""Example 3: the functions of the pose and of the image, where g = f o c^-1 holds the inverse
camera map (Section 4.3).

`pose_chart` is how the functions of q read this model space: through f o h, whose Jacobian
D_q(f o h) = Df Dh needs no extrinsics (Section 5.3); `pose_functions` adds the kernels of the
pose (f, f^-1, c of a pose), those the position command of Section 5.3 solves with, and the
composite functions of the image built on the numeric c^-1 (`composites`).
"""

from __future__ import annotations

import sympy as sp

from nfgen.derivation.composites import Composite
from nfgen.derivation.chart import Chart, as_column, as_entries, checks_by_stage, domain_of_q, fn, nf_of_q, phi_bar_gradient_of_q
from nfgen.derivation.ir import Arg
from nfgen.geometry import Condition, Geometry
from nfgen.geometry.kinematics import body_twist_derivatives, pose_wrench
from nfgen.model_space import ModelSpace
from nfgen.derivation.position_command import POSITION_COMMAND
from nfgen.spec.model import Spec
from nfgen.symbolic import constant, constant_matrix, matmul, symbols, total_jacobian

POSE_DOCS = {
    "camera_map": "Camera map y = c(q): the image of the coplanar points, (28).",
    "model_map": "Model coordinates z = f(h(q)), (33).",
    "model_map_jacobian": "D_q(f o h) = Df Dh, shape (NZ, NQ) (Section 5.3).",
    "model_nf": "Model navigation function phi~(z), eq. (37) with n = 5, m = 1.",
    "model_nf_gradient": "Gradient Dphi~(z)^T of the model navigation function, (38).",
    "nf": "Navigation function phi(q) = phi~(f(h(q))) on D, (34)",
    "nf_gradient": "D_q phi^T = D_q(f o h)^T Dphi~^T",
    "in_domain": "True iff q lies in the interior of the safe set D = F' \u2229 W'' (Section 4.3.3).",
}


def body_twist_jacobian(geometry: Geometry, model: ModelSpace) -> sp.Matrix:
    """Df along the body twist, H exp([xi]^), for a chain: D_q(f o h) = Df_body J_b."""
    Hm = sp.Matrix(4, 4, geometry.pose)
    pseudo = tuple((h, h) for h in Hm[:3, :])
    return total_jacobian(sp.Matrix(model.z), symbols("xi", 6), pseudo + model.pose_chart.from_pose,
                          body_twist_derivatives(Hm))


def spatial_wrenches(geometry: Geometry, model: ModelSpace) -> sp.Matrix:
    """Df along the spatial twists of the pose, NZ x 6: row i the wrench (f, tau) of
    `kinematics.pose_wrench` that dz_i / dH (z = f(H) in the 12 entries of H's first three rows)
    is.  D_q(f o h)^T col = J_s^T (Df_spatial^T col), the 6-vector first, as with Df_body; each of
    its entries reads col once per model coordinate."""
    Hm = sp.Matrix(4, 4, geometry.pose)
    Dz_H = total_jacobian(sp.Matrix(model.z), list(Hm[:3, :]), model.pose_chart.from_pose)
    rows = [sp.Matrix.vstack(*pose_wrench(Hm, sp.Matrix(3, 4, list(Dz_H.row(i))))).T for i in range(Dz_H.rows)]
    return sp.Matrix.vstack(*rows)


def pose_chart(spec: Spec, geometry: Geometry, model: ModelSpace) -> Chart:
    """The functions of q through z = f(h(q)): for a chain the gradient is J_s^T (Df_spatial^T
    Dphi~^T), the wrench first (`spatial_wrenches`, `kinematics.BodyJacobian.projected`: no
    rotation to the body frame and back, as J_b^T Df_body^T took); for a free body
    D_q(f o h)^T Dphi~^T.  Df_body stays in ``extras`` for the measured functions (Section 5.3)."""
    sm = model.pose_chart
    D_fh = sm.jacobian                                        # D_q(f o h) = Df Dh
    layers, checks, conditions = domain_of_q(geometry, model)
    extras = {}
    if geometry.body_jacobian is not None:
        Df_body = extras["Df_body"] = body_twist_jacobian(geometry, model)
        Df_spatial = extras["Df_spatial"] = spatial_wrenches(geometry, model)
        pull = lambda col: geometry.body_jacobian.projected(matmul(Df_spatial.T, col))   # noqa: E731
        # D_q(f o h) = Df_body J_b with J_b the world pose's body Jacobian: the product the metric
        # at a measured pose forms (`pose_functions`), so in C the two share it
        D_fh = matmul(Df_body, geometry.world.body_jacobian.matrix)
        extras["jacobian_layers"] = (geometry.world.bindings,)
    else:
        pull = lambda col: matmul(D_fh.T, col)   # noqa: E731
    return Chart(layers, tuple(checks), conditions, as_column(sp.Matrix(model.z)), D_fh, pull, None, POSE_DOCS,
                 extras)


def pose_functions(spec: Spec, geometry: Geometry, model: ModelSpace, chart: Chart, of_q, limit_layers, nf_q,
                   plant=None, raw: bool = False):
    """(the kernel definitions of the pose, the composites of the image) of Example 3; with
    ``plant`` (gravity compensation) the control from the image adds its g(q); with ``raw`` (a
    distorted camera) the functions of the image take raw pixels (`lens`)."""
    sm = model.pose_chart
    q = geometry.q
    nq, ny, nz = geometry.nq, geometry.ny, model.nz
    qd = symbols("qd", nq)
    zm = symbols("zm", nz)   # model coordinates measured through the image, beside z = f(h(q))
    arg_q, arg_qd = Arg("q", (nq,), q), Arg("qdot", (nq,), qd)
    arg_z = Arg("z", (nz,), model.z)
    arg_H = Arg("H", (4, 4), geometry.pose)
    z = sp.Matrix(model.z)
    D_fh = sm.jacobian
    Df_body = chart.extras.get("Df_body")
    # The functions of the image take the pose H = c^-1(y) and z = f(H) from it (named zm, beside
    # the z = f(h(q)) of the chart).  For a chain, D_q(f o h) = Df Dh with Dh the body Jacobian
    # J_b(q) and Df taken along the body twist at the measured H, so the extrinsics are not
    # needed (Section 5.3); for a free body h is the chart of f^-1 and D_q(f o h)(q) is used.
    at_zm = dict(zip(model.z, zm))
    # (a circle's terms from the measured rotation's entries, as the chart reads them from q's)
    measured_bindings = tuple((b, e.xreplace(at_zm)) for b, e in model.of_q_bindings)
    from_pose_m = tuple((at_zm.get(b, b), e) for b, e in sm.from_pose)
    world = None
    if Df_body is not None:
        world = geometry.world
        # -J_b^T (Df^T Dphi-bar^T): the gradient along the body twist first (6 numbers), then J_b^T
        pull = lambda col: world.body_jacobian.transpose_times(matmul(Df_body.T, col))   # noqa: E731
        limit_m, _, grad_m = nf_of_q(model, pull, at_zm)
        push = -grad_m
        measured_layers = (world.bindings, from_pose_m, measured_bindings) + limit_m
        measured_q = checks_by_stage(geometry.limits, "OUTSIDE_DOMAIN")
    else:
        pull = lambda col: matmul(D_fh.T, col)   # noqa: E731
        limit_m, _, grad_m = nf_of_q(model, pull, at_zm)
        push = -grad_m
        measured_layers = sm.from_q + (from_pose_m, measured_bindings) + limit_m
        measured_q = checks_by_stage(sm.q_front, "OUTSIDE_DOMAIN")
    # The position command (Section 5.3): -M^-1 D_q phi-bar^T, the gradient of phi in the metric M
    # times (1 + phi-bar)^2 > 0 (same direction as (12)).  From the measured z, and for a measured
    # pose just outside D from z clamped into the box (recovery), the model coordinates renamed zc.
    model_metric = constant_matrix(sm.model_metric)
    zc = symbols("zc", nz)
    settings = POSITION_COMMAND
    inner = [sp.Float(1 - m) for m in settings.margin]
    clamp = tuple((zc[i], sp.Min(sp.Max(zm[i], -inner[i]), inner[i]) if i < 5 else zm[i]) for i in range(nz))

    # the metric M = D(f o h)^T Hess phi~(z*) D(f o h) at the measured pose (Hess phi(q*) at the
    # goal; far from it each model coordinate heads for its goal value), with D(f o h) = Df J_b
    # (Df along the body twist at the measured H) for an arm, the chart's Jacobian for a free body
    # (its entries named first: the triple product is then over 6 NQ symbols, not their expressions)
    J_measured = matmul(Df_body, world.body_jacobian.matrix) if world is not None else D_fh
    jm = sp.Matrix(6, nq, symbols("jm", 6 * nq))
    measured_jacobian = tuple((jm[i, j], J_measured[i, j]) for i in range(6) for j in range(nq))
    M_measured = matmul(jm.T, model_metric, jm)

    # The position command's [M | D_q phi-bar^T] is two kernels shared by the measured and the
    # recovering paths (composites position_from_pose and recovery_from_pose): M at the measured
    # pose, and D_q phi-bar^T = pull(Dphi-bar(z)^T) (+ the limit terms) at a z given as input
    # (f(H), or f(H) clamped into the box); the pose's layers are lowered once for both.
    zg = symbols("zg", nz)   # where Dphi-bar is evaluated: an input, apart from any z the layers define
    at_zg = dict(zip(model.z, zg))
    gradient_bindings = tuple((b, e.xreplace(at_zg)) for b, e in model.model_bindings)
    limit_layers_z, grad_bar_z = phi_bar_gradient_of_q(model, pull, at_zg)

    pose_layers = (sm.from_pose, model.of_q_bindings) + limit_layers
    base_layers = measured_layers[:-(len(limit_m) + 1)]          # up to the measured model coordinates
    band = [Condition(sp.Float(settings.recovery_band[i]) - sp.Abs(zm[i]),
                      f"measured |x_{i + 1}| < {settings.recovery_band[i]:g}")
            for i in range(5)]
    # a step may carry a coordinate into its margin band at most halfway to the face from where it
    # was measured, |x_i| < max(1 - m_i, (1 + |x_i measured|) / 2), and move none by more than the
    # trust radius: a noisy measured orientation errs by a lever arm times the motion
    margin = [Condition(sp.Max(inner[i], (1 + sp.Abs(zm[i])) / 2) - sp.Abs(model.z[i]), f"x_{i + 1} in its margin")
              for i in range(5)] + \
        [Condition(sp.Float(settings.trust_radius) - sp.Abs(model.z[i] - zm[i]), f"x_{i + 1} within the trust radius")
         for i in range(5)]
    arg_zm = Arg("zm", (nz,), zm)
    in_band = measured_q + checks_by_stage(sm.front, "OUTSIDE_DOMAIN") + checks_by_stage(tuple(band), "OUTSIDE_DOMAIN")
    in_z = checks_by_stage(model.interior, "OUTSIDE_MODEL")
    pose_visible = checks_by_stage(tuple(c for c in geometry.visible if not (c.expr.free_symbols & set(q))), "NOT_VISIBLE")
    front = checks_by_stage(sm.front, "OUTSIDE_DOMAIN") + checks_by_stage(model.interior, "OUTSIDE_DOMAIN")

    defs = [
        fn("pose_to_model", "f(H): the model coordinates of a pose in D, (33).", [arg_H],
           (sm.from_pose, model.model_bindings), front, [(Arg("z", (nz,)), as_column(z))]),
        fn("model_to_pose", "f^-1(z) = h1(f_1^-1(x)) h2(x_4 theta_max, x_5 theta_max, theta), (33).", [arg_z],
           (model.model_bindings,),
           in_z, [(Arg("H", (4, 4)), as_entries(sm.to_pose))]),
        fn("pose_to_image", "c(H): the image of the features at a pose, (28).", [arg_H], (geometry.bindings,),
           pose_visible, [(Arg("y", (ny,)), as_column(geometry.y))]),
        fn("control_from_pose", "-Kp D_q(f o h)^T Dphi~(f(H))^T - K_d qdot (+ g(q)) with H measured (c^-1 of the "
           "image).",
           [arg_H, arg_q, arg_qd], measured_layers + (plant.layers + plant.gravity_layers if plant else ()),
           measured_q + front,
           [(Arg("u", (nq,)), as_column(constant(spec.controller.Kp) * push - constant_matrix(spec.controller.Kd)
                                      * sp.Matrix(qd) + (sp.Matrix(plant.gravity) if plant else sp.zeros(nq, 1))))],
           public=False),
        fn("measured_metric", "M = D(f o h)^T Hess phi~(z*) D(f o h) at the measured pose H (Section 5.3).",
           [arg_H, arg_q], base_layers + (measured_jacobian,), in_band,
           [(Arg("metric", (nq * nq,)), tuple(as_entries(M_measured)))], public=False),
        fn("measured_gradient", "D_q phi-bar^T = D(f o h)^T Dphi-bar(z)^T at the measured pose H, Dphi-bar at z "
           "(+ the limit terms).", [arg_H, arg_q, Arg("z", (nz,), zg)],
           base_layers + (gradient_bindings,) + limit_layers_z,
           measured_q + checks_by_stage(sm.front, "OUTSIDE_DOMAIN") + checks_by_stage(model.interior, "OUTSIDE_DOMAIN"),
           [(Arg("gradient", (nq,)), as_column(grad_bar_z))], public=False),
        fn("clamped_model", "f(H) clamped into the box, for a pose measured just outside D (the recovery).",
           [arg_H, arg_q], base_layers + (clamp,), in_band,
           [(Arg("zc", (nz,)), tuple(zc))], public=False),
        fn("pose_nf", "phi at a pose H (and q, for the joint-limit terms): the test of the position command's "
           "line search.", [arg_H, arg_q], pose_layers, (checks_by_stage(geometry.limits, "OUTSIDE_DOMAIN") if world is not None
                                                        else []) + front, [(Arg("phi", (1,)), (nf_q,))], public=False),
    ]
    if world is not None:
        defs.append(fn("pose_inside_margin", "True iff f(H) keeps the step margin and trust radius from zm (measured).",
                       [arg_H, arg_zm],
                       (sm.from_pose,), checks_by_stage(sm.front, "OUTSIDE_DOMAIN") + checks_by_stage(tuple(margin), "OUTSIDE_DOMAIN"),
                       [], returns_bool=True, public=False))
    else:
        defs.append(fn("inside_margin", "True iff f(h(q)) keeps the step margin and trust radius from zm (measured).",
                       [arg_q, arg_zm], sm.from_q,
                       checks_by_stage(sm.q_front, "OUTSIDE_DOMAIN") + checks_by_stage(tuple(margin), "OUTSIDE_DOMAIN"), [],
                       returns_bool=True, public=False))
    if world is not None:
        w_bindings, W = world.bindings, world.W
        defs += [
            fn("world_pose", "The chain's pose ^wH_b(q) (no extrinsics), to predict H at a new q.", [arg_q],
               (w_bindings,), [], [(Arg("W", (4, 4)), as_entries(W))], public=False),
            fn("within_limits", "True iff every limited joint is strictly within its limits.", [arg_q], (),
               checks_by_stage(geometry.limits, "OUTSIDE_DOMAIN"), [], returns_bool=True, public=False),
        ]
    return defs, image_composites(nq, ny, nz, chain=world is not None, raw=raw)


def image_composites(nq: int, ny: int, nz: int, chain: bool, raw: bool = False) -> tuple[Composite, ...]:
    """The functions of the image of Example 3, through the numeric c^-1 (Section 4.3.2); with
    ``raw`` (a distorted camera) pose_from_image undistorts its raw pixels first (`lens`)."""
    y, q, qd = Arg("y", (ny,)), Arg("q", (nq,)), Arg("qdot", (nq,))
    H, metric_gradient = Arg("H", (4, 4)), Arg("metric_gradient", (nq * nq + nq,))
    predicted = ("within_limits", "world_pose", "pose_inside_margin") if chain else ("inside_margin", "nf")
    return (
        Composite("pose_from_image", "c^-1: the pose H (4x4) from the " + ("raw pixels of the image, undistorted first"
                  if raw else "image") + " (Section 4.3.2).", (y,),
                  (Arg("H", (4, 4)),), composites=("undistort_points",) if raw else (),
                  runtime=("pose_from_points", "copy", "finite", "fill_nan")),
        Composite("image_to_model", "g(y) = f(c^-1(y)) (Section 4.3.4).", (y,), (Arg("z", (nz,)),),
                  kernels=("pose_to_model",), composites=("pose_from_image",), runtime=("fill_nan",)),
        Composite("control_from_image", "-Kp D_q(f o h)^T Dphi~(g(y))^T - K_d qdot (+ g(q) with gravity compensation), "
                  "D_q(f o h) from the measured pose; OUTSIDE_DOMAIN where the joints' q is outside D.",
                  (y, q, qd), (Arg("u", (nq,)),), kernels=("in_domain", "control_from_pose"),
                  composites=("pose_from_image",),
                  runtime=("finite", "fill_nan")),
        Composite("position_from_pose", "[M | D_q phi-bar^T] of the position command with H measured (Section 5.3): "
                  "f(H), then the metric at the pose and the gradient at f(H).", (H, q), (metric_gradient,),
                  kernels=("pose_to_model", "measured_metric", "measured_gradient"), runtime=("fill_nan",),
                  public=False),
        Composite("recovery_from_pose", "[M | D_q phi-bar^T] from f(H) clamped into the box (a pose measured just "
                  "outside D).", (H, q), (metric_gradient,),
                  kernels=("clamped_model", "measured_metric", "measured_gradient"), runtime=("fill_nan",),
                  public=False),
        Composite("position_step", "q - alpha M^-1 D_q phi-bar^T, M = Hess phi(q*), the position command of Section "
                  "5.3, the step halved until q_next stays a margin inside D; returns RECOVERED (finite q_next) for a "
                  "pose measured just outside D.", (y, q), (Arg("q_next", (nq,)),),
                  kernels=("pose_to_model", "pose_nf") + predicted,
                  composites=("pose_from_image", "position_from_pose", "recovery_from_pose"),
                  runtime=("solve_spd", "line_search", "copy", "finite", "fill_nan")),
    )
