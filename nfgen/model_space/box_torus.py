"""The box-torus model space Z = [-1, 1]^n x T^m (35) and its navigation function (36)-(37).

Appendix A: with f_i(z) = (z_i - z_i*) / (1 - z_i^2)^(1/2), K symmetric positive definite and
kappa_i > 0, phi-bar = 1/2 f^T K f + sum_i kappa_i (1 - cos(zeta_i - zeta_i*)) and
phi~ = phi-bar / (1 + phi-bar).  g is the affine scaling of Section 4.2.5 that takes each
image coordinate between its collared edges, y_min + rho < y < y_max - rho, onto (-1, 1); the
image coordinates on a circle (the pointer's angle) pass unchanged.
"""

from __future__ import annotations

import math

import mpmath
import sympy as sp

from nfgen import exact
from nfgen.geometry import Condition, Geometry
from nfgen.model_space.base import ModelSpace
from nfgen.model_space.joint_limits import limit_barrier
from nfgen.model_space.manifest import box_torus_entries, camera_entries, limit_entries
from nfgen.spec.model import Spec
from nfgen.symbolic import constant, constant_matrix, evaluate, matmul, real_number, symbols


def box_torus(spec: Spec, geometry: Geometry) -> ModelSpace:
    ms = spec.model_space
    box, angles = geometry.image_box, geometry.image_angles
    n, m = len(box), len(angles)
    y = geometry.y
    z = symbols("z", n + m)
    zb, zeta = z[:n], z[n:]

    # g (Section 4.2.5): z_i = (y_i - centre_i) / half_i with half_i = (y_max - y_min)/2 - rho_i
    image_space, g = [], []
    for (index, lo, hi), rho in zip(box, ms.collars):
        centre, half = (lo + hi) / 2, (hi - lo) / 2 - rho
        g.append((y[index] - sp.Float(centre)) / sp.Float(half))
        image_space.append(Condition(y[index] - sp.Float(lo + rho), f"y[{index}] - rho above the edge {lo:g}"))
        image_space.append(Condition(sp.Float(hi - rho) - y[index], f"y[{index}] + rho below the edge {hi:g}"))
    g += [y[index] for index in angles]

    goal = dict(zip(geometry.q, spec.goal_q))
    y_goal = tuple(real_number(v) for v in evaluate(geometry.y, geometry.q_bindings, goal))
    z_goal = tuple(real_number(gi.xreplace(dict(zip(y, y_goal)))) for gi in g)
    curvature, hessian = None, ()
    if all(abs(v) < 1 for v in z_goal[:n]) and all(math.isfinite(v) for v in z_goal):   # else the goal check refuses it
        jacobian = matmul(sp.Matrix(g).jacobian(sp.Matrix(y)), geometry.camera_jacobian)
        hessian = goal_hessian(jacobian, geometry.q_bindings, dict(zip(geometry.q, spec.goal_q)), z_goal, ms.K, ms.kappa)
        curvature = exact.eigenvalues_symmetric(hessian)

    # the pointer's angle is atan2 of a point of the image plane (its direction): the functions of q
    # read 1 - cos and sin of it from that point
    definitions = dict(geometry.q_bindings)
    circles = [circle_point(definitions.get(y[index])) for index in angles]
    bindings, interior, nf, gradient, phi_bar, d_phi_bar, chart, roots = box_torus_nf(zb, zeta, z_goal, ms.K,
                                                                                     ms.kappa, circles=circles)
    cfg = spec.configuration
    limits = limit_barrier(geometry.q, cfg.limits, spec.goal_q, ms.limit_gain, ms.limit_band) if geometry.is_chain else None
    return ModelSpace(
        kind="box_torus", y=y, z=z, image_bindings=(), image_space=tuple(image_space),
        model_bindings=bindings, chart_bindings=chart, roots=roots, interior=interior, image_to_model=sp.Matrix(g),
        nf=nf, nf_gradient=gradient, y_goal=y_goal, z_goal=z_goal, phi_bar=phi_bar,
        phi_bar_gradient=d_phi_bar, limits=limits, goal_curvature=tuple(curvature or ()),
        goal_hessian=tuple(tuple(row) for row in hessian), torus=m,
    )


