"""The `configuration` section: a planar or spatial rigid body, a serial chain (elementary
transforms or a DH table) with its joint limits, or joint space; a chain whose limits let two
revolute axes line up is refused (docs/spec.md, "`configuration`", "Joint limits")."""

from __future__ import annotations

import math

from nfgen.geometry.axis_alignment import aligned_angles, snap_angle
from nfgen.spec.model import SE2, SE3, Chain, JointSpace
from nfgen.spec.reader import Reader
from nfgen.spec.kinds import CONFIGURATION_KINDS
from nfgen.spec.source import Located
from nfgen.spec.validate.parameters import read_names, read_transforms

MAX_JOINTS = 12



def read_configuration(r: Reader, node: Located, params: dict[str, float]):
    kind = r.kind(node, "configuration", list(CONFIGURATION_KINDS))
    if kind in ("se2", "se3"):
        m = r.mapping(node, "configuration", ["kind"], ["coordinates"])
        coords = ("T_x", "T_y", "theta") if kind == "se2" else ("T_x", "T_y", "T_z", "phi", "psi", "theta")
        if "coordinates" in m:
            coords = read_names(r, m["coordinates"], "configuration.coordinates", length=len(coords))
        return SE2(coordinates=coords) if kind == "se2" else SE3(coordinates=coords)
    if kind == "chain":
        m = r.mapping(node, "configuration", ["kind", "joints", "transforms"], ["limits"])
        joints = read_names(r, m["joints"], "configuration.joints")
        if len(joints) > MAX_JOINTS:
            r.fail(m["joints"].mark, "configuration.joints", f"expected at most {MAX_JOINTS} joints, got {len(joints)}",
                   "give the joints that move the features (as many as model coordinates)")
        clash = [j for j in joints if j in params]
        if clash:
            r.fail(m["joints"].mark, "configuration.joints", f"{clash[0]!r} is both a joint and a parameter",
                   "rename the joint or the parameter")
        ends: list[int] = []
        transforms = read_transforms(r, m["transforms"], "configuration.transforms", joints, params, ends=ends)
        used = {t.value.joint for t in transforms if t.value.joint}
        unused = [j for j in joints if j not in used]
        if unused:
            r.fail(m["joints"].mark, "configuration.joints", f"joint {unused[0]!r} moves no transform",
                   f"use it in a transform (e.g. `- rot_z: {unused[0]}`) or remove it")
        limits = read_limits(r, m.get("limits"), "configuration.limits", joints)
        return Chain(joints=joints, transforms=tuple(transforms), limits=limits, entry_ends=tuple(ends))
    m = r.mapping(node, "configuration", ["kind", "coordinates", "bounds"])
    coords = read_names(r, m["coordinates"], "configuration.coordinates")
    bounds = read_limits(r, m["bounds"], "configuration.bounds", coords)
    if all(b is None for b in bounds):
        r.fail(m["bounds"].mark, "configuration.bounds", "at least one coordinate must be bounded",
               "give `[lower, upper]` for the coordinates that have limits")
    return JointSpace(coordinates=coords, bounds=bounds)


def refuse_aligned_axes(r: Reader, m: dict, joints, transforms, limits) -> None:
    """Refuse limits that let two revolute joints' axes line up (Section 5.3: a kinematic
    singularity inside D, where g o c is no diffeomorphism).  Exact and cheap for three consecutive
    revolute joints (a wrist): the alignment depends on the middle joint's angle alone."""
    moving = [i for i, t in enumerate(transforms) if t.value.joint is not None]
    for a, b in zip(moving, moving[1:]):
        ta, tb = transforms[a], transforms[b]
        if ta.kind.startswith("rot_") and tb.kind.startswith("rot_") and ta.value.joint != tb.value.joint \
                and aligned_angles(transforms, a, b, None):
            r.fail(m["joints"].mark, "configuration.joints",
                   f"the axes of {ta.value.joint} and {tb.value.joint} are one line: the two joints move the "
                   f"features alike, so D(f o h) never has full rank", "remove one of them, or give them different axes")
    for a, b, c in zip(moving, moving[1:], moving[2:]):
        if not all(transforms[i].kind.startswith("rot_") for i in (a, b, c)):
            continue
        if len({transforms[i].value.joint for i in (a, b, c)}) < 3:
            continue                              # a joint written as several rotations (about one axis)
        name = transforms[b].value.joint
        k = joints.index(name)
        v = transforms[b].value
        angles = aligned_angles(transforms, a, c, b)
        if not angles or math.isnan(angles[0]):
            continue                              # never; or always, when the middle axis is theirs (a pair, above)
        j1, j3 = transforms[a].value.joint, transforms[c].value.joint
        singular = sorted(snap_angle(math.remainder((theta - v.constant) / v.sign, 2 * math.pi)) for theta in angles)
        lim = limits[k]
        hit = None
        if lim is None:
            hit = singular[0]
        else:
            lo, hi = lim
            for q0 in singular:
                h = q0 + 2 * math.pi * math.ceil((lo - q0) / (2 * math.pi))
                if h <= hi and (hit is None or h < hit):
                    hit = h
        if hit is None:
            continue
        hit = snap_angle(hit)
        # the suggested limits: the arc between singular angles that holds the middle of the
        # spec's limits (the widest arc for a joint without limits)
        ends = singular + [singular[0] + 2 * math.pi]
        i = max(range(len(singular)), key=lambda i: ends[i + 1] - ends[i])
        if lim is not None:
            mid = (lim[0] + lim[1]) / 2
            mid = singular[0] + (mid - singular[0]) % (2 * math.pi)
            i = next(i for i in range(len(singular)) if ends[i] <= mid <= ends[i + 1])
        lo_s, hi_s = ends[i] + 0.2, ends[i + 1] - 0.2
        where = "its limits" if lim is not None else "its circle (it has no limits)"
        node = m["limits"].value[name] if lim is not None else m.get("limits", m["joints"])
        angles = ", ".join(f"{x:.4g}" for x in singular)
        r.fail(node.mark, f"configuration.limits.{name}",
               f"the axes of {j1} and {j3} line up where {name} = {hit:.6g}, inside {where}: a wrist "
               f"singularity, where D(f o h) loses rank and the NF gains critical points (Section 5.3)",
               f"limit {name} between its singular angles ({angles}, modulo 2 pi), "
               f"e.g. `{name}: [{lo_s:.3g}, {hi_s:.3g}]`")


def read_limits(r: Reader, node: Located | None, path: str, joints: tuple[str, ...]):
    """Per-joint `[lower, upper]` (radians or metres); joints not listed are unbounded (circular)."""
    if node is None:
        return tuple(None for _ in joints)
    r.remember(node, path)
    if not isinstance(node.value, dict):
        r.fail(node.mark, path, f"expected a mapping of joint names to [lower, upper], got a {node.kind}",
               f"write e.g. `{joints[0]}: [-1.5, 1.5]`")
    out = {}
    for key, value in node.value.items():
        sub = f"{path}.{key}"
        if key not in joints:
            r.fail(node.key_marks[key], sub, f"unknown coordinate (coordinates: {', '.join(joints)})",
                   "use one of the names in the coordinate list")
        lo, hi = r.numbers(value, sub, length=2)
        if not lo < hi:
            r.fail(value.mark, sub, f"expected lower < upper, got [{lo:g}, {hi:g}]", "swap or widen the limits")
        out[key] = (float(lo), float(hi))
    return tuple(out.get(j) for j in joints)
