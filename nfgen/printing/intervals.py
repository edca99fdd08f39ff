"""A guard's two bounds on one variable, a < x and x < b, printed as one comparison |x - m| < h.

A joint limit, an image's edges and a collar each bound a coordinate on both sides: two compares
and two branches per coordinate, which in the Buehler arm's `nf` are a tenth of its time.  As
|x - m| < h they are a subtraction, an absolute value (a mask) and one compare.

Only a condition that reads a bound exactly is taken: ``x + k > 0`` or ``k - x > 0`` for a
symbol x and a number k, one rounding, whose sign is the exact sign of x + k (a sum of two
doubles rounds to zero only when it is zero), so the guard's two conditions accept exactly the
doubles of the open interval (a, b).  The doubles m and h are then chosen so that the one test
never accepts a value the two refuse: rounding is monotone, so fl(x - m) <= fl(a - m) <= -h for
every x <= a, and fl(x - m) >= fl(b - m) >= h for every x >= b (`interval`).  It may refuse a
value within an ulp of h of either end that the two accept; a NaN or an infinity it refuses as
they do.  The kernel's facts (the sign analysis of `kernel._defined_where`) stay the guard's own
conditions, which the printed test implies.  Where one variable has two lower (or upper) bounds
in one guard, the tighter one is the test: the guard's conditions share one error.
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
    k = numbers[0] if numbers else 0
    sign, x = terms[0].as_coeff_Mul()
    if not x.is_Symbol or sign not in (1, -1):
        return None
    k = float(k)
    if not math.isfinite(k):
        return None
    return (x, True, -k) if sign == 1 else (x, False, k)


def interval(a: float, b: float) -> tuple[float, float] | None:
    """The doubles (m, h) of a test |fl(x - m)| < h that accepts no double outside (a, b) and
    every one inside but within an ulp of h of an end; None if (a, b) is empty or m, h are not
    finite."""
    if not a < b:
        return None
    m = a / 2 + b / 2
    h = min(m - a, b - m)                # fl(m - a) = -fl(a - m): rounding is symmetric
    if not (math.isfinite(m) and math.isfinite(h) and h > 0.0):
        return None
    assert a - m <= -h and b - m >= h    # the two ends refused, so all beyond them (monotone)
    return m, h


def interval_tests(conditions) -> list:
    """A guard's conditions as it prints them: a condition expr, or (x, m, h) for |x - m| < h
    where the guard bounds x on both sides, in the place of x's first bound; a bound that another
    bound of x in the guard implies is left out."""
    bounds: dict = {}
    for c in conditions:
        b = bound(c)
        if b is not None:
            lower, upper = bounds.setdefault(b[0], ([], []))
            (lower if b[1] else upper).append((b[2], c))
    tests, done = [], set()
    for c in conditions:
        b = bound(c)
        if b is None:
            tests.append(c)
            continue
        x = b[0]
        if x in done:
            continue
        done.add(x)
        lower, upper = bounds[x]
        tight = [max(lower, key=lambda v: v[0])] if lower else []
        tight += [min(upper, key=lambda v: v[0])] if upper else []
        both = interval(tight[0][0], tight[1][0]) if lower and upper else None
        if both is None:
            tests += [c for c in conditions if any(c is t[1] for t in tight)]
        else:
            tests.append((x, *both))
    return tests
