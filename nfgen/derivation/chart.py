"""The chart: how the functions of q read a model space (Section 4), and the helpers every
function family of the derivation builds with (`fn`, the guards of D, phi(q) and its gradient
with the joint-limit terms).  `functions.derive` builds the contract's functions from a `Chart`;
`pose_chart` (Example 3, g holding c^-1) and `plant` (the dynamics) build theirs with the same
helpers."""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from nfgen.derivation.ir import Check, FunctionDef
from nfgen.geometry import Geometry
from nfgen.model_space import ModelSpace
from nfgen.model_space.domain import safe_set
from nfgen.symbolic import symbols


def as_column(exprs) -> tuple[sp.Expr, ...]:
    return tuple(sp.Matrix(exprs))


def as_entries(m: sp.Matrix) -> tuple[sp.Expr, ...]:
    return tuple(m[i, j] for i in range(m.rows) for j in range(m.cols))


def checks_by_stage(conditions, error: str) -> list[Check]:
    """One guard per stage of ``conditions`` (in stage order), each returning ``error``."""
    stages = sorted({c.stage for c in conditions})
    return [Check(tuple(c.expr for c in conditions if c.stage == s), error) for s in stages]


def fn(name, doc, inputs, bindings, checks, outputs, returns_bool=False, public=True) -> FunctionDef:
    """A FunctionDef from lists (``checks`` in the order they are tested)."""
    return FunctionDef(name, doc, tuple(inputs), tuple(bindings), tuple(checks), tuple(outputs), returns_bool, public)


def domain_of_q(geometry: Geometry, model: ModelSpace):
    """The layers of intermediates from q, the guards of the safe set D (one per stage of each
    group of `model_space.domain.safe_set`, in its order) and its conditions, flat."""
    layers, groups = safe_set(geometry, model)
    checks = [c for conditions, error in groups for c in checks_by_stage(conditions, error)]
    return layers, checks, tuple(c for conditions, _ in groups for c in conditions)


def nf_of_q(model: ModelSpace, pull, at=None):
    """phi(q) and D_q phi^T, with a chain's joint-limit terms (`model_space.joint_limits`).

    ``pull`` takes a column in z to its pull-back in q (D(g o c)^T times it, however factored).
    Without limits phi = phi~ o g o c and D_q phi^T = pull(Dphi~^T) (Section 4).  With limits
    phi = sigma(phi-bar + beta) and D_q phi^T = (pull(Dphi-bar^T) + D_q beta^T) / (1 + phi-bar +
    beta)^2.  ``at`` renames the model coordinates (to those measured through the image).
    Returns (the extra layers of intermediates, after the model's, phi, D_q phi^T).
    """
    if model.limits is None:
        layer, col = _named_column(model.nf_gradient.xreplace(at or {}), "dphi_dz")
        return (layer,), model.nf, pull(col)
    total = sp.Symbol("phi_total", real=True)
    layers, gradient_bar = phi_bar_gradient_of_q(model, pull, at)
    layers += (((total, model.phi_bar + model.limits.beta),),)
    return layers, total / (1 + total), gradient_bar / (1 + total) ** 2


def phi_bar_gradient_of_q(model: ModelSpace, pull, at=None):
    """D_q phi-bar^T = pull(Dphi-bar^T) (+ D_q beta^T for joint limits), the numerator of D_q phi^T
    in `nf_of_q`, and the layers of the limit terms it reads.  ``pull`` and ``at`` as there."""
    layer, col = _named_column(model.phi_bar_gradient.xreplace(at or {}), "dphi_bar_dz")
    gradient = pull(col)
    if model.limits is None:
        return (layer,), gradient
    return (layer, model.limits.bindings), gradient + model.limits.gradient


def _named_column(col: sp.Matrix, prefix: str):
    """(a layer naming the entries of ``col`` prefix0, prefix1, ..., the column of those names;
    a constant entry stays): a pull-back reads each entry several times (once per joint and
    entry of a wrench), and a name keeps its expressions small to build, match and CSE."""
    names = symbols(prefix, len(col))
    layer = tuple((n, e) for n, e in zip(names, col) if not e.is_number)
    return layer, sp.Matrix([e if e.is_number else n for n, e in zip(names, col)])


@dataclass(frozen=True)
class Chart:
    """How the functions of q read a model space: the one interface `derive` builds the
    contract's function list from (Section 4).

    ``layers`` are the layers of named intermediates from q to z, ``checks`` the ordered guards
    of D and ``conditions`` the same as `Condition`s (`domain_of_q`); ``model_map`` is z(q) and
    ``jacobian`` D_q(g o c) in those intermediates; ``pull(col)`` is D_q(g o c)^T col, however the
    model space factors it (Dc^T Dg^T col for an image space, J_s^T Df_spatial^T col for a
    chain's pose); ``image_to_model`` is the kernel of g(y) where g is symbolic (None where g
    holds the inverse camera map and is a composite); ``docs`` the docstrings that name the model
    space's own equations."""

    layers: tuple
    checks: tuple[Check, ...]
    conditions: tuple
    model_map: tuple[sp.Expr, ...]
    jacobian: sp.Matrix
    pull: object
    image_to_model: FunctionDef | None
    docs: dict
    extras: dict = field(default_factory=dict)
