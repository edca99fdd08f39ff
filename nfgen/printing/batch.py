"""numpy expression printer for the python-batch target: every symbol is a column of N values,
so functions are numpy's ufuncs (elementwise, NaN where undefined instead of raising)."""

from __future__ import annotations

from sympy.printing.numpy import NumPyPrinter

from nfgen.printing.powers import PowerPrinting


class BatchPrinter(PowerPrinting, NumPyPrinter):
    SQRT, POW = "numpy.sqrt", "numpy.power"
    TEST, AND = "({} > 0.0)", " & "          # elementwise, on columns
    ABOVE, BELOW = "({x} > {v})", "({x} < {v})"
    BETWEEN = "({x} > {a}) & ({x} < {b})"

    def __init__(self):
        super().__init__({"strict": True, "fully_qualified_modules": True})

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
