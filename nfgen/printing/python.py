"""Python expression printer: floats and the math module (scalars are faster than numpy's)."""

from __future__ import annotations

import sympy as sp
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import PythonCodePrinter

from nfgen.printing.powers import product_text, split_exponent


class PythonPrinter(PythonCodePrinter):
    def __init__(self):
        super().__init__({"strict": True, "fully_qualified_modules": True})

    def _print_Pow(self, expr, rational=False):
        split = split_exponent(expr.exp)
        if split is None:
            # math.pow, not **: a negative base raises (caught -> NaN) instead of giving a complex
            return f"math.pow({self._print(expr.base)}, {self._print(sp.Float(float(expr.exp)))})"
        power, has_sqrt, negative = split
        factor = self.parenthesize(expr.base, PRECEDENCE["Mul"])
        return product_text(factor, self._print(expr.base), power, has_sqrt, "math.sqrt", negative)

    def _print_Float(self, flt):
        return repr(float(flt))

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return repr(float(expr))
