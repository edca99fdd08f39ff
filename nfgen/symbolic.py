"""Small symbolic helpers shared by the geometry, model-space and derivation stages."""

from __future__ import annotations

import sympy as sp

Bindings = tuple[tuple[sp.Symbol, sp.Expr], ...]


def symbols(prefix: str, n: int) -> tuple[sp.Symbol, ...]:
    """prefix0, prefix1, ... as real SymPy symbols."""
    return tuple(sp.Symbol(f"{prefix}{i}", real=True) for i in range(n))


def total_jacobian(exprs, variables, bindings: Bindings = ()) -> sp.Matrix:
    """d exprs / d variables where exprs may use named intermediates b_j = f_j(variables, b_<j).

    Chain rule through the bindings: d/dx = partial/dx + sum_j partial/db_j * db_j/dx, with each
    db_j/dx kept in terms of the variables and the earlier intermediates, so the result still
    reads through the named intermediates and CSE sees the same atoms as in the value.
    """
    x = sp.Matrix(variables)
    total: dict[sp.Symbol, sp.Matrix] = {}
    for b, expr in bindings:
        row = sp.Matrix([expr]).jacobian(x)
        for a, da in total.items():
            partial = sp.diff(expr, a)
            if partial != 0:
                row += partial * da
        total[b] = row
    exprs = sp.Matrix(exprs)
    jac = exprs.jacobian(x)
    for b, db in total.items():
        partial = exprs.diff(b)
        if any(p != 0 for p in partial):
            jac += partial * db
    return jac


def inline(expr: sp.Expr, bindings: Bindings) -> sp.Expr:
    """``expr`` with the named intermediates replaced by their definitions."""
    for b, definition in reversed(bindings):
        expr = expr.xreplace({b: definition})
    return expr


def constant(value: float) -> sp.Expr:
    """A spec number as an exact Integer when it is whole (so 1.0*x prints as x), else a Float."""
    value = float(value)
    if value.is_integer() and abs(value) < 2**53:
        return sp.Integer(int(value))
    return sp.Float(value)


def constant_matrix(rows) -> sp.Matrix:
    return sp.Matrix([[constant(v) for v in row] for row in rows])
