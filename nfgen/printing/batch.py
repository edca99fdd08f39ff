"""numpy expression printer for the python-batch target: every symbol is a column of N values,
so functions are numpy's ufuncs (elementwise, NaN where undefined instead of raising)."""

from __future__ import annotations

import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import PRECEDENCE

from nfgen.printing.powers import product_text, split_exponent


class BatchPrinter(NumPyPrinter):
    def __init__(self):
        super().__init__({"strict": True, "fully_qualified_modules": True})

    def _print_Pow(self, expr, rational=False):
        split = split_exponent(expr.exp)
        if split is None:
            return f"numpy.power({self._print(expr.base)}, {self._print(sp.Float(float(expr.exp)))})"
        power, has_sqrt, negative = split
        factor = self.parenthesize(expr.base, PRECEDENCE["Mul"])
        return product_text(factor, self._print(expr.base), power, has_sqrt, "numpy.sqrt", negative)

    def _nested(self, fn: str, args) -> str:
        text = self._print(args[-1])
        for a in reversed(args[:-1]):
            text = f"{fn}({self._print(a)}, {text})"
        return text

    def _print_Min(self, expr):
        return self._nested("numpy.minimum", expr.args)

    def _print_Max(self, expr):
        return self._nested("numpy.maximum", expr.args)

    def _print_Abs(self, expr):
        return f"numpy.abs({self._print(expr.args[0])})"

    def _print_Float(self, flt):
        return repr(float(flt))

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return repr(float(expr))
