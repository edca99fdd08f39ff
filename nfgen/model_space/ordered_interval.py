"""The ordered-interval model space (20) and Koditschek's navigation function (21).

Z = {z in R^n : z_{i+1} - z_i >= rho_i, i = 0..n} with z_0 = y_min, z_{n+1} = y_max; for
Example 1, Z = I_rho and g is the identity (Section 4.1.4).
"""

from __future__ import annotations

import sympy as sp

from nfgen.geometry import Condition, Geometry
from nfgen.model_space.base import ModelSpace
from nfgen.spec.model import Spec
from nfgen.symbolic import symbols, total_jacobian


def collar_gaps(prefix: str, v, v_min: float, v_max: float):
    """Named gaps d_i = v_{i+1} - v_i, i = 0..n, with the fixed ends v_0 = v_min, v_{n+1} = v_max.

    They are intermediates of their own so that each is one subtraction of nearby numbers
    (exact by Sterbenz's lemma near the collar), not a sum that SymPy reorders and folds.
    """
    ends = [sp.Float(v_min), *v, sp.Float(v_max)]
    gaps = symbols(prefix, len(ends) - 1)
    return gaps, tuple((d, ends[i + 1] - ends[i]) for i, d in enumerate(gaps))


def collar_conditions(gaps, collars, name: str) -> tuple[Condition, ...]:
    """The interior of (20): d_i - rho_i > 0 for every collar."""
    return tuple(Condition(d - sp.Float(r), f"collar {i}: {name} gap d_{i} > rho_{i} = {r:g}")
                 for i, (d, r) in enumerate(zip(gaps, collars)))


def navigation_function(z, z_goal, gaps, collars, k) -> tuple[sp.Expr, sp.Expr]:
    """phi~ of (21), as (value, smooth form): two expressions of the same function.

    phi-bar = s^k / Pi with s = ||z - z*||^2 and Pi = prod_i (d_i^2 - rho_i^2), so
    phi~ = (phi-bar / (1 + phi-bar))^(1/k) = s (s^k + Pi)^(-1/k).  This has neither the inf/inf
    of (21) as Pi -> 0 at the collar boundary (phi~ -> 1) nor 0/0 at the goal, and no singular
    power at s = 0, so its gradient is finite at the goal.  The value is clamped by min(1, .):
    at the boundary rounding can give 1 + 1 ulp where the exact value is 1 - O(Pi).  Each
    collar factor is (d_i - rho_i)(d_i + rho_i), which keeps its relative accuracy as d_i -> rho_i.
    """
    s = sum(((zi - sp.Float(gi)) ** 2 for zi, gi in zip(z, z_goal)), sp.Integer(0))
    collar_product = sp.Mul(*[(d - sp.Float(r)) * (d + sp.Float(r)) for d, r in zip(gaps, collars)])
    k = sp.Integer(k) if isinstance(k, int) else sp.Float(k)
    smooth = s * (s ** k + collar_product) ** (-1 / k)
    return sp.Min(sp.Integer(1), smooth), smooth


def ordered_interval(spec: Spec, geometry: Geometry) -> ModelSpace:
    y = geometry.y
    z = symbols("z", geometry.ny)
    y_min, y_max = geometry.image_edges
    collars = spec.model_space.collars
    goal_subs = dict(zip(geometry.q, map(sp.Float, spec.goal_q)))
    y_goal = tuple(float(e.xreplace(goal_subs)) for e in geometry.camera_map)

    image_gaps, image_bindings = collar_gaps("e", y, y_min, y_max)
    model_gaps, model_bindings = collar_gaps("d", z, y_min, y_max)
    nf, smooth = navigation_function(z, y_goal, model_gaps, collars, spec.model_space.k)
    paper = {
        "l": list(spec.features.l),
        "alpha": [spec.camera.alpha_min, spec.camera.alpha_max],
        "y_min": y_min,
        "y_max": y_max,
        "rho": list(collars),
        "k": spec.model_space.k,
        "q_goal": list(spec.goal_q),
        "y_goal": list(y_goal),
    }
    return ModelSpace(
        kind="ordered_interval", y=y, z=z,
        image_bindings=image_bindings, image_space=collar_conditions(image_gaps, collars, "image"),
        model_bindings=model_bindings, interior=collar_conditions(model_gaps, collars, "model"),
        image_to_model=sp.Matrix(y), nf=nf,
        nf_gradient=total_jacobian([smooth], z, model_bindings).T,
        y_goal=y_goal, z_goal=y_goal, paper=paper,
    )
