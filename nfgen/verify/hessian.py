"""Hess phi by central differences of the generated gradient, for a batch of configurations."""

from __future__ import annotations

import numpy as np


def hessian(problem, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """(B, n, n): column k is (D phi(q + h e_k) - D phi(q - h e_k)) / 2h, symmetrised; NaN where a
    step leaves D."""
    q = np.atleast_2d(q)
    B, n = q.shape
    d = h * np.eye(n)
    plus = problem.batch.nf_gradient((q[None] + d[:, None]).reshape(-1, n)).reshape(n, B, n)
    minus = problem.batch.nf_gradient((q[None] - d[:, None]).reshape(-1, n)).reshape(n, B, n)
    H = np.moveaxis((plus - minus) / (2 * h), 0, -1)
    return 0.5 * (H + np.swapaxes(H, 1, 2))
