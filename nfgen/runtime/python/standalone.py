"""The module-level names a generated Python module defines for its runtime routines (the body
points, the intrinsics and the settings of c^-1, and what templates/python/pose_constants.py.jinja
derives from them), so that each file of nfgen/runtime/python imports and lints on its own.

`constants(body, A)` computes them for any body and camera, as the generated module does at
import (tests/test_runtime.py holds the two equal); the module's own values are those of a
square of side 0.1 seen by an 800 px camera, a stand-in only.
"""

from __future__ import annotations

import math

import numpy as np

from nfgen.runtime.settings import POSE, PoseSettings


def constants(body, A, settings: PoseSettings = POSE) -> dict:
    """The names `pose_constants.py.jinja` and `pose_from_image.py.jinja` define for ``body`` (N x 2,
    centred at p_c) and the intrinsics ``A`` (3 x 3), with A^-1 and the settings of c^-1."""
    B = np.array(body, dtype=float)
    A = np.array(A, dtype=float)
    out = {"_BODY": B, "_A_INV": np.linalg.inv(A), "_A": A}
    out.update({f"_{k.upper()}": v for k, v in settings.as_dict().items()})
    centre = B.mean(axis=0)
    centred = B - centre
    scale = math.sqrt(2.0) * len(B) / float(np.sum(np.sqrt(np.sum(centred ** 2, axis=1))))
    rows = np.zeros((2 * len(B), 8))
    rows[0::2, 0:2] = rows[1::2, 3:5] = scale * centred
    rows[0::2, 2] = rows[1::2, 5] = 1.0
    out.update({"_BODY_CENTRE": centre, "_BODY_CENTRED": centred, "_BODY_SCALE": scale,
                "_DLT_BODY": np.repeat(scale * centred, 2, axis=0), "_DLT_ROWS": rows,
                "_BODY_ROWS": B.tolist(), "_A_ROWS": A[:2].tolist()})
    # the python-batch runtime's constants (python_batch/pose_from_points.py defines them so)
    hat = np.array([np.cross(e, np.eye(3)).T.ravel() for e in np.eye(3)])
    minus_hat_i = np.zeros((3, 3, 6))
    minus_hat_i[:, :, :3] = -hat.reshape(3, 3, 3)
    out.update({"_E3": np.array([0.0, 0.0, 1.0]), "_HAT": hat, "_MINUS_HAT_I": minus_hat_i.reshape(3, 18),
                "_ZERO_I": np.hstack([np.zeros((3, 3)), np.eye(3)]).ravel(), "_A2": np.ascontiguousarray(A[:2])})
    return out


#: The stand-in body and camera of this module's own names.
SQUARE = ((-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05))
CAMERA = ((800.0, 0.0, 320.0), (0.0, 800.0, 240.0), (0.0, 0.0, 1.0))

_names = constants(SQUARE, CAMERA)
_BODY, _A_INV, _A = _names["_BODY"], _names["_A_INV"], _names["_A"]
_COINCIDENT, _COLLINEAR, _SINGULAR = _names["_COINCIDENT"], _names["_COLLINEAR"], _names["_SINGULAR"]
_GAUSS_NEWTON, _CONVERGED, _ABANDON = _names["_GAUSS_NEWTON"], _names["_CONVERGED"], _names["_ABANDON"]
_SAME, _REPROJECTION, _SMALL_ANGLE = _names["_SAME"], _names["_REPROJECTION"], _names["_SMALL_ANGLE"]
_BODY_CENTRE, _BODY_CENTRED, _BODY_SCALE = _names["_BODY_CENTRE"], _names["_BODY_CENTRED"], _names["_BODY_SCALE"]
_DLT_BODY, _DLT_ROWS = _names["_DLT_BODY"], _names["_DLT_ROWS"]
_BODY_ROWS, _A_ROWS = _names["_BODY_ROWS"], _names["_A_ROWS"]
_E3, _HAT, _MINUS_HAT_I, _ZERO_I, _A2 = (_names[k] for k in ("_E3", "_HAT", "_MINUS_HAT_I", "_ZERO_I", "_A2"))
