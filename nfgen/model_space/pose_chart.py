"""Example 3 (Section 4.3): the safe set D = F' ∩ W'' and the diffeomorphism f: D -> [-1,1]^5 x S^1.

The translation lives in the bounded workspace W_{delta,rho} (29): the part of the admissible
cone W_rho (translations that keep a ball of radius rho, the smallest circle holding the
features, inside the field of view) between the depths delta_min and delta_max.  f_1 takes it
onto [-1, 1]^3 and the Euler angles of (31) give the rest: f^-1(x, theta) =
h1(f_1^-1(x_1, x_2, x_3)) h2(x_4 theta_max, x_5 theta_max, theta) (33).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from nfgen import exact
from nfgen.geometry import Condition, Geometry
from nfgen.geometry.poses import h1_defined
from nfgen.geometry.kinematics import h1, h2
from nfgen.model_space.base import ModelSpace, PoseChartMaps
from nfgen.model_space.box_torus import circle_point, box_torus_nf, goal_hessian, kd_rule, model_hessian
from nfgen.model_space.joint_limits import limit_barrier
from nfgen.model_space.manifest import box_torus_entries, camera_entries, limit_entries
from nfgen.spec.model import Spec
from nfgen.symbolic import constant, evaluate, symbols, total_jacobian


@dataclass(frozen=True)
class WorkspaceFrame:
    """The constants of f_1 (Section 4.3.3): f_1^-1(x) = b + x_3 v + x_1 e_1 (m_1 x_3 + d_1) + x_2 e_2 (m_2 x_3 + d_2)."""

    b: tuple[float, float, float]
    v: tuple[float, float, float]
    m1: float
    m2: float
    d1: float
    d2: float


def cone_section(alpha, rho: float, depth: float):
    """The rectangle of W_rho at a depth: (x_lo, x_hi, y_lo, y_hi).

    A ball of radius rho centred at p is inside the half-space of the FOV plane at angle a when
    its signed distance is >= rho: x cos a - z sin a >= rho for the left plane, so
    x >= z tan a + rho / cos a; likewise for the other three planes.
    """
    t, c = [exact.tan(a) for a in alpha], [exact.cos(a) for a in alpha]
    return (depth * t[0] + rho / c[0], depth * t[1] - rho / c[1], depth * t[2] + rho / c[2], depth * t[3] - rho / c[3])


def workspace(alpha, rho: float, delta_min: float, delta_max: float) -> WorkspaceFrame:
    """b, v, m1, m2, d1, d2 as Section 4.3.3 describes them."""
    def centre(depth):
        x0, x1, y0, y1 = cone_section(alpha, rho, depth)
        return ((x0 + x1) / 2, (y0 + y1) / 2, depth), ((x1 - x0) / 2, (y1 - y0) / 2)

    (b, (d1, d2)), (far, (h1x, h1y)) = centre((delta_min + delta_max) / 2), centre(delta_max)
    v = tuple(f - c for f, c in zip(far, b))
    return WorkspaceFrame(b=b, v=v, m1=h1x - d1, m2=h1y - d2, d1=d1, d2=d2)


def minimum_depth(alpha, rho: float) -> float:
    """The depth below which W_rho is empty (the apex of the admissible cone)."""
    t, c = [exact.tan(a) for a in alpha], [exact.cos(a) for a in alpha]
    return max(rho * (1 / c[0] + 1 / c[1]) / (t[1] - t[0]), rho * (1 / c[2] + 1 / c[3]) / (t[3] - t[2]))


def f1_inverse(w: WorkspaceFrame, x) -> sp.Matrix:
    F = sp.Float
    return sp.Matrix([F(w.b[0]) + x[2] * F(w.v[0]) + x[0] * (F(w.m1) * x[2] + F(w.d1)),
                      F(w.b[1]) + x[2] * F(w.v[1]) + x[1] * (F(w.m2) * x[2] + F(w.d2)),
                      F(w.b[2]) + x[2] * F(w.v[2])])


def _depth_and_widths(w: WorkspaceFrame, T):
    """x_3 from the depth T_z, and the half-widths m_1 x_3 + d_1 and m_2 x_3 + d_2 of W there."""
    F = sp.Float
    x3 = (T[2] - F(w.b[2])) / F(w.v[2])
    return x3, F(w.m1) * x3 + F(w.d1), F(w.m2) * x3 + F(w.d2)


def f1(w: WorkspaceFrame, T):
    """f_1(T): the inverse of f1_inverse, x_3 from the depth first."""
    F = sp.Float
    x3, width, height = _depth_and_widths(w, T)
    x1 = (T[0] - F(w.b[0]) - x3 * F(w.v[0])) / width
    x2 = (T[1] - F(w.b[1]) - x3 * F(w.v[1])) / height
    return x1, x2, x3


def beyond_apex(w: WorkspaceFrame, T) -> list[Condition]:
    """The half-widths of W at the depth T_z positive, which f_1 divides by (x_1, x_2): T_z beyond
    the apex of the cone, tested before the division (the box's -1 < x_3 < 1 implies it, but is
    tested after x_1 and x_2 are computed)."""
    _, width, height = _depth_and_widths(w, T)
    return [Condition(width, "the workspace's width at T_z positive (beyond the apex)", -1),
            Condition(height, "the workspace's height at T_z positive (beyond the apex)", -1)]


def pose_chart_space(spec: Spec, geometry: Geometry) -> ModelSpace:
    ms, cam = spec.model_space, spec.camera
    ws = ms.workspace
    rho = geometry.rho     # of the features' smallest enclosing circle (footnote 9)
    apex = minimum_depth(cam.alpha, rho)
    if not ws.delta_min > apex:
        spec.refuse("model_space.workspace.delta_min",
                    f"W_(delta,rho) is empty at delta_min = {ws.delta_min:g}: a ball of radius rho = {rho:.4g} (the "
                    f"features' enclosing circle) fits in the field of view only beyond depth {apex:.4g}",
                    f"choose delta_min > {apex:.4g}, or a wider field of view, or features closer together")
    w = workspace(cam.alpha, rho, ws.delta_min, ws.delta_max)
    th = ws.theta_max

    z = symbols("z", 6)
    H = geometry.pose
    Hm = sp.Matrix(4, 4, H)
    T = Hm[:3, 3]
    # f(H) (33): T -> x_1..x_3; R' = h1(T)^T R = R_x(phi) R_y(psi) R_z(theta) -> the Euler angles
    t_norm, r_xz = sp.Symbol("T_norm", real=True), sp.Symbol("T_xz", real=True)
    cos_psi = sp.Symbol("cos_psi", real=True)
    Rp = {k: sp.Symbol(f"Rp{k}", real=True) for k in ("00", "01", "02", "12", "22")}
    c1 = sp.Matrix([T[2], 0, -T[0]]) / r_xz
    c2 = sp.Matrix([-T[0] * T[1], T[0] ** 2 + T[2] ** 2, -T[1] * T[2]]) / (t_norm * r_xz)
    c3 = T / t_norm
    col = [Hm[:3, j] for j in range(3)]
    x1, x2, x3 = f1(w, T)
    from_pose = ((t_norm, sp.sqrt(T[0] ** 2 + T[1] ** 2 + T[2] ** 2)), (r_xz, sp.sqrt(T[0] ** 2 + T[2] ** 2)),
                 (Rp["00"], (c1.T * col[0])[0]), (Rp["01"], (c1.T * col[1])[0]), (Rp["02"], (c1.T * col[2])[0]),
                 (Rp["12"], (c2.T * col[2])[0]), (Rp["22"], (c3.T * col[2])[0]),
                 (z[0], x1), (z[1], x2), (z[2], x3),
                 (z[3], sp.atan2(-Rp["12"], Rp["22"]) / constant(th)),
                 # cos(psi) = |(R'_12, R'_22)|, named: D_q z_4 reads it again
                 (cos_psi, sp.sqrt(Rp["12"] ** 2 + Rp["22"] ** 2)),
                 # and its reciprocal, which D z_4 and D z_5 read to the first and second power
                 # (a kernel that reads neither does not compute it)
                 (sp.Symbol("inv_cos_psi", real=True), 1 / cos_psi),
                 (z[4], sp.atan2(Rp["02"], cos_psi) / constant(th)),
                 (z[5], sp.atan2(-Rp["01"], Rp["00"])))
    front = tuple(h1_defined(T)) + tuple(beyond_apex(w, T))
    # x_4 = atan2(-R'_12, R'_22) and x_5 = atan2(R'_02, cos psi) differentiate to divisions by
    # R'_12^2 + R'_22^2 = cos^2 psi and R'_02^2 + cos^2 psi = 1 (R' is a rotation: its last column
    # is a unit vector); the gradients read them so (`ModelSpace.roots`)
    pose_roots = ((Rp["12"] ** 2 + Rp["22"] ** 2, cos_psi), (Rp["02"] ** 2 + cos_psi ** 2, sp.Integer(1)))

    x = z[:5]
    to_pose = h1(list(f1_inverse(w, x))) * h2(x[3] * constant(th), x[4] * constant(th), z[5])
    q = geometry.q
    if not geometry.is_chain:
        # h is the chart of f^-1 (31), (33): f(h(T, phi, psi, theta)) = (f_1(T), phi/theta_max, psi/theta_max, theta)
        xq = f1(w, q[:3])
        from_q = (((z[0], xq[0]), (z[1], xq[1]), (z[2], xq[2]), (z[3], q[3] / constant(th)),
                   (z[4], q[4] / constant(th)), (z[5], q[5])),)
        q_front = tuple(h1_defined(q[:3])) + tuple(beyond_apex(w, q[:3]))
    else:
        from_q = (geometry.pose_bindings, from_pose)
        q_front = geometry.limits + tuple(Condition(c.expr, c.what, -1) for c in front)
    goal_z = evaluate(z, tuple(b for layer in from_q for b in layer), dict(zip(q, spec.goal_q)))
    z_goal = tuple(float(v) if v.is_real and v.is_finite else math.nan for v in goal_z)
    # a goal outside D (refused by the goal check that follows) has no curvature to speak of
    goal_inside = all(abs(v) < 1 for v in z_goal[:5]) and math.isfinite(z_goal[5])
    limits = limit_barrier(q, spec.configuration.limits, spec.goal_q, ms.limit_gain, ms.limit_band) \
        if geometry.is_chain else None
    # an arm's theta is atan2 of the rotation's entries (33): the functions of q read 1 - cos and sin
    # of it from them; a free body's is q_6 itself
    circle = circle_point(dict(from_q[-1]).get(z[5]))
    bindings, interior, nf, gradient, phi_bar, d_phi_bar, chart, circle_roots = box_torus_nf(
        z[:5], z[5:], z_goal, ms.K, ms.kappa, circles=[circle], names=(
        "x_1 (across the workspace W_(delta,rho))", "x_2 (up the workspace W_(delta,rho))",
        "x_3 (the depth, between delta_min and delta_max)", "x_4 = phi / theta_max (facing, (32))",
        "x_5 = psi / theta_max (facing, (32))"))
    flat = tuple(b for layer in from_q for b in layer)
    jacobian = total_jacobian(sp.Matrix(z), q, flat, geometry.pose_jacobian)   # D_q(f o h) = Df Dh
    if goal_inside:
        hessian = goal_hessian(jacobian, flat, dict(zip(q, spec.goal_q)), z_goal, ms.K, ms.kappa)
        model_metric = model_hessian(z_goal, ms.K, ms.kappa)
        curvature = exact.eigenvalues_symmetric(hessian)
    else:
        curvature, hessian = [math.nan] * len(q), ()
        model_metric = tuple(tuple(float(i == j) for j in range(len(q))) for i in range(len(q)))
    maps = PoseChartMaps(front=front, from_pose=from_pose, to_pose=to_pose, from_q=from_q, q_front=q_front,
                       body=geometry.body_points, A=cam.A, A_inv=exact.to_floats(exact.inverse(cam.A)), workspace=w, rho=geometry.rho,
                       jacobian=jacobian,
                       model_metric=tuple(tuple(float(v) for v in row) for row in model_metric))
    return ModelSpace(kind="box_torus", y=geometry.y, z=z, image_bindings=(), image_space=(), model_bindings=bindings,
                      chart_bindings=chart,
                      interior=interior, image_to_model=None, nf=nf, nf_gradient=gradient, y_goal=(),
                      z_goal=z_goal, pose_chart=maps, phi_bar=phi_bar, phi_bar_gradient=d_phi_bar,
                      limits=limits, goal_curvature=tuple(curvature), goal_hessian=tuple(tuple(row) for row in hessian),
                      torus=1, roots=circle_roots + pose_roots)


def paper_entries(spec: Spec, model: ModelSpace, controller: dict) -> dict:
    """The manifest's `paper` block of Example 3: the camera and the centred features with rho,
    the workspace W_(delta,rho) and f_1's constants (Section 4.3.3), n, m, K, kappa, the goal,
    K_d, the position command's entries (``controller``), the spectrum of Hess phi(q*), the limits."""
    ws, w = spec.model_space.workspace, model.pose_chart.workspace
    gains, goal = box_torus_entries(spec, model)
    paper = {
        **camera_entries(spec, model.pose_chart.body, model.pose_chart.rho),
        "delta_min": ws.delta_min, "delta_max": ws.delta_max, "theta_max": ws.theta_max,
        "b": list(w.b), "v": list(w.v), "m1": w.m1, "m2": w.m2, "d1": w.d1, "d2": w.d2,
        **gains, **goal, "Kd": [list(row) for row in spec.controller.Kd], **kd_rule(spec),
        **controller,
        "goal_hessian_eigenvalues": list(model.goal_curvature),
    }
    return {**paper, **limit_entries(spec, model)}
