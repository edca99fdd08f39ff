"""Stage 4 of the pipeline: symbolic expressions for every generated function, lowered by CSE
into `Kernel`s (straight-line code with domain guards) that the printers turn into text."""

from nfgen.derivation.functions import derive
from nfgen.derivation.ir import Arg, Guard, Kernel, Let, Store

__all__ = ["Arg", "Guard", "Kernel", "Let", "Store", "derive"]
