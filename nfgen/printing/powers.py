"""Powers with a constant exponent, printed without pow() where a product or sqrt will do.

`pow(x, 3)` and `pow(x, -0.5)` cost several times `x*x*x` and `1.0/sqrt(x)`; and Python's
`x**2` raises OverflowError where `x*x` gives inf.  Both printers share this decomposition.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.printing.precedence import PRECEDENCE

from nfgen.printing.arithmetic import ArithmeticPrinting, ordered_terms
from nfgen.printing.intervals import interval_tests


def split_exponent(exp: sp.Expr) -> tuple[int, bool, bool] | None:
    """For an integer or half-integer exponent e: (whole power |e| rounded down, has sqrt, negative).

    None for any other exponent (print with pow)."""
    if not exp.is_Rational:
        if exp.is_Float and float(exp) * 2 == int(float(exp) * 2):
            exp = sp.Rational(int(float(exp) * 2), 2)
        else:
            return None
    if exp.q not in (1, 2):
        return None
    negative = exp < 0
    twice = abs(int(exp * 2))
    return twice // 2, twice % 2 == 1, negative


def product_text(factor: str, raw: str, power: int, has_sqrt: bool, sqrt_fn: str, negative: bool) -> str:
    """base^power * sqrt(base) (or its reciprocal) as a product of factors.

    ``factor`` is the base parenthesized for a product, ``raw`` the base alone (inside sqrt).
    A product of two or more factors is always parenthesized: it replaces a Pow, which binds
    tighter than `*` and `/`, so `y/x**2` must print `y/(x*x)`, never `y/x*x`.
    """
    factors = [factor] * power
    if has_sqrt:
        factors.append(f"{sqrt_fn}({raw})")
    if not factors:
        return "1.0"
    text = "*".join(factors)
    if len(factors) > 1:
        text = f"({text})"
    return f"(1.0/{text})" if negative else text


def printed_as_product(expr: sp.Expr) -> bool:
    """True iff the printers write this power as a product of two or more factors of its base
    (x*x, x*x*x, x*sqrt(x)): the kernel then names a compound base once instead of repeating it."""
    if not expr.is_Pow or expr.base.is_Atom:
        return False
    split = split_exponent(expr.exp)
    return split is not None and split[0] + split[1] >= 2


@lru_cache(maxsize=1 << 16)
def _ordered_terms(expr: sp.Expr, order: str) -> tuple:
    return tuple(ordered_terms(expr, order))


class PowerPrinting(ArithmeticPrinting):
    """Mixin of the printers: a power with an integer or half-integer exponent as a product of its
    base and sqrt (`product_text`), any other as ``POW``(base, exponent); integers print as
    doubles and floats by repr (which reads back exactly).  ``SQRT`` and ``POW`` name the
    target's functions, ``TEST`` and ``AND`` how a guard's conditions print (`guard_text`)."""

    SQRT = "sqrt"
    POW = "pow"
    #: A kernel's guard, every condition expr > 0: each test, and the conjunction that joins them;
    #: a guard's bounds on one symbol (`intervals`) print as comparisons with it: ABOVE and BELOW
    #: one side, BETWEEN both; both where they are -b and b as BELOW of |x|.
    TEST = "{} > 0.0"
    AND = " && "
    ABOVE, BELOW = "{x} > {v}", "{x} < {v}"
    BETWEEN = "{x} > {a} && {x} < {b}"

    def guard_text(self, conditions) -> str:
        return self.AND.join(self.TEST.format(self.doprint(c)) if isinstance(c, sp.Expr) else self._bounds_text(*c)
                             for c in interval_tests(conditions))

    def _bounds_text(self, x, a, b) -> str:
        """a < x < b (a or b None: one side) as comparisons with x itself, exact (`intervals`)."""
        number = lambda v: self.doprint(sp.Float(v))
        if a is None or b is None:
            return (self.ABOVE.format(x=self.doprint(x), v=number(a)) if b is None
                    else self.BELOW.format(x=self.doprint(x), v=number(b)))
        if a == -b:
            return self.BELOW.format(x=self.doprint(sp.Abs(x)), v=number(b))
        return self.BETWEEN.format(x=self.doprint(x), a=number(a), b=number(b))

    def doprint(self, expr, assign_to=None):
        """The text of ``expr``, remembered: the kernels of a spec print the same layers (a
        chain's frames, the collars) again and again, and a printer's text of an expression never
        changes.

        An expression is printed by ``_print`` itself: SymPy's ``doprint`` around it (which also
        rewrites unevaluated expressions, formats lines and declares number constants, none of
        which a kernel's step has) took more than half of the C printer's time.  What it would
        have flagged is refused instead: a function the target cannot print, or a constant it
        would declare."""
        if assign_to is not None:
            return super().doprint(expr, assign_to)
        cache = self.__dict__.setdefault("_printed", {})
        if expr not in cache:
            self._not_supported, self._number_symbols = set(), set()
            text = self._print(sp.sympify(expr))
            if self._not_supported or self._number_symbols or "\n" in text:
                raise ValueError(f"{type(self).__name__} cannot print {expr} as one expression "
                                 f"(unsupported: {sorted(map(str, self._not_supported))}, "
                                 f"constants: {sorted(map(str, self._number_symbols))})")
            cache[expr] = text
        return cache[expr]

    def _as_ordered_terms(self, expr, order=None):
        """The terms of a sum in print order, remembered across printers and kernels (sorting them
        is most of printing; every target prints the same sums)."""
        order = order or self.order
        if order in ("old", "none"):
            return super()._as_ordered_terms(expr, order)
        return list(_ordered_terms(expr, order))

    def _print_Pow(self, expr, rational=False):
        split = split_exponent(expr.exp)
        if split is None:
            return f"{self.POW}({self._print(expr.base)}, {self._print(sp.Float(float(expr.exp)))})"
        power, has_sqrt, negative = split
        factor = self.parenthesize(expr.base, PRECEDENCE["Mul"])
        return product_text(factor, self._print(expr.base), power, has_sqrt, self.SQRT, negative)

    def _print_Float(self, flt):
        return repr(float(flt))

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return self._print_Float(sp.Float(float(expr)))
