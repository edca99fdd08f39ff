"""Small symbolic helpers shared by the geometry, model-space and derivation stages."""

from __future__ import annotations

import math

import sympy as sp

Bindings = tuple[tuple[sp.Symbol, sp.Expr], ...]


def symbols(prefix: str, n: int) -> tuple[sp.Symbol, ...]:
    """prefix0, prefix1, ... as real SymPy symbols."""
    return tuple(sp.Symbol(f"{prefix}{i}", real=True) for i in range(n))


def matmul(*factors) -> sp.Matrix:
    """The product of matrices, each entry one sum of its non-zero terms: the same expressions as
    SymPy's ``A * B``, which (through its domain matrices) asks every entry whether 0 times it is 0
    and so queries the assumptions of each large expression (the pull-backs of a chain's gradient
    took half a second so)."""
    out = sp.Matrix(factors[0])
    for factor in factors[1:]:
        B = sp.Matrix(factor)
        if out.cols != B.rows:
            raise ValueError(f"matmul: shapes {out.shape} and {B.shape} do not align")
        rows = [[out[i, k] for k in range(out.cols)] for i in range(out.rows)]
        cols = [[B[k, j] for k in range(B.rows)] for j in range(B.cols)]
        out = sp.Matrix(out.rows, B.cols, [sp.Add(*[a * b for a, b in zip(row, col) if a != 0 and b != 0])
                                           for row in rows for col in cols])
    return out


def total_jacobian(exprs, variables, bindings: Bindings = (), known=None) -> sp.Matrix:
    """d exprs / d variables where exprs may use named intermediates b_j = f_j(variables, b_<j).

    Chain rule through the bindings: d/dx = partial/dx + sum_j partial/db_j * db_j/dx, with each
    db_j/dx kept in terms of the variables and the earlier intermediates, so the result still
    reads through the named intermediates and CSE sees the same atoms as in the value.
    ``known`` maps intermediates to their total derivatives (rows) when a closed form is cheaper,
    such as the geometric Jacobian of a chain's pose.
    """
    known = known or {}
    x = list(variables)
    total: dict[sp.Symbol, list] = {}

    def row(expr: sp.Expr) -> list:
        # the terms of each entry gathered first and summed once (a Matrix sum per intermediate
        # re-flattens the growing sums each time: twice the time for the same expressions)
        uses = expr.free_symbols              # d expr / d a is zero for any a it does not hold
        terms = [[expr.diff(v)] if v in uses else [] for v in x]
        for a, da in total.items():
            if a not in uses:
                continue
            partial = sp.diff(expr, a)
            if partial != 0:
                for entry, d in zip(terms, da):
                    entry.append(partial * d)
        return [sp.Add(*entry) for entry in terms]

    for b, expr in bindings:
        total[b] = list(known[b]) if b in known else row(expr)
    return sp.Matrix([row(sp.sympify(e)) for e in exprs])


def powers_in(expr: sp.Expr) -> set:
    """``expr.atoms(sp.Pow)``, by a plain walk: a third of the time of SymPy's traversal
    generator (lowering asks it of every expression a layer or a kernel prepares: 0.07 -> 0.02 s
    for the four committed specs)."""
    out, stack = set(), [expr]
    while stack:
        e = stack.pop()
        if e.is_Pow:
            out.add(e)
        stack.extend(a for a in e.args if not a.is_Atom)
    return out


def read_roots(expr, roots: dict):
    """``expr`` (or a matrix of them) with every power s^e of a sum s in ``roots`` (s -> a
    non-negative root r of it) written r^(2e): sqrt(s) is r, 1/s is r^-2, s itself r^2 where it
    is a node of the expression (a sum flattened into a larger sum is not one)."""
    if not roots:
        return expr
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(lambda e: read_roots(e, roots))
    rule = {p: roots[p.base] ** (2 * p.exp) for p in powers_in(expr) if p.base in roots}
    rule.update({s: r ** 2 for s, r in roots.items()})
    return expr.xreplace(rule)


def inline(expr: sp.Expr, bindings: Bindings) -> sp.Expr:
    """``expr`` with the named intermediates replaced by their definitions."""
    for b, definition in reversed(bindings):
        expr = expr.xreplace({b: definition})
    return expr


def evaluate(exprs, bindings: Bindings, values: dict, digits: int = 30) -> list[sp.Expr]:
    """The numbers ``exprs`` take at ``values`` (symbol -> number), through the named
    intermediates one at a time: as `inline` then substitution, but without building the
    expanded expression (which for a six-joint chain is large)."""
    env = {k: sp.Float(v, digits) for k, v in values.items()}
    for b, definition in bindings:
        env[b] = definition.xreplace(env).evalf(digits)
    return [sp.sympify(e).xreplace(env).evalf(digits) for e in exprs]


def constant(value: float) -> sp.Expr:
    """A spec number as an exact Integer when it is whole (so 1.0*x prints as x), else a Float."""
    value = float(value)
    if value.is_integer() and abs(value) < 2**53:
        return sp.Integer(int(value))
    return sp.Float(value)


def constant_matrix(rows) -> sp.Matrix:
    return sp.Matrix([[constant(v) for v in row] for row in rows])


def real_number(expr) -> float:
    """``expr`` as a float where it is a finite real number, else NaN (a goal outside V can make
    the camera map complex or infinite; the goal check then refuses it with its own message)."""
    try:
        value = complex(sp.sympify(expr).evalf())
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return float("nan")
    if value.imag != 0 or not math.isfinite(value.real):
        return float("nan")
    return value.real
