"""C99 expression printer: math.h only, no pow() for integer and half-integer exponents."""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

from nfgen.printing.powers import product_text, split_exponent


class CPrinter(C99CodePrinter):
    """Prints the expressions of a kernel as C99; refuses (strict) anything it cannot print."""

    def __init__(self):
        super().__init__({"strict": True})

    def _print_Pow(self, expr):
        split = split_exponent(expr.exp)
        if split is None:
            return f"pow({self._print(expr.base)}, {self._print(sp.Float(float(expr.exp)))})"
        power, has_sqrt, negative = split
        factor = self.parenthesize(expr.base, PRECEDENCE["Mul"])
        return product_text(factor, self._print(expr.base), power, has_sqrt, "sqrt", negative)

    def _print_Float(self, flt):
        text = repr(float(flt))
        if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
            text += ".0"
        return text

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return self._print_Float(sp.Float(float(expr)))
