"""Gains as the paper tunes them (issue 35, Section 5.2): K_d chosen so that the closed loop
(11)+(13), linearised at (q*, 0),

    M(q*) e'' + (K_d + B) e' + Kp Hess phi(q*) e = 0,

is critically damped (or at a stated damping ratio zeta) in every mode, exactly:

    K_d = 2 zeta M^(1/2) (M^(-1/2) Kp H M^(-1/2))^(1/2) M^(1/2) - B,

with B the joints' viscous friction (already damping).  In the coordinates e = M^(-1/2) V x, V the
eigenvectors of S = M^(-1/2) Kp H M^(-1/2), each mode is x_i'' + 2 zeta w_i x_i' + w_i^2 x_i = 0 with
w_i^2 the eigenvalues of S: at zeta = 1 a double root -w_i, the fastest decay without overshoot.
M(q*) and Hess phi(q*) (`model_space.goal_hessian`) are computed at `exact.DIGITS` digits and the
matrix functions by mpmath's symmetric eigendecomposition, so K_d is the same on every machine:
symmetric, positive definite, each entry rounded once.  (A diagonal K_d, 2 zeta sqrt(Kp H_ii M_ii),
damps each joint as if alone; it is critical only where M and H are diagonal together.)
"""

from __future__ import annotations

import mpmath

from nfgen import exact
from nfgen.symbolic import evaluate


class CriticalDampingError(ValueError):
    """The goal does not allow the rule (Hess phi(q*) not positive definite, friction beyond it)."""


def critical_damping(M, H, Kp: float, zeta: float, viscous=()) -> tuple[tuple[float, ...], ...]:
    """K_d of the rule above from M(q*) and Hess phi(q*) (rows of numbers, any precision)."""
    n = len(M)
    with mpmath.workdps(exact.DIGITS):
        Mm = mpmath.matrix([[mpmath.mpf(M[i][j] + M[j][i]) / 2 for j in range(n)] for i in range(n)])
        Hm = mpmath.matrix([[mpmath.mpf(H[i][j] + H[j][i]) / 2 for j in range(n)] for i in range(n)])
        w, V = mpmath.eigsy(Mm)
        if min(w) <= 0:
            raise CriticalDampingError(f"M(q*) is not positive definite (smallest eigenvalue {float(min(w)):.3g})")
        root = V * mpmath.diag([mpmath.sqrt(v) for v in w]) * V.T
        inv_root = V * mpmath.diag([1 / mpmath.sqrt(v) for v in w]) * V.T
        S = inv_root * (mpmath.mpf(Kp) * Hm) * inv_root
        S = (S + S.T) / 2
        s, U = mpmath.eigsy(S)
        if min(s) <= 0:
            raise CriticalDampingError(f"Kp Hess phi(q*) is not positive definite in the metric of M(q*) (smallest "
                                       f"eigenvalue {float(min(s)):.3g}): the goal is no strict minimum")
        sqrt_S = U * mpmath.diag([mpmath.sqrt(v) for v in s]) * U.T
        K = 2 * mpmath.mpf(zeta) * root * sqrt_S * root
        for i, b in enumerate(viscous):
            K[i, i] -= mpmath.mpf(b)
        K = (K + K.T) / 2
        rows = [[K[i, j] for j in range(n)] for i in range(n)]
        if min(mpmath.eigsy(K)[0]) <= 0:
            raise CriticalDampingError("the joints' viscous friction alone damps the loop beyond the stated ratio: "
                                       "K_d = (the rule) - B is not positive definite")
    return tuple(tuple(float(v) for v in row) for row in exact.to_floats(rows))


def goal_mass_matrix(plant, geometry, q_goal) -> list[list]:
    """M(q*) of the plant's symbolic mass matrix, at `exact.DIGITS` digits."""
    layers = tuple(b for layer in tuple(plant.layers) + tuple(plant.mass_layers) for b in layer)
    n = plant.mass_matrix.rows
    values = evaluate(list(plant.mass_matrix), layers, dict(zip(geometry.q, q_goal)), digits=exact.DIGITS)
    return [[values[i * n + j] for j in range(n)] for i in range(n)]