def circle_point(definition):
    """(C, S) where ``definition`` is atan2(S, C), else None."""
    if isinstance(definition, sp.atan2):
        return definition.args[1], definition.args[0]
    return None


def box_torus_nf(zb, zeta, z_goal, K_rows, kappa, names=None, circles=None):
    """The NF (36)-(37) on [-1, 1]^n x T^m and its gradient (38), through named intermediates.

    Returns (bindings, interior conditions, phi~, Dphi~^T, the symbol of phi-bar, Dphi-bar^T,
    chart bindings, the chart's roots (`ModelSpace.roots`)); ``names`` of the z_i, if given, word
    the interior conditions (which a refused goal reports).  1 - z_i^2 is (1 - z_i)(1 + z_i) and
    1 - cos x is 2 sin^2(x/2), so both keep their relative accuracy at the faces and the goal.

    Each circle enters only through sin^2(d/2) = (1 - cos d)/2 and sin(d/2) cos(d/2) = (sin d)/2 of
    d = zeta_j - zeta_j*, named ``sin_half_sq_j`` and ``sin_cos_half_j``.  The bindings of z take
    them from the half angle (one sine and cosine per circle).  ``circles`` gives, for each angle the chart computes as
    atan2(S, C), the point (C, S) (None where it has none): the chart bindings then take both from
    that point, with no trigonometric call (`circle_terms`); elsewhere they equal the bindings of z.
    """
    n = len(zb)
    below, above = symbols("one_minus_z", n), symbols("one_plus_z", n)
    m = len(zeta)
    half, s_half, c_half = symbols("half_angle", m), symbols("sin_half", m), symbols("cos_half", m)
    sin_half_sq, sin_cos_half = symbols("sin_half_sq", m), symbols("sin_cos_half", m)
    phi_bar = sp.Symbol("phi_bar", real=True)
    bindings = tuple((below[i], 1 - zb[i]) for i in range(n)) + tuple((above[i], 1 + zb[i]) for i in range(n))
    # 1 - z_i^2 as a product, positive exactly where both factors are: the interior's one test per
    # coordinate, and what f_i reads
    gap = symbols("gap", n)
    bindings += tuple((gap[i], below[i] * above[i]) for i in range(n))
    K = constant_matrix(K_rows)
    diagonal = all(K[i, j] == 0 for i in range(n) for j in range(n) if i != j)
    offset = [zb[i] - sp.Float(z_goal[i]) for i in range(n)]
    rise = [1 - zb[i] * sp.Float(z_goal[i]) for i in range(n)]      # f'_i (1 - z_i^2)^(3/2)
    if diagonal:
        # f_i enters (36) and (38) only as f_i^2 = (z_i - z_i*)^2 / (1 - z_i^2) and
        # f_i f'_i = (z_i - z_i*)(1 - z_i z_i*) / (1 - z_i^2)^2: one reciprocal per coordinate and no
        # square root at all
        inv_gap, f_sq = symbols("inv_gap", n), symbols("f_sq", n)
        bindings += tuple((inv_gap[i], 1 / gap[i]) for i in range(n))
        bindings += tuple((f_sq[i], offset[i] ** 2 * inv_gap[i]) for i in range(n))
        quadratic = sum((K[i, i] * f_sq[i] for i in range(n)), sp.Integer(0))
        d_quadratic = [K[i, i] * offset[i] * rise[i] * inv_gap[i] ** 2 for i in range(n)]
    else:
        # one square root and one reciprocal per coordinate: 1 / (1 - z_i^2)^(1/2), which f_i and
        # its derivative f'_i (the same root cubed) share
        inv, f = symbols("inv_root", n), symbols("f", n)
        bindings += tuple((inv[i], 1 / sp.sqrt(gap[i])) for i in range(n))
        bindings += tuple((f[i], offset[i] * inv[i]) for i in range(n))
        fv = sp.Matrix(f)
        quadratic = (fv.T * K * fv)[0, 0]
        kf = K * fv
        d_quadratic = [kf[i] * rise[i] * inv[i] ** 3 for i in range(n)]
    # one sine and one cosine of the half angle per circle: 1 - cos x = 2 sin^2(x/2) and
    # sin x = 2 sin(x/2) cos(x/2)
    angles = []
    for j, zj in enumerate(zeta):
        angles.append(((half[j], (zj - sp.Float(z_goal[n + j])) / 2), (s_half[j], sp.sin(half[j])),
                       (c_half[j], sp.cos(half[j])), (sin_half_sq[j], s_half[j] ** 2),
                       (sin_cos_half[j], s_half[j] * c_half[j])))
    torus = sum((constant(2 * kap) * sin_half_sq[j] for j, kap in enumerate(kappa)), sp.Integer(0))
    tail = ((phi_bar, sp.Rational(1, 2) * quadratic + torus),)
    nf = phi_bar / (1 + phi_bar)                                               # (37)
    # (38): Dphi-bar = [f^T K Df, kappa_i sin(zeta_i - zeta_i*)], Df = diag(f'_i) with
    # f'_i = (1 - z_i z_i*) / (1 - z_i^2)^(3/2); and Dphi~ = Dphi-bar / (1 + phi-bar)^2, since
    # sigma(x) = x / (1 + x) has sigma' = 1 / (1 + x)^2 (no difference of nearly equal terms).
    d_phi_bar = d_quadratic + [constant(2 * kap) * sin_cos_half[j] for j, kap in enumerate(kappa)]
    d_phi_bar = sp.Matrix(d_phi_bar)
    gradient = d_phi_bar / (1 + phi_bar) ** 2
    names = names or [f"z_{i}" for i in range(n)]
    interior = tuple(Condition(gap[i], f"-1 < {names[i]} < 1") for i in range(n))
    chart_bindings, roots = None, ()           # the functions of q read the circles as z does
    if circles is not None and any(c is not None for c in circles):
        charted = []
        for j, a in enumerate(angles):
            if circles[j] is None:
                charted.append(a)
            else:
                terms, root = circle_terms(j, circles[j], z_goal[n + j], sin_half_sq[j], sin_cos_half[j])
                charted.append(terms)
                roots += (root,)
        chart_bindings = bindings + tuple(b for a in charted for b in a) + tail
    bindings += tuple(b for a in angles for b in a) + tail
    return bindings, interior, nf, gradient, phi_bar, d_phi_bar, chart_bindings, roots


