"""Operation counts of kernel expressions: SymPy's `count_ops`, the same numbers, faster.

The manifest reports each function's operations as the sum of `sympy.count_ops` over its
steps, and `lowering.lower` sizes each intermediate's expansion by it.  SymPy's version spends two
thirds of its time in `fraction`, which builds the numerator and denominator of every product as
new products (each flattened, its assumptions asked), and the rest adding up its count as a
symbolic sum (ADD + 2*MUL + ...).  `count_ops` here follows SymPy's rules node by node (its
branches are quoted in the comments) but reads a product's numerator and denominator as lists
of factors, builds only what SymPy would evaluate into something else (a number times a sum is
distributed), counts in integers and remembers each subexpression's count.  Anything outside
the expressions kernels hold (symbolic exponents, exp, relations, derivatives) is counted by
SymPy itself.  tests/test_printing_kernel.py holds the two to the same numbers on every step of
the committed specs' kernels and on random expressions.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy import S
from sympy.core.operations import LatticeOp


class _Unsupported(Exception):
    """A node whose count only SymPy's own rules give (it is counted by `sympy.count_ops`)."""


def count_ops(expr) -> int:
    """`sympy.count_ops(expr)` (visual=False), for an expression."""
    if not isinstance(expr, sp.Expr) or expr.is_Relational:
        return int(sp.count_ops(expr))
    try:
        return _ops(expr)
    except _Unsupported:
        return int(sp.count_ops(expr))


def _negative(a) -> bool:
    """SymPy's `_coeff_isneg`: the leading number of ``a`` is negative."""
    if a.is_Mul:
        a = a.args[0]
    return bool(a.is_Number and a.is_extended_negative)


@lru_cache(maxsize=1 << 17)
def _ops(a) -> int:
    """The operations count_ops adds for the node ``a`` and everything it then visits."""
    if a.is_Rational:
        if a is not S.One:
            return (a.p < 0) + (a.q != 1)      # -1/3 = NEG + DIV
        return 0
    if a.is_Mul:
        return _product(list(a.args))
    if a.is_Add:
        total = 0
        terms = a.args
        negatives = 0
        for i, term in enumerate(terms):
            if _negative(term):                # counted as -term after a SUB (or a NEG first)
                negatives += 1
                total += _negated(term)
            else:
                total += _ops(term)
            total += i > 0                     # ADD or SUB
        if negatives == len(terms):            # -x - y = NEG + SUB
            total += 1
        return total                           # -x + y = SUB: ADD recorded, then SUB - ADD: no change
    return _after(a)


def _negated(term) -> int:
    """The count of -term for a term with a negative leading number (pushed by the Add branch)."""
    if term.is_Number:
        return _ops(-term)
    factors = [-term.args[0]] + list(term.args[1:])
    if factors[0] is S.One:
        factors = factors[1:]
    return _ops(factors[0]) if len(factors) == 1 else _product(factors)


def _product(factors: list) -> int:
    """The Mul branch of count_ops for the product of ``factors`` (a canonical Mul's arguments, or
    the numerator or denominator SymPy's `fraction` would build from them)."""
    total = 0
    if _negative(factors[0]):                  # NEG, and count -a (its leading number negated)
        total += 1
        lead = -factors[0]
        factors = ([lead] if lead is not S.One else []) + factors[1:]
    numer, denom = _fraction(factors)
    if all(f.is_Integer for f in numer):       # n is an integer: DIV (NEG), then d
        n = 1
        for f in numer:
            n *= int(f)
        return total + 1 + (n < 0) + _node(denom)
    if denom:                                  # d is not 1: d (unless an integer), DIV, n
        if not all(f.is_Integer for f in denom):
            total += _node(denom)
        return total + 1 + _node(numer)
    if len(factors) == 1:                      # the leading -1 dropped: the one factor, as a node
        return total + _after(factors[0])      # after the if/elif of count_ops (an Add adds no ADD)
    return total + len(factors) - 1 + sum(_ops(f) for f in factors)     # MUL * (len(args) - 1)


def _fraction(factors: list) -> tuple[list, list]:
    """`sympy.fraction` of the product of ``factors``, as its numerator's and denominator's factors."""
    numer, denom = [], []
    for term in factors:
        if term.is_Pow:
            b, ex = term.as_base_exp()
            if not ex.is_Rational:
                raise _Unsupported(term)
            if ex.is_negative:
                denom.append(b if ex is S.NegativeOne else sp.Pow(b, -ex))
            else:
                numer.append(term)
        elif isinstance(term, sp.exp):
            raise _Unsupported(term)
        elif term.is_Rational and not term.is_Integer:
            if term.p != 1:
                numer.append(sp.Integer(term.p))
            denom.append(sp.Integer(term.q))
        else:
            numer.append(term)
    return numer, denom


def _node(factors: list) -> int:
    """The count of Mul(*factors) as count_ops would visit it."""
    if not factors:
        return 0
    if len(factors) == 1:
        return _ops(factors[0])
    if len(factors) == 2 and any(f.is_Number for f in factors) and any(f.is_Add for f in factors):
        return _ops(sp.Mul(*factors))          # a number times a sum: SymPy distributes it
    return _product(factors)


def _after(a) -> int:
    """The checks count_ops makes after its Rational/Mul/Add branches."""
    if a.is_Pow and a.exp is S.NegativeOne:
        return 1 + _ops(a.base)                # DIV
    if a == S.Exp1 or (a.is_Pow and a.base == S.Exp1):
        raise _Unsupported(a)
    total = 0
    if a.is_Mul or isinstance(a, LatticeOp):
        total += len(a.args) - 1               # MUL, MAX, MIN ... once per further argument
    elif a.args and (a.is_Pow or a.is_Function):
        total += 1
    elif a.args and isinstance(a, (sp.Derivative, sp.Integral, sp.Sum)):
        raise _Unsupported(a)
    if not a.is_Symbol:
        total += sum(_ops(x) for x in a.args)
    return total
