"""nfgen: symbolic code generation for visual servoing via navigation functions.

The pipeline follows Cowan, Weingarten and Koditschek, *Visual Servoing via Navigation
Functions*: spec -> geometry (camera map c) -> model space (g, navigation function) ->
derivation -> render context -> templates -> files.
"""

__version__ = "0.1.0"

import os as _os

# SymPy keeps each cached constructor's last 1000 results by default; a six-joint chain's
# derivation builds the same products and sums again in every kernel, far more than 1000 apart,
# and with an unbounded cache the four committed specs generate a fifth to a quarter faster (peak
# memory of one process generating all four: 124 MB, against 101 MB with the default).  It must
# be set before SymPy is first imported; a caller's own setting wins.
_os.environ.setdefault("SYMPY_CACHE_SIZE", "none")
