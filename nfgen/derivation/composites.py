"""Composite functions: generated functions that are not one straight-line kernel but call
kernels, other composites and hand-written runtime routines (`nfgen.runtime`).

Example 3's functions of the image go through the numeric inverse camera map c^-1 (Section
4.3.2): ``pose_from_image`` (the runtime's pose_from_points), ``image_to_model`` = f o c^-1,
``control_from_image`` and the position command ``position_step`` (Section 5.3).  Each is a
typed entry: name, inputs and outputs (shapes), what it calls.  The header, the manifest and
both targets read this one list; a template reaches a kernel only through the entry's
``calls``, so a renamed kernel fails at generation (`Derivation` checks every name).
"""

from __future__ import annotations

from dataclasses import dataclass

from nfgen.derivation.kernel import Arg
from nfgen.runtime.settings import PoseSettings


@dataclass(frozen=True)
class Composite:
    """A generated function built from others.  ``kernels``, ``composites`` and ``runtime`` name
    what its body calls (kernels of the derivation, composites before it, runtime routines)."""

    name: str
    doc: str
    inputs: tuple[Arg, ...]
    outputs: tuple[Arg, ...]
    kernels: tuple[str, ...] = ()
    composites: tuple[str, ...] = ()
    runtime: tuple[str, ...] = ()
    public: bool = True


def pose_from_points_ops(n: int, s: PoseSettings) -> int:
    """A bound on the floating-point operations (+ - * / sqrt, sin, cos; comparisons not counted)
    of one call of the runtime's pose_from_points for n points, read off its loops with every
    iteration limit reached (Jacobi sweeps, LM trials, polish steps): a worst case, several
    times what a call typically costs (the 9x9 Jacobi converges in about 8 of its sweeps)."""
    def jacobi(m):
        per_sweep = 3 * m * m + (m * (m - 1) // 2) * (16 + 3 * 6 * m)
        return s.jacobi_sweeps * per_sweep
    reprojection = n * (6 * 2 + 3 + 2 * (6 + 3 + 5 + 6 + 6 * (2 + 12)))
    trial = 36 + 6 * 6 * 6 // 3 + 2 * 21 + 2 * 6 + 30 + 45 + 3
    image = 2 * n + 2 + 8 * n + 10 * n + 8 + n * (6 + 4 * 81)
    closed_form = 27 * 2 + 15 + 27 * 2 + 12 + 8 + 6 + 9 + 6 + jacobi(4) + 40
    check = n * (10 + 15 + 8)
    return image + jacobi(9) + closed_form + (1 + s.iterations + s.polish) * (trial + reprojection) + check
