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

from nfgen.derivation.ir import Arg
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
    extra_ops: int = 0      # its own operations beyond those of what it calls
    returns_bool: bool = False   # a truth value (C: 1/0, no outputs), like the kernel in_domain


def pose_from_points_ops(n: int, s: PoseSettings) -> int:
    """A bound on the floating-point operations (+ - * / sqrt, sin, cos; comparisons not counted)
    of one call of the runtime's pose_from_points for n points, read off its loops: the image
    checks, the homography (8 x 8 normal equations and Cholesky), IPPE, and for each of the two
    plane poses its translation and every trial of the budget (a Jacobian, normal equations and
    up to two Cholesky solves, the trial pose and its error, the secant update)."""
    normalised = 10
    cholesky = lambda m: m ** 3 // 3 + 2 * m * m + 2 * m   # noqa: E731
    error = n * (6 * 2 + 4 + 2 * (6 + 3))
    jacobian = n * 2 * 12
    normal = 2 * n * 2 * 27
    secant = 2 * n * 6 * 4 + 36 * 2 + 12 + 36 * 8
    trial = jacobian + normal + 36 + 2 * cholesky(6) + 12 + 30 + 45 + error + secant + 30
    checks = 2 * n + 4 + n * 9 + 16
    homography = 3 * n * normalised + 6 * n + 4 + n * (normalised + 4 + 2 * (3 + 8 * 8 * 2 + 16)) + cholesky(8) + 30
    ippe = 60 + 2 * 45 + 20
    translation = n * (normalised + 20) + cholesky(3) + 12
    check = n * (10 + 15 + 8)
    return checks + homography + ippe + 2 * (translation + error + jacobian + s.gauss_newton * trial) + check
