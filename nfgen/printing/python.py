"""Python expression printer: floats and the math module (scalars are faster than numpy's)."""

from __future__ import annotations

from sympy.printing.pycode import PythonCodePrinter

from nfgen.printing.powers import PowerPrinting


class PythonPrinter(PowerPrinting, PythonCodePrinter):
    # math.pow, not **: a negative base raises (caught -> NaN) instead of giving a complex
    SQRT, POW = "math.sqrt", "math.pow"
    AND = " and "
    BETWEEN = "{a} < {x} < {b}"         # one comparison chain: x is read once

    def __init__(self):
        super().__init__({"strict": True, "fully_qualified_modules": True})
