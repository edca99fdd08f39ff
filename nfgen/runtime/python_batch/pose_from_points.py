# requires: homography ippe plane_translation solve_spd exp_so3 reprojection gauss_newton_pose
"""c^-1 of Section 4.3.2 on a stack of images (N x n x 2), every row with its own checks and trials (the C
runtime's pose_from_points, row by row).

Pasted verbatim into generated python-batch modules after the line below that says so
(nfgen.runtime); above it, the names a generated module defines, so that this file imports and lints
on its own."""

import numpy as np

from nfgen.runtime.python.standalone import _A, _ABANDON, _A_INV, _BODY_CENTRE, _COINCIDENT, _COLLINEAR, _REPROJECTION  # noqa: F401
from nfgen.runtime.python_batch.gauss_newton_pose import _stacked_gauss_newton_pose
from nfgen.runtime.python_batch.homography import _stacked_homography
from nfgen.runtime.python_batch.ippe import _stacked_ippe
from nfgen.runtime.python_batch.plane_translation import _stacked_plane_translation
from nfgen.runtime.python_batch.reprojection import _stacked_reprojection

# -- pasted into generated modules from here --
_E3 = np.array([0.0, 0.0, 1.0])
#: [-[R b]x | I] (3 x 6), the derivative of the point R b + T in (w, dT), = (R b) @ _MINUS_HAT_I +
#: _ZERO_I, flattened (_HAT: [w]x = (w @ _HAT).reshape(3, 3)).
_HAT = np.array([np.cross(e, np.eye(3)).T.ravel() for e in np.eye(3)])
_MINUS_HAT_I = np.zeros((3, 3, 6))
_MINUS_HAT_I[:, :, :3] = -_HAT.reshape(3, 3, 3)
_MINUS_HAT_I = _MINUS_HAT_I.reshape(3, 18)
_ZERO_I = np.hstack([np.zeros((3, 3)), np.eye(3)]).ravel()
_A2 = np.ascontiguousarray(_A[:2])


# The steps of the scalar pose_from_image (and of the C runtime's pose_from_points) on a stack of
# images P (N x n x 2), every row with its own checks, its own Gauss-Newton trials and exits.

def _stacked_pose_from_points(P):
    """The poses (N x 4 x 4) of the images P (N x n x 2), NaN rows where an image fixes no pose."""
    N, n = P.shape[:2]
    H = np.full((N, 4, 4), np.nan)
    c = P.mean(axis=1)
    d = P - c[:, None]
    dist = np.sqrt((d * d).sum(axis=2)).sum(axis=1) / n
    ok = dist > _COINCIDENT * (1.0 + np.abs(c[:, 0]) + np.abs(c[:, 1]))
    S = np.swapaxes(d, 1, 2) @ d
    suu, suv, svv = S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]
    gap = np.sqrt((suu - svv) ** 2 + 4.0 * suv * suv)
    ok &= 0.5 * (suu + svv - gap) > _COLLINEAR * 0.5 * (suu + svv + gap)
    m = (P @ _A_INV[:2, :2].T + _A_INV[:2, 2]) / (P @ _A_INV[2, :2] + _A_INV[2, 2])[:, :, None]
    rows = np.flatnonzero(ok)
    h, solved = _stacked_homography(m[rows])
    rows, h = rows[solved], h[solved]
    R, solved = _stacked_ippe(h)
    rows, R = rows[solved], R[solved]                           # R: the two plane poses, k x 2 x 3 x 3
    k = len(rows)
    T = np.einsum("kij,kpj->kpi", _stacked_plane_translation(m[rows]), R[:, :, :, :2].reshape(k, 2, 6))
    T -= R[:, :, :, :2] @ _BODY_CENTRE
    pair = np.repeat(rows, 2)
    start, _ = _stacked_reprojection(P[pair], R.reshape(-1, 3, 3), T.reshape(-1, 3))
    start = start.reshape(k, 2)
    # the pose with the smaller starting error first (NaN: a point behind the camera)
    first = ~(start[:, 0] <= start[:, 1]) & (start[:, 1] >= 0.0)
    order = np.stack([first, ~first], axis=1).astype(int)
    at = np.arange(k)[:, None]
    R, T, start = R[at, order], T[at, order], start[at, order]
    cost = np.full((k, 2), np.nan)
    for i in (0, 1):
        # the second is held against the first, refined (where the first was: else against nothing)
        other = (cost[:, 0] >= 0.0) if i else np.zeros(k, dtype=bool)
        abandon = np.where(other, _ABANDON * cost[:, 0], np.inf)
        live = np.flatnonzero(start[:, i] >= 0.0)
        cost[live, i], R[live, i], T[live, i] = _stacked_gauss_newton_pose(
            P[rows[live]], R[live, i], T[live, i], start[live, i], abandon[live], other[live], R[live, 0], T[live, 0])
    second = (cost[:, 1] >= 0.0) & ~(cost[:, 0] <= cost[:, 1])
    choice = second.astype(int)
    cost, R, T = cost[np.arange(k), choice], R[np.arange(k), choice], T[np.arange(k), choice]
    keep = cost >= 0.0
    rows, R, T = rows[keep], R[keep], T[keep]
    # every point is in front (the reprojection is defined); refuse a pose that misses the image
    _, parts = _stacked_reprojection(P[rows], R, T)
    keep = np.abs(parts[3]).max(axis=1, initial=0.0) <= _REPROJECTION * dist[rows]
    H[rows[keep], :3, :3] = R[keep]
    H[rows[keep], :3, 3] = T[keep]
    H[rows[keep], 3] = [0.0, 0.0, 0.0, 1.0]
    return H
