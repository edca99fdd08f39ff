"""Conditions of the visible and safe sets: strict inequalities ``expr > 0``."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class Condition:
    """A strict inequality ``expr > 0`` that a point must satisfy; ``what`` names it.

    Conditions of a lower ``stage`` are checked first: a later one may only be defined where the
    earlier ones hold (a projection p_1/p_2 only once the depth p_2 > 0 is known).
    """

    expr: sp.Expr
    what: str
    stage: int = 0


def limit_conditions(q, limits, names) -> tuple[Condition, ...]:
    """lo < q_j < hi for each limited joint."""
    out = []
    for qi, lim, name in zip(q, limits, names):
        if lim is not None:
            out.append(Condition(qi - sp.Float(lim[0]), f"joint {name} above its lower limit {lim[0]:g}"))
            out.append(Condition(sp.Float(lim[1]) - qi, f"joint {name} below its upper limit {lim[1]:g}"))
    return tuple(out)
