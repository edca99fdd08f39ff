"""nfgen: symbolic code generation for visual servoing via navigation functions.

The pipeline follows Cowan, Weingarten and Koditschek, *Visual Servoing via Navigation
Functions*: spec -> geometry (camera map c) -> model space (g, navigation function) ->
derivation -> render context -> templates -> files.
"""

__version__ = "0.1.0"
