"""A guard's bounds on one symbol printed as comparisons with the symbol itself.

Joint limits, an image's edges and collars bound a coordinate: the kernel writes each bound as a
condition ``expr > 0`` (x - a > 0, b - x > 0), a subtraction before each compare.  Printed as
x > a and x < b there is none, and a symmetric pair a = -b is one compare, |x| < b (a mask and a
compare where there were two compares and two branches).  In the Buehler arm's `nf` the guards
were a tenth of its time.

Only a condition that reads a bound exactly is taken: ``x + k`` or ``k - x`` for a symbol x and a
number k, one rounding, whose sign is the exact sign of x + k (a sum of two doubles rounds to zero
only when it is zero), so the printed comparison accepts exactly the doubles the condition does,
NaN refused as before.  Where one symbol has two lower (or upper) bounds in one guard, the tighter
is the test: the guard's conditions share one error.  The kernel's facts (the sign analysis of
`guards.defined_where`) stay the guard's own conditions.
"""

from __future__ import annotations

import math

import sympy as sp


def bound(condition: sp.Expr) -> tuple[sp.Symbol, bool, float] | None:
    """(x, is a lower bound, the bound) where ``condition > 0`` reads a < x or x < b exactly
    (x + k or k - x, including x and -x alone: k = 0), else None."""
    terms = sp.Add.make_args(condition)
    numbers = [t for t in terms if t.is_Number]
    terms = [t for t in terms if not t.is_Number]
    if len(terms) != 1 or len(numbers) > 1:
        return None
    sign, x = terms[0].as_coeff_Mul()
    if not x.is_Symbol or sign not in (1, -1):
        return None
    k = float(numbers[0]) if numbers else 0.0
    if not math.isfinite(k):
        return None
    return (x, True, -k + 0.0) if sign == 1 else (x, False, k)


def interval_tests(conditions) -> list:
    """A guard's conditions as it prints them: a condition expr, or (x, a, b) for a < x < b where
    the guard bounds the symbol x (a or b None where it bounds one side), in the place of x's
    first bound; a bound that a tighter one of x in the guard implies is left out."""
    read = [(c, bound(c)) for c in conditions]
    bounds: dict = {}
    for _, b in read:
        if b is not None:
            lower, upper = bounds.setdefault(b[0], (set(), set()))
            (lower if b[1] else upper).add(b[2])
    tests, done = [], set()
    for c, b in read:
        if b is None:
            tests.append(c)
        elif b[0] not in done:
            done.add(b[0])
            lower, upper = bounds[b[0]]
            tests.append((b[0], max(lower) if lower else None, min(upper) if upper else None))
    return tests
