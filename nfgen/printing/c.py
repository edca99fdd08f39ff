"""C99 expression printer: math.h only, no pow() for integer and half-integer exponents."""

from __future__ import annotations

from sympy.printing.c import C99CodePrinter

from nfgen.printing.powers import PowerPrinting
from nfgen.runtime.settings import c_literal


class CPrinter(PowerPrinting, C99CodePrinter):
    """Prints the expressions of a kernel as C99; refuses (strict) anything it cannot print."""

    def __init__(self):
        super().__init__({"strict": True})

    def _print_Float(self, flt):
        return c_literal(float(flt))
