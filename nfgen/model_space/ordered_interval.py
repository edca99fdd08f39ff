"""The ordered-interval model space (20) and Koditschek's navigation function (21).

Z = {z in R^n : z_{i+1} - z_i >= rho_i, i = 0..n} with z_0 = y_min, z_{n+1} = y_max; for
Example 1, Z = I_rho and g is the identity (Section 4.1.4).
"""

from __future__ import annotations

import sympy as sp

from nfgen.geometry import Condition, Geometry
from nfgen.geometry.camera_map import symbols
from nfgen.model_space.base import ModelSpace
from nfgen.spec.model import Spec


def collar_gaps(z, z_min: float, z_max: float):
    """d_i = z_{i+1} - z_i for i = 0..n, with the fixed ends z_0 = z_min, z_{n+1} = z_max."""
    ends = [sp.Float(z_min), *z, sp.Float(z_max)]
    return [ends[i + 1] - ends[i] for i in range(len(ends) - 1)]


def navigation_function(z, z_goal, gaps, collars, k) -> sp.Expr:
    """phi~ of (21) in the form s / (s^k + Pi)^(1/k), which is the same function.

    phi-bar = s^k / Pi with s = ||z - z*||^2 and Pi = prod_i (d_i^2 - rho_i^2); then
    phi~ = (phi-bar / (1 + phi-bar))^(1/k) = s / (s^k + Pi)^(1/k).  Unlike (21) this has no
    inf/inf as Pi -> 0 at the collar boundary (phi~ -> 1) and no 0/0 at the goal.  Each collar
    factor is written (d_i - rho_i)(d_i + rho_i) so that it keeps its relative accuracy as
    d_i -> rho_i.
    """
    s = sum(((zi - sp.Float(gi)) ** 2 for zi, gi in zip(z, z_goal)), sp.Integer(0))
    collar_product = sp.Mul(*[(d - sp.Float(r)) * (d + sp.Float(r)) for d, r in zip(gaps, collars)])
    k = sp.Integer(k) if isinstance(k, int) else sp.Float(k)
    return s * (s ** k + collar_product) ** (-1 / k)


def ordered_interval(spec: Spec, geometry: Geometry) -> ModelSpace:
    y = symbols("y", geometry.ny)
    z = symbols("z", geometry.ny)
    y_min, y_max = geometry.image_edges
    collars = spec.model_space.collars
    goal_subs = dict(zip(geometry.q, map(sp.Float, spec.goal_q)))
    y_goal = tuple(float(e.xreplace(goal_subs)) for e in geometry.camera_map)

    def interior(v, name):
        return tuple(
            Condition(d - sp.Float(r), f"collar {i}: {name} gap d_{i} > rho_{i}")
            for i, (d, r) in enumerate(zip(collar_gaps(v, y_min, y_max), collars))
        )

    gaps = collar_gaps(z, y_min, y_max)
    nf = navigation_function(z, y_goal, gaps, collars, spec.model_space.k)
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
        kind="ordered_interval", y=y, z=z, image_space=interior(y, "image"), interior=interior(z, "model"),
        image_to_model=sp.Matrix(y), nf=nf, y_goal=y_goal, z_goal=y_goal, paper=paper,
    )