def circle_terms(j: int, point, goal: float, sin_half_sq, sin_cos_half):
    """sin^2(d/2) = (1 - cos d)/2 and sin(d/2) cos(d/2) = (sin d)/2 of d = zeta - zeta*, zeta =
    atan2(S, C), from (C, S) = ``point`` (any length r) without atan2, sin or cos: (u, v) = r (cos d,
    sin d) is the point turned back by zeta*; 1 - cos d = (r - u) / r, written v^2 / (r + |u|) +
    (|u| - u) over r (r - |u| = v^2 / (r + |u|) exactly, so no two nearly equal terms are
    subtracted, at the goal nor opposite it), and sin d = v / r.  Returns (the bindings, (C^2 + S^2,
    r)): the sum whose root the chart names (`ModelSpace.roots`)."""
    C, S = point
    c, s, r, inv_r, u, v, gap = (sp.Symbol(f"{w}{j}", real=True) for w in
                                 ("circle_c", "circle_s", "radius", "inv_radius", "turned_u", "turned_v", "turned_gap"))
    cg, sg = sp.Float(exact.cos(goal)), sp.Float(exact.sin(goal))
    # |u| - u (0, or 2|u|: exact) named, so the sum of the two non-negative terms below is
    # accurate in whatever order a printer writes it
    return (((c, C), (s, S), (r, sp.sqrt(c ** 2 + s ** 2)), (inv_r, 1 / r), (u, c * cg + s * sg),
             (v, s * cg - c * sg), (gap, sp.Abs(u) - u), (sin_half_sq, (v ** 2 / (r + sp.Abs(u)) + gap) * inv_r / 2),
             (sin_cos_half, v * inv_r / 2)), (C ** 2 + S ** 2, r))


