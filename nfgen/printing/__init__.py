"""Expression printers for the generated targets (SymPy printer subclasses, strict)."""

from nfgen.printing.c import CPrinter
from nfgen.printing.python import PythonPrinter

__all__ = ["CPrinter", "PythonPrinter"]
