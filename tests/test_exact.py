"""nfgen/exact.py, the arithmetic of every printed number, against independent references:
mpmath at a far higher precision for the rounded functions (the result must be the double
nearest the true value), numpy for the linear algebra (to rounding), and exact identities."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest

from nfgen import exact


def _nearest(value: mpmath.mpf) -> float:
    """The double nearest a 120-digit value, by bracketing it between adjacent doubles."""
    with mpmath.workdps(120):
        x = float(value)
        below, above = math.nextafter(x, -math.inf), math.nextafter(x, math.inf)
        return min((below, x, above), key=lambda d: abs(mpmath.mpf(d) - value))


@pytest.mark.parametrize("name", ["cos", "sin", "tan", "atan"])
def test_functions_round_the_true_value_once(name, rng):
    xs = list(rng.uniform(-1.5, 1.5, 300)) + [1.5707963267948966, 1.57079632679, 1.0, 0.5, 1e-300, -2.5e-8]
    for x in xs:
        with mpmath.workdps(120):
            truth = getattr(mpmath, name)(mpmath.mpf(x))
        assert getattr(exact, name)(x) == _nearest(truth), (name, x.hex() if isinstance(x, float) else x)


def test_sqrt_of_a_rational_rounds_once():
    for r in (Fraction(2), Fraction(1, 3), Fraction(10**20 + 1, 10**20), Fraction(3, 10) ** 2 + Fraction(1, 7)):
        with mpmath.workdps(120):
            truth = mpmath.sqrt(mpmath.mpf(r.numerator) / r.denominator)
        assert exact.sqrt(r) == _nearest(truth)


def test_matrix_product_and_inverse_are_exact(rng):
    A = rng.normal(size=(4, 4)).tolist()
    B = rng.normal(size=(4, 4)).tolist()
    P = exact.matmul(A, B)
    assert all(isinstance(v, Fraction) for row in P for v in row)
    assert np.allclose(exact.to_floats(P), np.array(A) @ np.array(B), rtol=1e-14, atol=1e-14)
    inv = exact.inverse(A)
    identity = exact.matmul(A, inv)
    assert identity == [[Fraction(int(i == j)) for j in range(4)] for i in range(4)]   # exactly
    with pytest.raises(ValueError):
        exact.inverse([[1.0, 2.0], [0.5, 1.0]])


def test_the_inverse_of_a_symmetric_matrix_is_printed_symmetric(rng):
    """numpy's LAPACK inverse of a symmetric metric is not symmetric in its last bits (issue 30)."""
    G = rng.normal(size=(6, 6))
    M = (G @ G.T + 6 * np.eye(6)).tolist()
    M = [[M[min(i, j)][max(i, j)] for j in range(6)] for i in range(6)]     # exactly symmetric input
    inv = exact.to_floats(exact.inverse(M))
    assert all(inv[i][j] == inv[j][i] for i in range(6) for j in range(6))
    assert np.allclose(inv, np.linalg.inv(M), rtol=1e-12)


def test_definiteness_is_decided_exactly():
    # positive definite but ill-conditioned (issue 32: refused before as "not positive definite")
    assert exact.is_positive_definite([[1e6, 0, 0], [0, 1e-6, 0], [0, 0, 1e6]])
    assert exact.is_positive_definite([[1.0, 1.0 - 2**-52], [1.0 - 2**-52, 1.0]])
    assert not exact.is_positive_definite([[1.0, 1.0], [1.0, 1.0]])            # singular
    assert not exact.is_positive_definite([[1.0, 2.0], [2.0, 1.0]])            # indefinite
    assert exact.is_positive_definite([[1.0, 1.0], [1.0, 1.0]], semi=True)
    assert exact.is_positive_definite([[0.0, 0.0], [0.0, 2.0]], semi=True)
    assert not exact.is_positive_definite([[0.0, 1e-300], [1e-300, 2.0]], semi=True)
    assert not exact.is_positive_definite([[2.0, 0.0], [0.0, -1e-300]], semi=True)


def test_symmetric_eigenvalues_agree_with_lapack_and_are_sorted(rng):
    G = rng.normal(size=(6, 6))
    M = (G @ G.T).tolist()
    M = [[M[min(i, j)][max(i, j)] for j in range(6)] for i in range(6)]
    ours = exact.eigenvalues_symmetric(M)
    assert list(ours) == sorted(ours)
    assert np.allclose(ours, np.linalg.eigvalsh(M), rtol=1e-12, atol=1e-12)
    assert exact.eigenvalues_symmetric([[2, 1], [1, 2]]) == (1.0, 3.0)


def test_unit_vectors_and_norms():
    assert exact.norm([3, 4]) == 5.0
    assert exact.unit([0, 3, 4]) == (0.0, 0.6, 0.8)
    assert exact.cross([1, 0, 0], [0, 1, 0]) == (0, 0, 1)
    assert exact.dot([0.1, 0.2], [0.3, 0.4]) == Fraction(0.1) * Fraction(0.3) + Fraction(0.2) * Fraction(0.4)