def goal_hessian(jacobian: sp.Matrix, bindings, at_goal: dict, z_goal, K, kappa):
    """The Hessian of phi = phi~ o m (or sigma(phi_bar o m + beta)) at q*, m the map from q to z
    whose Jacobian is ``jacobian`` (D(g o c), or D(f o h) in Example 3), as rows of mpf.

    Dphi~(z*) = 0, so Hess phi(q*) = Dm^T Hess phi~(z*) Dm (the joint-limit terms are zero to
    second order at q*); with phi~ = phi_bar / (1 + phi_bar) and phi_bar(z*) = 0, Hess phi~(z*) = Hess
    phi_bar(z*) = diag(f'_i) K diag(f'_i) (+) diag(kappa), where f'_i(z*_i) = 1 / sqrt(1 - z*_i^2)
    (Appendix A).  Computed at `exact.DIGITS` digits from the Jacobian's `DIGITS`-digit values
    (never through BLAS: its spectrum is printed in the manifest), exactly symmetric.
    """
    J = evaluate(list(jacobian), bindings, at_goal, digits=exact.DIGITS)
    rows, cols = jacobian.shape
    J = [[J[i * cols + j] for j in range(cols)] for i in range(rows)]
    Hz = model_hessian(z_goal, K, kappa, rounded=False)
    with mpmath.workdps(exact.DIGITS):
        Jm = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in J])
        H = Jm.T * mpmath.matrix(Hz) * Jm
        return [[(H[i, j] + H[j, i]) / 2 for j in range(cols)] for i in range(cols)]


def model_hessian(z_goal, K, kappa, rounded: bool = True):
    """Hess phi~(z*) = Hess phi_bar(z*) = diag(f'_i) K diag(f'_i) (+) diag(kappa), f'_i(z*_i) =
    1 / sqrt(1 - z*_i^2) (Appendix A): rows of doubles, each rounded once from `exact.DIGITS`
    digits (rows of mpf with ``rounded=False``)."""
    n, size = len(K), len(z_goal)
    with mpmath.workdps(exact.DIGITS):
        fp = [1 / mpmath.sqrt(1 - mpmath.mpf(z_goal[i]) ** 2) for i in range(n)]
        Hz = [[mpmath.mpf(0)] * size for _ in range(size)]
        for i in range(n):
            for j in range(n):
                Hz[i][j] = fp[i] * mpmath.mpf(K[i][j]) * fp[j]
        for i in range(n, size):
            Hz[i][i] = mpmath.mpf(kappa[i - n])
        return exact.to_floats(Hz) if rounded else Hz


def kd_rule(spec: Spec) -> dict:
    """How K_d was chosen, where nfgen chose it: `Kd: critical` at the goal (Section 5.2)."""
    zeta = spec.controller.damping_ratio
    return {} if zeta is None else {"Kd_rule": {"critical": True, "damping_ratio": zeta,
                                                "linearised_at": "q_goal", "form": "modal (full matrix)"}}


def paper_entries(spec: Spec, model: ModelSpace, controller: dict) -> dict:
    """The manifest's `paper` block of Example 2: the image box and A, n, m, K, kappa, the collars
    rho, the goal in z, zeta, q and y, K_d, the spectrum of Hess phi(q*), the joint limits."""
    gains, goal = box_torus_entries(spec, model)
    paper = {**camera_entries(spec), **gains, "rho": list(spec.model_space.collars), **goal,
             "y_goal": list(model.y_goal), "Kd": [list(row) for row in spec.controller.Kd],
             **kd_rule(spec)}
    if model.goal_curvature:
        paper["goal_hessian_eigenvalues"] = list(model.goal_curvature)
    return {**paper, **limit_entries(spec, model)}
