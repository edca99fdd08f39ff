"""Where two revolute joints' axes line up: the wrist singularity of a spherical wrist (Section
5.3), where D(f o h) loses rank.  Numeric, for a decision about the spec (refusing limits that
let it happen), never for a printed number."""

from __future__ import annotations

import math

import numpy as np

from nfgen.geometry.elementary_numbers import numeric_elementary


def aligned_angles(transforms, j: int, l: int, k: int | None) -> list[float]:
    """The angles theta of the one joint transform k between the revolute joint transforms j < l
    at which the axes of j and l become one line (then their twists coincide and D(f o h) loses
    rank wherever the rest of the chain is: the wrist singularity of a spherical wrist).  In the
    frame after j, j's axis is the line through 0 along its axis; l's axis is carried there by the
    transforms between, with theta in k's.  Found by a scan of the circle and refined by bisection
    on the distance between the lines; an angle is returned where it falls below 1e-12.  [nan]
    means the axes are one line whatever theta is (or, with k None, for two neighbouring joints)."""
    axis = {"x": 0, "y": 1, "z": 2}
    e_j = np.eye(3)[axis[transforms[j].kind[-1]]]
    e_l = np.eye(3)[axis[transforms[l].kind[-1]]]

    def gap(theta):
        """The distance at theta (a number, or an array of them: the scan takes the grid at once)."""
        H = np.eye(4)
        for i in range(j + 1, l):
            t = transforms[i]
            x = t.value.sign * np.asarray(theta) + t.value.constant if i == k else t.value.constant
            H = H @ numeric_elementary(t.kind, x)
        d, p = H[..., :3, :3] @ e_l, H[..., :3, 3]
        out = np.linalg.norm(np.cross(e_j, d), axis=-1) + np.linalg.norm(np.cross(e_j, p), axis=-1)
        return out if out.ndim else float(out)

    if k is None:
        return [math.nan] if gap(0.0) < 1e-12 else []
    grid = np.linspace(-math.pi, math.pi, 720, endpoint=False)
    values = gap(grid)
    if values.max() < 1e-12:
        return [math.nan]                        # one line whatever theta: the joints share an axis
    step = grid[1] - grid[0]
    out = []
    for i in range(len(grid)):                    # the circle: the neighbours wrap round
        if values[i] <= values[i - 1] and values[i] <= values[(i + 1) % len(grid)]:
            a, b = grid[i] - step, grid[i] + step
            for _ in range(80):                   # golden-section search for the minimum
                c1, c2 = b - 0.618 * (b - a), a + 0.618 * (b - a)
                g1, g2 = gap(np.array([c1, c2]))  # both in one evaluation
                if g1 < g2:
                    b = c2
                else:
                    a = c1
            theta = 0.5 * (a + b)
            if gap(theta) < 1e-12 and all(abs(math.remainder(theta - o, 2 * math.pi)) > 1e-6 for o in out):
                out.append(theta)
    return out


def snap_angle(x: float) -> float:
    """x, with rounding left by the scan of `aligned_angles` removed near 0 and pi."""
    for v in (0.0, math.pi, -math.pi):
        if abs(x - v) < 1e-9:
            return v
    return x
