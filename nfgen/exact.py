"""Numbers that reach a generated file, computed so that every machine gets the same bits.

The four IEEE operations on doubles and the square root are correctly rounded, so they give the
same bits on every CPU; nothing else is guaranteed to.  libm's sin, cos, tan and atan choose a
code path by the CPU's features (glibc's FMA variants), numpy's element-wise loops by its vector
unit, and whatever goes through BLAS/LAPACK (matrix products, norms, inverses, eigenvalues) by
the kernel OpenBLAS picks at run time and by its thread count.  Each of those moved printed
digits of the committed output between two machines.

So every number that a generated file or the manifest prints is computed here, once:

- exactly, in rationals (`fractions.Fraction`), where the operation is rational: products and
  inverses of matrices, dot and cross products, definiteness (the pivots of an exact Cholesky);
- otherwise with mpmath at `DIGITS` significant digits (transcendental functions, square roots
  of sums, eigenvalues of symmetric matrices),

and rounded once to the nearest double at the end (Python's int / int and mpmath's float()
round to nearest).  Inputs are doubles, which are rationals exactly, so a result depends only on
the spec's numbers.  docs/spec.md ("Reproducible output") states the guarantee.
"""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import combinations

import mpmath

#: The working precision of the mpmath computations, in significant decimal digits: far more
#: than a double's 17, so that rounding the result once is rounding the true value (a tie closer
#: than 1e-50 to a rounding boundary is the only way two runs could differ).
DIGITS = 50

Matrix = tuple[tuple[float, ...], ...]


def _mp(x) -> mpmath.mpf:
    """A double, Fraction or int as an mpf, exactly where it is a double or an int."""
    if isinstance(x, Fraction):
        return mpmath.mpf(x.numerator) / x.denominator
    return mpmath.mpf(x)


def rational(x) -> Fraction:
    """A double (or int, or Fraction) as the rational it is exactly."""
    return x if isinstance(x, Fraction) else Fraction(x)


# -- scalar functions, correctly rounded ----------------------------------------------------


def _rounded(fn, *args) -> float:
    with mpmath.workdps(DIGITS):
        return float(fn(*(_mp(a) for a in args)))


def cos(x) -> float:
    return _rounded(mpmath.cos, x)


def sin(x) -> float:
    return _rounded(mpmath.sin, x)


def tan(x) -> float:
    return _rounded(mpmath.tan, x)


def atan(x) -> float:
    return _rounded(mpmath.atan, x)


def sqrt(x) -> float:
    """The square root of a double or an exact rational, rounded once (math.sqrt of a rational
    already rounded to a double would round twice)."""
    return _rounded(mpmath.sqrt, x)


# -- vectors and matrices, exact --------------------------------------------------------------


def dot(a, b) -> Fraction:
    return sum((rational(x) * rational(y) for x, y in zip(a, b)), Fraction(0))


def cross(a, b) -> tuple[Fraction, Fraction, Fraction]:
    a, b = [rational(v) for v in a], [rational(v) for v in b]
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(v) -> float:
    """The Euclidean length of ``v``, rounded once."""
    return sqrt(dot(v, v))


def unit(v) -> tuple[float, ...]:
    """``v`` / |v|, each entry rounded once (``v`` must not be zero)."""
    with mpmath.workdps(DIGITS):
        length = mpmath.sqrt(_mp(dot(v, v)))
        return tuple(float(_mp(x) / length) for x in v)


def matmul(*factors):
    """The exact product of matrices of doubles or rationals (lists of rows), as Fractions."""
    out = [[rational(x) for x in row] for row in factors[0]]
    for factor in factors[1:]:
        B = [[rational(x) for x in row] for row in factor]
        if len(out[0]) != len(B):
            raise ValueError(f"matmul: {len(out)}x{len(out[0])} times {len(B)}x{len(B[0])}")
        out = [[sum((row[k] * B[k][j] for k in range(len(B))), Fraction(0)) for j in range(len(B[0]))]
               for row in out]
    return out


def inverse(rows) -> list[list[Fraction]]:
    """The exact inverse of a square matrix of doubles or rationals (Gauss-Jordan in rationals);
    ValueError where it is singular.  The inverse of a symmetric matrix is so exactly symmetric."""
    n = len(rows)
    a = [[rational(x) for x in row] + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(rows)]
    for col in range(n):
        pivot = next((r for r in range(col, n) if a[r][col] != 0), None)
        if pivot is None:
            raise ValueError("the matrix is singular")
        a[col], a[pivot] = a[pivot], a[col]
        p = a[col][col]
        a[col] = [x / p for x in a[col]]
        for r in range(n):
            if r != col and a[r][col] != 0:
                f = a[r][col]
                a[r] = [x - f * y for x, y in zip(a[r], a[col])]
    return [row[n:] for row in a]


