# requires: homography ippe plane_translation exp_so3 reprojection gauss_newton_pose solve_spd
"""c^-1 of Section 4.3.2 on n image points: the image checks, the homography, the two IPPE plane poses,
each refined by Gauss-Newton, the better of the two (the C runtime's pose_from_points).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import math

import numpy as np

from nfgen.runtime.python.standalone import _A_INV, _BODY_CENTRE, _COINCIDENT, _COLLINEAR, _REPROJECTION  # noqa: F401
from nfgen.runtime.python.gauss_newton_pose import _gauss_newton_pose
from nfgen.runtime.python.homography import _homography
from nfgen.runtime.python.ippe import _ippe
from nfgen.runtime.python.plane_translation import _plane_translation
from nfgen.runtime.python.reprojection import _reprojection

# -- pasted into generated modules from here --

def _pose_from_points(P):
    """The steps of pose_from_image on the n x 2 image points P; None when degenerate."""
    c = P.sum(axis=0) / len(P)                  # the mean, without np.mean's per-call cost
    d = P - c
    dist = float(np.sqrt((d * d).sum(axis=1)).sum()) / len(P)
    cx, cy = c.tolist()
    if not dist > _COINCIDENT * (1.0 + abs(cx) + abs(cy)):
        return None
    (suu, suv), (_, svv) = np.dot(d.T, d).tolist()
    gap = math.sqrt((suu - svv) ** 2 + 4.0 * suv * suv)
    if not 0.5 * (suu + svv - gap) > _COLLINEAR * 0.5 * (suu + svv + gap):
        return None
    m = (np.dot(P, _A_INV[:2, :2].T) + _A_INV[:2, 2]) / (np.dot(P, _A_INV[2, :2]) + _A_INV[2, 2])[:, None]
    h = _homography(m)
    if h is None:
        return None
    starts = []
    points = P.tolist()
    translation = _plane_translation(m)
    for R in _ippe(h):
        t = translation(R)
        if t is None:
            continue
        T = np.array(t) - np.dot(R[:, :2], _BODY_CENTRE)
        state = _reprojection(points, R, T)
        if state is not None:
            starts.append((state[0], len(starts), R, T, state))
    best = None
    for _, _, R, T, state in sorted(starts, key=lambda s: s[:2]):
        refined = _gauss_newton_pose(points, R, T, state, best)
        if refined is not None and (best is None or refined[0] < best[0]):
            best = refined
    if best is None:
        return None
    # every point is in front (the reprojection is defined); refuse a pose that misses the image
    _, R, T, r = best
    if not np.abs(r).max() <= _REPROJECTION * dist:
        return None
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = R, T
    return H
