"""Stage 2 of the pipeline: the camera map c: Q -> Y and the visible set V (Section 2, 4).

`build_geometry(spec)` returns a `Geometry`: symbolic configuration variables, the camera map
c(q) as a column of SymPy expressions, and the conditions that define V (each `expr > 0`).
"""

from nfgen.geometry.camera_map import Condition, Geometry, build_geometry

__all__ = ["Condition", "Geometry", "build_geometry"]