def is_positive_definite(rows, semi: bool = False) -> bool:
    """Whether a symmetric matrix is positive definite (or, with ``semi``, semi-definite), decided
    exactly: by the signs of the pivots of its LDL^T factorisation in rationals (Sylvester), not by
    a floating-point eigenvalue whose sign near 0 depends on the LAPACK build."""
    if semi:
        # semi-definite: every principal minor >= 0 (the leading ones are not enough)
        n = len(rows)
        return all(_determinant([[rows[i][j] for j in idx] for i in idx]) >= 0
                   for k in range(1, n + 1) for idx in combinations(range(n), k))
    a = [[rational(x) for x in row] for row in rows]
    n = len(a)
    for k in range(n):
        if a[k][k] <= 0:
            return False
        for i in range(k + 1, n):
            f = a[i][k] / a[k][k]
            a[i] = [x - f * y for x, y in zip(a[i], a[k])]
    return True


def _determinant(rows) -> Fraction:
    a = [[rational(x) for x in row] for row in rows]
    n, det = len(a), Fraction(1)
    for col in range(n):
        pivot = next((r for r in range(col, n) if a[r][col] != 0), None)
        if pivot is None:
            return Fraction(0)
        if pivot != col:
            a[col], a[pivot] = a[pivot], a[col]
            det = -det
        det *= a[col][col]
        for r in range(col + 1, n):
            f = a[r][col] / a[col][col]
            a[r] = [x - f * y for x, y in zip(a[r], a[col])]
    return det


def eigenvalues_symmetric(rows) -> tuple[float, ...]:
    """The eigenvalues of a symmetric matrix, ascending, each rounded once from a `DIGITS`-digit
    Jacobi iteration (mpmath.eigsy): the manifest's spectrum of Hess phi(q*) and the principal
    moments of an inertia tensor."""
    with mpmath.workdps(DIGITS):
        M = mpmath.matrix([[_mp(x) for x in row] for row in rows])
        values = mpmath.eigsy(M, eigvals_only=True)
        return tuple(sorted(float(v) for v in values))


def quarter_turns(x: float) -> int | None:
    """k where the double x is k pi/2 to double precision (as a DH table writes alpha =
    1.5707963267948966), else None: such an angle has exact cos and sin 0 and +-1 everywhere in
    nfgen (the chain's transforms, a URDF's inertials, a camera's or a target's rpy)."""
    quarter = round(float(x) / (math.pi / 2))
    return quarter if abs(float(x) - quarter * math.pi / 2) <= 4e-16 * max(1, abs(quarter)) else None


def cos_sin(x: float):
    """(cos x, sin x): integers for a quarter turn (`quarter_turns`), else mpf at DIGITS."""
    quarter = quarter_turns(x)
    if quarter is not None:
        return ((1, 0), (0, 1), (-1, 0), (0, -1))[quarter % 4]
    with mpmath.workdps(DIGITS):
        return mpmath.cos(_mp(x)), mpmath.sin(_mp(x))


def rotation_rpy(rpy) -> list[list]:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of fixed-axis roll, pitch, yaw (URDF's convention), at
    DIGITS (entries int or mpf; round each once)."""
    (cr, sr), (cp, sp_), (cy, sy) = (cos_sin(a) for a in rpy)
    with mpmath.workdps(DIGITS):
        rx = mpmath.matrix([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        ry = mpmath.matrix([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
        rz = mpmath.matrix([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        R = rz * ry * rx
        return [[R[i, j] for j in range(3)] for i in range(3)]


def rigid_inverse(H) -> Matrix:
    """The inverse [R^T | -R^T t] of a rigid transform [R | t] (4x4), exactly, rounded once."""
    Rt = [[H[j][i] for j in range(3)] for i in range(3)]
    p = [-dot(Rt[i], [H[k][3] for k in range(3)]) for i in range(3)]
    return tuple(tuple(float(v) for v in Rt[i]) + (float(p[i]),) for i in range(3)) + ((0.0, 0.0, 0.0, 1.0),)


def to_floats(rows) -> Matrix:
    """A matrix of rationals (or mpf) rounded entry by entry to the nearest double."""
    return tuple(tuple(float(x) for x in row) for row in rows)


__all__ = ["DIGITS", "atan", "cos", "cross", "dot", "eigenvalues_symmetric", "inverse", "is_positive_definite",
           "matmul", "norm", "quarter_turns", "rational", "rigid_inverse", "rotation_rpy", "sin", "sqrt", "tan", "to_floats", "unit"]
