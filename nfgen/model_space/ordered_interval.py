"""The ordered-interval model space (20) and Koditschek's navigation function (21).

Z = {z in R^n : z_{i+1} - z_i >= rho_i, i = 0..n} with z_0 = y_min, z_{n+1} = y_max; for
Example 1, Z = I_rho and g is the identity (Section 4.1.4).
"""

from __future__ import annotations

import sympy as sp

from nfgen.geometry import Condition, Geometry
from nfgen.model_space.base import ModelSpace
from nfgen.model_space.manifest import camera_entries
from nfgen.spec.model import Spec
from nfgen.symbolic import real_number, symbols, total_jacobian


def collar_gaps(prefix: str, v, v_min: float, v_max: float):
    """Named gaps d_i = v_{i+1} - v_i, i = 0..n, with the fixed ends v_0 = v_min, v_{n+1} = v_max.

    They are intermediates of their own so that each is one subtraction of nearby numbers
    (exact by Sterbenz's lemma near the collar), not a sum that SymPy reorders and folds.
    """
    ends = [sp.Float(v_min), *v, sp.Float(v_max)]
    gaps = symbols(prefix, len(ends) - 1)
    return gaps, tuple((d, ends[i + 1] - ends[i]) for i, d in enumerate(gaps))


def collar_margins(prefix: str, gaps, collars):
    """Named margins d_i - rho_i and the interior of (20): every margin > 0."""
    margins = symbols(prefix, len(gaps))
    bindings = tuple((m, d - sp.Float(r)) for m, d, r in zip(margins, gaps, collars))
    conditions = tuple(Condition(m, f"collar {i}: gap d_{i} > rho_{i} = {r:g}")
                       for i, (m, r) in enumerate(zip(margins, collars)))
    return margins, bindings, conditions


def navigation_function(z, z_goal, gaps, margins, gap_bindings, collars, k):
    """phi~ of (21) and its gradient, through the named intermediates s, Pi and w.

    phi-bar = s^k / Pi with s = ||z - z*||^2 and Pi = prod_i (d_i^2 - rho_i^2), so
    phi~ = (phi-bar / (1 + phi-bar))^(1/k) = s w^(-1/k) with w = s^k + Pi.  This has neither the
    inf/inf of (21) as Pi -> 0 at the collar boundary (phi~ -> 1) nor 0/0 at the goal; the value
    is clamped by min(1, .), since at the boundary rounding can give 1 + 1 ulp where the exact
    value is 1 - O(Pi).  Each collar factor is (d_i - rho_i)(d_i + rho_i), which keeps its
    relative accuracy as d_i -> rho_i.  The gradient is written as
        Dphi~ = w^(-1/k - 1) (Pi Ds - (s/k) DPi),
    which is what the quotient rule gives after (w - s^k) = Pi cancels exactly: differentiating
    s w^(-1/k) term by term would subtract two nearly equal numbers near the boundary.
    Returns (bindings, value, gradient column).
    """
    s_, pi_, w_ = sp.Symbol("s", real=True), sp.Symbol("collar_product", real=True), sp.Symbol("w", real=True)
    k = sp.Integer(k) if isinstance(k, int) else sp.Float(k)
    s_expr = sum(((zi - sp.Float(gi)) ** 2 for zi, gi in zip(z, z_goal)), sp.Integer(0))
    pi_expr = sp.Mul(*[m * (d + sp.Float(r)) for m, d, r in zip(margins, gaps, collars)])
    bindings = gap_bindings + ((s_, s_expr), (pi_, pi_expr), (w_, s_ ** k + pi_))
    grad_s = total_jacobian([s_expr], z, gap_bindings).T
    grad_pi = total_jacobian([pi_expr], z, gap_bindings).T
    gradient = w_ ** (-1 / k - 1) * (pi_ * grad_s - (s_ / k) * grad_pi)
    return bindings, sp.Min(sp.Integer(1), s_ * w_ ** (-1 / k)), gradient


def ordered_interval(spec: Spec, geometry: Geometry) -> ModelSpace:
    y = geometry.y
    z = symbols("z", geometry.ny)
    y_min, y_max = geometry.image_edges
    collars = spec.model_space.collars
    goal_subs = dict(zip(geometry.q, map(sp.Float, spec.goal_q)))
    y_goal = tuple(real_number(e.xreplace(goal_subs)) for e in geometry.camera_map)

    image_gaps, image_bindings = collar_gaps("e", y, y_min, y_max)
    _, image_margins, image_space = collar_margins("image_margin", image_gaps, collars)
    model_gaps, gap_bindings = collar_gaps("d", z, y_min, y_max)
    margins, margin_bindings, interior = collar_margins("margin", model_gaps, collars)
    model_bindings, nf, gradient = navigation_function(z, y_goal, model_gaps, margins, gap_bindings + margin_bindings,
                                                       collars, spec.model_space.k)
    return ModelSpace(
        kind="ordered_interval", y=y, z=z,
        image_bindings=image_bindings + image_margins, image_space=image_space,
        model_bindings=model_bindings, interior=interior,
        image_to_model=sp.Matrix(y), nf=nf, nf_gradient=gradient,
        y_goal=y_goal, z_goal=y_goal,
    )


def paper_entries(spec: Spec, model: ModelSpace, controller: dict) -> dict:
    """The manifest's `paper` block of Example 1: l, alpha, y_min, y_max, the collars rho, k,
    the goal in q and y (the controller has no entries of its own here)."""
    return {**camera_entries(spec), "rho": list(spec.model_space.collars), "k": spec.model_space.k,
            "q_goal": list(spec.goal_q), "y_goal": list(model.y_goal)}
