"""The `features` section: collinear points, a pointer, coplanar points (docs/spec.md, "`features`")."""

from __future__ import annotations

import numpy as np

from nfgen import exact
from nfgen.spec.model import CollinearPoints, CoplanarPoints, Pointer
from nfgen.spec.reader import Reader
from nfgen.spec.source import Located
from nfgen.spec.validate.tags import read_tag

#: Feature points at most (the DLT of c^-1 holds a 2N x 9 system).
MAX_POINTS = 32


def read_features(r: Reader, node: Located, want: list[str]):
    kind = r.kind(node, "features", list(want) + (["tag"] if "coplanar_points" in want else []))
    if kind == "tag":                   # a marker: its four corners, as coplanar points
        return read_tag(r, node, lambda m: _frame_and_pose(r, m))
    if kind == "collinear_points":
        m = r.mapping(node, "features", ["kind", "l"])
        if isinstance(m["l"].value, list) and len(m["l"].value) != 3:
            r.fail(m["l"].mark, "features.l",
                   f"Example 1 takes exactly three collinear points, got {len(m['l'].value)}: three points fix the "
                   "1-D projective camera map of SE(2) (Section 4.1.2), and the ordered-interval NF for another "
                   "number of points is not reachable through SE(2) (its model space would not match dim Q = 3)",
                   "keep three points on the body's edge (their offsets l_1 < l_2 < l_3)")
        l = r.numbers(m["l"], "features.l", length=3)
        for i in range(1, len(l)):
            if not l[i] > l[i - 1]:
                r.fail(m["l"].value[i].mark, f"features.l[{i}]",
                       f"offsets must increase strictly (l_1 < l_2 < l_3), but l[{i}] = {l[i]:g} <= l[{i - 1}] = {l[i - 1]:g}",
                       "list the feature offsets along the body x-axis in increasing order")
        return CollinearPoints(l=tuple(float(v) for v in l))
    if kind == "coplanar_points":
        return _coplanar(r, node)
    m = r.mapping(node, "features", ["kind", "position", "direction", "normal"])
    position = r.numbers(m["position"], "features.position", length=3)
    unit = []
    for key in ("direction", "normal"):
        v = r.numbers(m[key], f"features.{key}", length=3)
        if exact.norm(v) < 1e-9:
            r.fail(m[key].mark, f"features.{key}", "expected a non-zero vector", "give a unit vector such as [0, 1, 0]")
        unit.append(exact.unit(v))
    if abs(exact.dot(unit[0], unit[1])) > 1 - 1e-6:
        r.fail(m["direction"].mark, "features.direction", "the pointer direction is along the normal: its image "
               "angle is undefined where the pointer faces the camera", "make the direction tangent to the tip, e.g. [0, 1, 0]")
    return Pointer(position=tuple(map(float, position)), direction=unit[0], normal=unit[1])


def _coplanar(r: Reader, node: Located) -> CoplanarPoints:
    """N >= 4 points of a face; no three collinear, else c is not injective (Section 4.3.2)."""
    m = r.mapping(node, "features", ["kind", "points"], ["frame", "pose"])
    world_pose = _frame_and_pose(r, m)
    pts = r.list_of(m["points"], "features.points", lambda n, p: tuple(r.numbers(n, p, length=2)),
                    min_length=4, max_length=MAX_POINTS, what="points [x, y]")
    _refuse_degenerate(r, m, pts)
    return CoplanarPoints(points=tuple((float(x), float(y)) for x, y in pts), world_pose=world_pose)


def _frame_and_pose(r: Reader, m: dict):
    """`frame: body` (on the chain's tip, the default) or `frame: world` with the target's `pose`
    as (xyz, rpy); None for the body."""
    world_pose = None
    frame = r.string(m["frame"], "features.frame") if "frame" in m else "body"
    if frame not in ("body", "world"):
        r.fail(m["frame"].mark, "features.frame", f"expected `body` (on the chain's tip) or `world`, got {frame!r}",
               "write `frame: world` for a target fixed in the world (a camera on the arm), or leave it out")
    if frame == "world":
        if "pose" not in m:
            r.fail(m["frame"].mark, "features.pose", "features in the world need the target's `pose` there",
                   "add `pose: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}`: the frame whose face z = 0 holds the points")
        p = r.mapping(m["pose"], "features.pose", ["xyz", "rpy"])
        world_pose = (tuple(r.numbers(p["xyz"], "features.pose.xyz", length=3)),
                      tuple(r.numbers(p["rpy"], "features.pose.rpy", length=3)))
    elif "pose" in m:
        r.fail(m["pose"].mark, "features.pose", "a pose is given for features on the body",
               "add `frame: world` (a target fixed in the world), or remove the pose")
    return world_pose


def _refuse_degenerate(r: Reader, m: dict, pts) -> None:
    P = np.array(pts, dtype=float)
    scale = max(float(np.ptp(P, axis=0).max()), 1e-300)
    for i in range(len(P)):
        for j in range(i + 1, len(P)):
            if np.linalg.norm(P[j] - P[i]) <= 1e-9 * scale:
                r.fail(m["points"].value[j].mark, f"features.points[{j}]",
                       f"points {i} and {j} coincide: each feature must be a distinct point", f"move point {j}")
    for i in range(len(P)):
        for j in range(i + 1, len(P)):
            for k in range(j + 1, len(P)):
                u, w = P[j] - P[i], P[k] - P[i]
                if abs(u[0] * w[1] - u[1] * w[0]) <= 1e-9 * scale * scale:
                    r.fail(m["points"].value[k].mark, "features.points",
                           f"points {i}, {j} and {k} are collinear: a homography needs four points with no three "
                           "on a line (Section 4.3.2)", f"move point {k} off the line through points {i} and {j}")
