# requires:
"""Cholesky solves of stacked symmetric positive definite systems (the C runtime's solve_spd).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np


# -- pasted into generated modules from here --
def _stacked_spd_solve(M, b, tolerance=0.0):
    """(x, solved): M x = b on every row by Cholesky (x NaN where M is not positive definite, or
    where a pivot is not above ``tolerance`` of its diagonal entry, as the C runtime's solve_spd
    decides).  All rows at once; row by row only if some M is not positive definite."""
    n = len(M)
    x, solved = np.full(b.shape, np.nan), np.ones(n, dtype=bool)
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        L = np.full(M.shape, np.nan)
        for i in range(n):
            try:
                L[i] = np.linalg.cholesky(M[i])
            except np.linalg.LinAlgError:
                solved[i] = False
    diagonal = np.diagonal(M, axis1=1, axis2=2)
    solved &= np.all(np.diagonal(L, axis1=1, axis2=2) ** 2 > tolerance * diagonal, axis=1)
    if np.any(solved):
        Ls = L[solved]
        x[solved] = np.linalg.solve(np.swapaxes(Ls, 1, 2), np.linalg.solve(Ls, b[solved][:, :, None]))[:, :, 0]
    return x, solved
