"""From a `Located` YAML tree to a `Spec`, refusing every mistake with file:line:column.

The schema is documented in docs/spec.md; each rule below has its message there.  Sections
are read independently, so the mistakes of several sections are reported together.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from fractions import Fraction

import numpy as np

from nfgen import exact
from nfgen.errors import SpecError
from nfgen.spec.kinds import CONFIGURATION_KINDS, FEATURE_KINDS
from nfgen.spec.model import (
    SE2, SE3, BoxTorus, Chain, CollinearPoints, Controller, CoplanarPoints, Dynamics, Elementary, JointSpace,
    OrderedInterval, Pinhole, Pinhole1D, Pointer, RigidBody, Spec, Value, Workspace,
)
from nfgen.spec.reader import MAX_MAGNITUDE, SPEC_NAME, Invalid, Reader, _num
from nfgen.spec.source import Located, load_file, load_text, plain

TOP_REQUIRED = ("name", "configuration", "model_space", "goal", "controller")
TOP_OPTIONAL = ("description", "parameters", "camera", "features", "dynamics")

#: Largest exponent k of (21) accepted: beyond it s^k under/overflows a double near the goal.
MAX_K = 50
#: Which camera, features and model space go with each configuration kind (the paper's examples).
COMBINATIONS = {k: (c.camera, list(c.features) or None, c.model_space) for k, c in CONFIGURATION_KINDS.items()}
#: Names of nfgen's generated symbols (configuration, image, model coordinates, temporaries,
#: pose entries ...): a parameter may not look like one.
RESERVED_NAME = re.compile(r"\A(?:(?:q|qd|y|z|zm|zc|t|p|r|v|w|f|d|e|H|W|xi|frame|link|Rp)[0-9_]*[0-9]|dyn_\w*)\Z")
#: Sizes at most: the derivation's work grows with them (each transform is a product of 4x4s).
MAX_PARAMETERS = 64
MAX_TRANSFORMS = 48
MAX_JOINTS = 12
#: The smallest step alpha of the position command accepted (below it the command cannot move).
MIN_STEP = 1e-6
#: The narrowest field of view accepted, in radians along each image axis (0.06 degrees).
MIN_FOV = 1e-3
#: Feature points at most (the DLT of c^-1 holds a 2N x 9 system).
MAX_POINTS = 32
ELEMENTARY = ("rot_x", "rot_y", "rot_z", "trans_x", "trans_y", "trans_z")
DH_KEYS = ("theta", "d", "a", "alpha")
_VALUE = re.compile(r"\s*(-)?\s*([A-Za-z][A-Za-z0-9_]*)\s*(?:([+-])\s*((?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?))?\s*\Z")


def load_spec(path) -> Spec:
    tree, file = load_file(path)
    return validate(tree, file)


def load_spec_text(text: str, file: str = "<spec>") -> Spec:
    return validate(load_text(text, file), file)


def validate(tree: Located, file: str) -> Spec:
    r = Reader(file)
    try:
        top = r.mapping(tree, "", TOP_REQUIRED, TOP_OPTIONAL)
    except Invalid:
        raise SpecError(r.diagnostics) from None

    name = r.section(lambda: r.identifier(top["name"], "name", pattern=SPEC_NAME, what="a lower-case C identifier"))
    description = r.section(lambda: r.string(top["description"], "description")) if "description" in top else ""
    parameters = r.section(lambda: _parameters(r, top["parameters"])) if "parameters" in top else {}
    if parameters is None:
        # the kinematics would only report every use of the broken parameters again
        raise SpecError(r.diagnostics)
    configuration = r.section(lambda: _configuration(r, top["configuration"], parameters))
    kind = configuration.kind if configuration else None
    camera = features = None
    if kind is not None:
        want_camera, want_features, want_model = COMBINATIONS[kind]
        want_kind = want_features[0] if want_features else None
        camera = r.section(lambda: _optional(r, top, "camera", want_camera, kind,
                                             lambda n: _camera(r, n, want_camera, parameters)))
        features = r.section(lambda: _optional(r, top, "features", want_kind, kind,
                                               lambda n: _features(r, n, want_features)))
        model_space = r.section(lambda: _model_space(r, top["model_space"], want_model, kind, configuration, features,
                                                     camera))
        if configuration is not None and features is not None:
            if r.section(lambda: _same_dimension(r, top["configuration"], configuration, features) or True) \
                    and isinstance(configuration, Chain):
                r.section(lambda: _aligned_axes(r, top["configuration"].value, configuration.joints,
                                                configuration.transforms, configuration.limits))
    else:
        model_space = None
    nq = configuration.dimension if configuration else None
    goal = r.section(lambda: _goal(r, top["goal"], nq))
    controller = r.section(lambda: _controller(r, top["controller"], nq))
    dynamics = None
    if "dynamics" in top and configuration is not None:
        dynamics = r.section(lambda: _dynamics(r, top["dynamics"], configuration))
    if controller is not None and controller.gravity_compensation and configuration is not None \
            and not ("dynamics" in top and dynamics is None):      # a broken section has said its own
        r.section(lambda: _compensated(r, top, dynamics))
    if r.diagnostics:
        raise SpecError(r.diagnostics)

    canonical = json.dumps(plain(tree), sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return Spec(
        name=name, description=description or "", configuration=configuration, camera=camera,
        features=features, model_space=model_space, goal_q=goal, controller=controller, file=file,
        sha256=hashlib.sha256(canonical.encode()).hexdigest(), canonical=canonical,
        parameters=dict(parameters), dynamics=dynamics, marks=dict(r.marks),
    )


#: dim Z of each feature kind's model space: a pointer's (u, v, theta), a plate's [-1, 1]^5 x S^1.
MODEL_DIMENSION = {k: f.model_dimension for k, f in FEATURE_KINDS.items()}


def _same_dimension(r: Reader, node: Located, configuration, features) -> None:
    """g o c: D -> Z must be a diffeomorphism (Section 4), so dim Q = dim Z."""
    nz, nq = MODEL_DIMENSION[features.kind], configuration.dimension
    if nq == nz:
        return
    what = FEATURE_KINDS[features.kind].what
    key = "configuration.joints" if configuration.kind == "chain" else "configuration"
    mark = node.value["joints"].mark if configuration.kind == "chain" and "joints" in node.value else node.mark
    r.fail(mark, key,
           f"the configuration has {nq} coordinates but {what}: g o c must be a diffeomorphism from D onto the "
           f"model space (Section 4), so dim Q must equal dim Z = {nz}; with {'more' if nq > nz else 'fewer'} "
           "joints the NF has a " + ("continuum of minima and the flow stalls away from q*" if nq > nz else
                                     "Jacobian that cannot be inverted"),
           (f"fix {nq - nz} joint(s) (write the angle as a number in its transform and remove it from `joints`)"
            if nq > nz else f"give the chain {nz} joints") + f", or use features with {nq} image coordinates")


def _optional(r: Reader, top, key: str, want: str | None, kind: str, read):
    """A section that one configuration kind needs and another must not have."""
    if want is None:
        if key in top:
            r.fail(top[key].mark, key, f"a `{kind}` configuration measures q directly and takes no `{key}:` section",
                   f"remove `{key}:` or use a configuration with a camera (kind: chain or se2)")
        return None
    if key not in top:
        r.fail(top["configuration"].mark, key, f"missing required key (a `{kind}` configuration needs a {key})",
               f"add a `{key}:` section with `kind: {want}`")
    return read(top[key])


# -- parameters and kinematics ----------------------------------------------------------------


def _parameters(r: Reader, node: Located) -> dict[str, float]:
    r.remember(node, "parameters")
    if not isinstance(node.value, dict):
        r.fail(node.mark, "parameters", f"expected a mapping of names to numbers, got a {node.kind}",
               "write parameters as `name: value` lines, e.g. `varrho: 0.5`")
    out = {}
    if len(node.value) > MAX_PARAMETERS:
        r.fail(node.mark, "parameters", f"expected at most {MAX_PARAMETERS} parameters, got {len(node.value)}",
               "a spec needs a handful of named lengths; write the others as numbers")
    for key, value in node.value.items():
        path = f"parameters.{key}"
        r.identifier(Located(key, node.key_marks[key]), path, what="a parameter name")
        if RESERVED_NAME.match(key):
            r.fail(node.key_marks[key], path, f"{key!r} is named like one of nfgen's own symbols (q0, y0, z0, t0, H00, ...)",
                   f"rename the parameter, e.g. `{key}_` or a word such as `offset`")
        out[key] = float(r.number(value, path))
    return out


def _value(r: Reader, node: Located, path: str, joints: tuple[str, ...], params: dict[str, float],
           allow_joint: bool = True) -> Value:
    """A number, a parameter or joint name, or '[-]name [+|- number]'."""
    r.remember(node, path)
    if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return Value(float(r.number(node, path)))
    if not isinstance(node.value, str) or not (m := _VALUE.match(node.value)):
        r.fail(node.mark, path, f"expected a number, a parameter or joint name, or `name + number`, got {node.value!r}",
               f"write e.g. 0.5, {next(iter(params), 'delta')}, or {joints[0] if joints else 'q1'} + 0.1")
    minus, name, op, number = m.groups()
    sign = -1.0 if minus else 1.0
    offset = float(number) * (1 if op == "+" else -1) if number else 0.0
    if not abs(offset) <= MAX_MAGNITUDE:
        r.fail(node.mark, path, f"the offset {number} is not a finite number of magnitude at most {MAX_MAGNITUDE:g}",
               "check the units and the exponent of the offset")
    if name in params:
        if not abs(sign * params[name] + offset) <= MAX_MAGNITUDE:
            r.fail(node.mark, path, f"{node.value!r} is larger than {MAX_MAGNITUDE:g} in magnitude",
                   "check the units of the parameter and the offset")
        return Value(sign * params[name] + offset)
    if name in joints and allow_joint:
        return Value(offset, name, sign)
    known = ", ".join([*joints, *params]) or "none"
    r.fail(node.mark, path, f"unknown name {name!r} (joints and parameters: {known})",
           "define it under `parameters:` or list it in `configuration.joints`")
    raise AssertionError


def _transforms(r: Reader, node: Located, path: str, joints: tuple[str, ...], params: dict[str, float],
                allow_joint: bool = True, ends: list | None = None) -> list[Elementary]:
    """A list of elementary transforms (`rot_z: q1`, `trans_x: delta`) and DH rows (`dh: {...}`);
    ``ends`` gets, per elementary transform, the index one past its spec entry (`Chain.entry_ends`)."""
    r.remember(node, path)
    if not isinstance(node.value, list) or not node.value:
        r.fail(node.mark, path, f"expected a non-empty list of transforms, got a {node.kind}",
               "write e.g. `- rot_z: q1` and `- trans_x: 0.1` lines, or `- dh: {theta: q1, d: 0, a: 0.3, alpha: 0}`")
    out: list[Elementary] = []
    for i, item in enumerate(node.value):
        sub = f"{path}[{i}]"
        if not isinstance(item.value, dict) or len(item.value) != 1:
            r.fail(item.mark, sub, "expected one transform such as `rot_z: q1` or `dh: {...}`",
                   f"write one of {', '.join(ELEMENTARY)} or dh per list item")
        (key, value), = item.value.items()
        if len(out) >= MAX_TRANSFORMS:
            r.fail(node.mark, path, f"the chain has more than {MAX_TRANSFORMS} elementary transforms (a DH row counts 4)",
                   "write the constant transforms between joints as one DH row or merge them into the extrinsics")
        if key == "dh":
            # standard DH row: Rz(theta) Tz(d) Tx(a) Rx(alpha)
            m = r.mapping(value, f"{sub}.dh", DH_KEYS)
            v = {k: _value(r, m[k], f"{sub}.dh.{k}", joints, params, allow_joint) for k in DH_KEYS}
            out += [Elementary("rot_z", v["theta"]), Elementary("trans_z", v["d"]),
                    Elementary("trans_x", v["a"]), Elementary("rot_x", v["alpha"])]
        elif key in ELEMENTARY:
            out.append(Elementary(key, _value(r, value, f"{sub}.{key}", joints, params, allow_joint)))
        else:
            import difflib
            close = difflib.get_close_matches(key, [*ELEMENTARY, "dh"], n=1)
            r.fail(item.key_marks[key], f"{sub}.{key}", "unknown transform",
                   (f"did you mean `{close[0]}`? " if close else "") + f"use one of {', '.join(ELEMENTARY)}, dh")
        if ends is not None:
            ends += [len(out)] * (len(out) - len(ends))
    return out


def _configuration(r: Reader, node: Located, params: dict[str, float]):
    kind = r.kind(node, "configuration", list(COMBINATIONS))
    if kind in ("se2", "se3"):
        m = r.mapping(node, "configuration", ["kind"], ["coordinates"])
        coords = ("T_x", "T_y", "theta") if kind == "se2" else ("T_x", "T_y", "T_z", "phi", "psi", "theta")
        if "coordinates" in m:
            coords = _names(r, m["coordinates"], "configuration.coordinates", length=len(coords))
        return SE2(coordinates=coords) if kind == "se2" else SE3(coordinates=coords)
    if kind == "chain":
        m = r.mapping(node, "configuration", ["kind", "joints", "transforms"], ["limits"])
        joints = _names(r, m["joints"], "configuration.joints")
        if len(joints) > MAX_JOINTS:
            r.fail(m["joints"].mark, "configuration.joints", f"expected at most {MAX_JOINTS} joints, got {len(joints)}",
                   "give the joints that move the features (as many as model coordinates)")
        clash = [j for j in joints if j in params]
        if clash:
            r.fail(m["joints"].mark, "configuration.joints", f"{clash[0]!r} is both a joint and a parameter",
                   "rename the joint or the parameter")
        ends: list[int] = []
        transforms = _transforms(r, m["transforms"], "configuration.transforms", joints, params, ends=ends)
        used = {t.value.joint for t in transforms if t.value.joint}
        unused = [j for j in joints if j not in used]
        if unused:
            r.fail(m["joints"].mark, "configuration.joints", f"joint {unused[0]!r} moves no transform",
                   f"use it in a transform (e.g. `- rot_z: {unused[0]}`) or remove it")
        limits = _limits(r, m.get("limits"), "configuration.limits", joints)
        return Chain(joints=joints, transforms=tuple(transforms), limits=limits, entry_ends=tuple(ends))
    m = r.mapping(node, "configuration", ["kind", "coordinates", "bounds"])
    coords = _names(r, m["coordinates"], "configuration.coordinates")
    bounds = _limits(r, m["bounds"], "configuration.bounds", coords)
    if all(b is None for b in bounds):
        r.fail(m["bounds"].mark, "configuration.bounds", "at least one coordinate must be bounded",
               "give `[lower, upper]` for the coordinates that have limits")
    return JointSpace(coordinates=coords, bounds=bounds)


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
            H = H @ _numeric_elementary(t.kind, x)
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


def _snap(x: float) -> float:
    """x, with rounding left by the scan of `aligned_angles` removed near 0 and pi."""
    for v in (0.0, math.pi, -math.pi):
        if abs(x - v) < 1e-9:
            return v
    return x


def _aligned_axes(r: Reader, m: dict, joints, transforms, limits) -> None:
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
        singular = sorted(_snap(math.remainder((theta - v.constant) / v.sign, 2 * math.pi)) for theta in angles)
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
        hit = _snap(hit)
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


def _names(r: Reader, node: Located, path: str, length: int | None = None) -> tuple[str, ...]:
    names = tuple(r.list_of(node, path, r.identifier, length=length, what="names"))
    if len(set(names)) != len(names):
        r.fail(node.mark, path, f"names must differ, got {list(names)}", "give each coordinate its own name")
    return names


def _limits(r: Reader, node: Located | None, path: str, joints: tuple[str, ...]):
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


# -- camera and features ---------------------------------------------------------------------


def _camera(r: Reader, node: Located, want: str, params: dict[str, float]):
    kind = r.kind(node, "camera", [want])
    half = math.pi / 2
    what = "an angle in radians strictly inside (-pi/2, pi/2)"
    if kind == "pinhole_1d":
        m = r.mapping(node, "camera", ["kind", "fov"])
        fov = r.mapping(m["fov"], "camera.fov", ["alpha_min", "alpha_max"])
        fix = "FOV angles are measured from the optical axis; use values such as -0.6 and 0.6"
        lo = r.number(fov["alpha_min"], "camera.fov.alpha_min", gt=-half, lt=half, what=what, fix=fix)
        hi = r.number(fov["alpha_max"], "camera.fov.alpha_max", gt=-half, lt=half, what=what, fix=fix)
        if not lo < hi:
            r.fail(fov["alpha_max"].mark, "camera.fov.alpha_max", f"expected alpha_max > alpha_min = {lo:g}, got {hi:g}",
                   "swap the two angles or widen the field of view")
        return Pinhole1D(alpha_min=lo, alpha_max=hi)

    m = r.mapping(node, "camera", ["kind", "intrinsics", "fov"], ["extrinsics"])
    A = _intrinsics(r, m["intrinsics"])
    if "extrinsics" in m:
        extrinsics = _extrinsics(r, m["extrinsics"], params)
    else:  # the world frame is the camera frame
        extrinsics = _identity(4)
    fov = r.mapping(m["fov"], "camera.fov", [], ["alpha", "y_min", "y_max"])
    fx, skew, cx = A[0]
    fy, cy = A[1][1], A[1][2]
    if skew != 0:
        r.fail(m["intrinsics"].mark, "camera.intrinsics", "the FOV angles and the image box only agree without skew",
               "set skew: 0 (or theta: pi/2 = 1.5707963267948966)")
    if "alpha" in fov:
        if "y_min" in fov or "y_max" in fov:
            r.fail(fov["alpha"].mark, "camera.fov", "give either `alpha` or `y_min`/`y_max`, not both",
                   "keep one description of the field of view; nfgen derives the other")
        alpha = r.numbers(fov["alpha"], "camera.fov.alpha", length=4, gt=-half, lt=half)
        if not (alpha[0] < alpha[1] and alpha[2] < alpha[3]):
            r.fail(fov["alpha"].mark, "camera.fov.alpha", "expected alpha_11 < alpha_12 and alpha_21 < alpha_22",
                   "order the angles [alpha_11, alpha_12, alpha_21, alpha_22] as (left, right, bottom, top)")
        u = sorted(fx * exact.tan(a) + cx for a in alpha[:2])
        v = sorted(fy * exact.tan(a) + cy for a in alpha[2:])
        y_min, y_max = (u[0], v[0]), (u[1], v[1])
    else:
        if "y_min" not in fov or "y_max" not in fov:
            r.fail(m["fov"].mark, "camera.fov", "expected `alpha: [a11, a12, a21, a22]` or both `y_min` and `y_max`",
                   "give the FOV angles or the two image corners")
        y_min = tuple(r.numbers(fov["y_min"], "camera.fov.y_min", length=2))
        y_max = tuple(r.numbers(fov["y_max"], "camera.fov.y_max", length=2))
        if not (y_min[0] < y_max[0] and y_min[1] < y_max[1]):
            r.fail(fov["y_max"].mark, "camera.fov.y_max", "expected y_max > y_min in both coordinates",
                   "y_min is the lower-left corner of the image, y_max the upper-right")
        ax = sorted(exact.atan((u - cx) / fx) for u in (y_min[0], y_max[0]))
        ay = sorted(exact.atan((v - cy) / fy) for v in (y_min[1], y_max[1]))
        alpha = [ax[0], ax[1], ay[0], ay[1]]
    for i, axis in enumerate("xy"):
        if not alpha[2 * i + 1] - alpha[2 * i] >= MIN_FOV:
            r.fail(m["fov"].mark, "camera.fov", f"the field of view spans {alpha[2 * i + 1] - alpha[2 * i]:.3g} rad "
                   f"along {axis}, less than {MIN_FOV:g} rad: no feature set fits in it",
                   "give the image corners in pixels (e.g. y_min: [0, 0], y_max: [640, 480]) or wider FOV angles")
    return Pinhole(A=A, extrinsics=extrinsics, alpha=tuple(float(a) for a in alpha),
                   y_min=tuple(map(float, y_min)), y_max=tuple(map(float, y_max)))


def _intrinsics(r: Reader, node: Located):
    """A of (8): the paper's (lambda, alpha_x, alpha_y, s_x, s_y, theta) or (fx, fy, cx, cy, skew)."""
    paper = ("lambda", "alpha_x", "alpha_y", "s_x", "s_y", "theta")
    r.remember(node, "camera.intrinsics")
    keys = set(node.value) if isinstance(node.value, dict) else set()
    if keys & set(paper):
        m = r.mapping(node, "camera.intrinsics", paper[:5], ["theta"])
        lam = r.number(m["lambda"], "camera.intrinsics.lambda", gt=0)
        ax = r.number(m["alpha_x"], "camera.intrinsics.alpha_x", gt=0)
        ay = r.number(m["alpha_y"], "camera.intrinsics.alpha_y", gt=0)
        sx = r.number(m["s_x"], "camera.intrinsics.s_x")
        sy = r.number(m["s_y"], "camera.intrinsics.s_y")
        th = r.number(m["theta"], "camera.intrinsics.theta", gt=0, lt=math.pi) if "theta" in m else math.pi / 2
        # (8), with cot(theta) in the skew entry (the printed cos(theta) agrees at theta = pi/2)
        skew = 0.0 if th == math.pi / 2 else lam * ax / exact.tan(th)
        return ((-lam * ax, skew, sx), (0.0, -lam * ay / exact.sin(th), sy), (0.0, 0.0, 1.0))
    m = r.mapping(node, "camera.intrinsics", ["fx", "fy", "cx", "cy"], ["skew"])  # the usual form
    fx = r.number(m["fx"], "camera.intrinsics.fx")
    fy = r.number(m["fy"], "camera.intrinsics.fy")
    for key, value in (("fx", fx), ("fy", fy)):
        if abs(value) < 1e-9:
            r.fail(m[key].mark, f"camera.intrinsics.{key}", "a focal length must not be zero",
                   "give the focal length in pixels (negative flips the image axis, as in (8))")
    cx = r.number(m["cx"], "camera.intrinsics.cx")
    cy = r.number(m["cy"], "camera.intrinsics.cy")
    skew = r.number(m["skew"], "camera.intrinsics.skew") if "skew" in m else 0.0
    return ((float(fx), float(skew), float(cx)), (0.0, float(fy), float(cy)), (0.0, 0.0, 1.0))


def _extrinsics(r: Reader, node: Located, params: dict[str, float]):
    """^cH_w (4x4) from a list of elementary transforms, or from `look_at: {eye, target, up}`.

    Entries below 1e-14 (times the scale of the translation) are rounding left by cos(pi/2) and
    the like, and are set to exactly 0 so that they do not litter the generated code.
    """
    if isinstance(node.value, dict) and "look_at" in node.value:
        m = r.mapping(node, "camera.extrinsics", ["look_at"])
        la = r.mapping(m["look_at"], "camera.extrinsics.look_at", ["eye", "target", "up"])
        eye = r.numbers(la["eye"], "camera.extrinsics.look_at.eye", length=3)
        target = r.numbers(la["target"], "camera.extrinsics.look_at.target", length=3)
        up = r.numbers(la["up"], "camera.extrinsics.look_at.up", length=3)
        z = [exact.rational(t) - exact.rational(e) for t, e in zip(target, eye)]
        if exact.norm(z) < 1e-9:
            r.fail(la["target"].mark, "camera.extrinsics.look_at.target", "the target is at the eye",
                   "put the target in front of the camera")
        z = exact.unit(z)
        along = exact.dot(up, z)
        y = [-(exact.rational(u) - along * exact.rational(w)) for u, w in zip(up, z)]  # image y grows downwards, as pixel rows do
        if exact.norm(y) < 1e-9:
            r.fail(la["up"].mark, "camera.extrinsics.look_at.up", "`up` is parallel to the viewing direction",
                   "choose an up vector that is not along target - eye")
        y = exact.unit(y)
        x = exact.cross(y, z)
        R = [list(x), list(y), list(z)]  # rows: camera axes in world coordinates, so R = ^cR_w
        t = exact.matmul(R, [[-v] for v in eye])
        H = [R[i] + [t[i][0]] for i in range(3)] + [[0, 0, 0, 1]]
    else:
        H = [[int(i == j) for j in range(4)] for i in range(4)]
        for t in _transforms(r, node, "camera.extrinsics", (), params, allow_joint=False):
            H = exact.matmul(H, _exact_elementary(t.kind, t.value.constant))
    H = [list(row) for row in exact.to_floats(H)]
    tiny = 1e-14 * max(1.0, max(abs(H[i][3]) for i in range(3)))
    return tuple(tuple(0.0 if abs(v) < tiny else v for v in row) for row in H)


def _exact_elementary(kind: str, x: float):
    """The 4x4 matrix of an elementary transform at x, its cos and sin rounded once (`exact`): the
    camera's extrinsics are printed into the generated code, so they are the same on every machine."""
    H = [[Fraction(int(i == j)) for j in range(4)] for i in range(4)]
    if kind.startswith("trans_"):
        H["xyz".index(kind[-1])][3] = exact.rational(x)
        return H
    c, s = exact.cos(x), exact.sin(x)
    i, j = {"rot_x": (1, 2), "rot_y": (2, 0), "rot_z": (0, 1)}[kind]
    H[i][i], H[i][j], H[j][i], H[j][j] = c, -s, s, c
    return H


def _numeric_elementary(kind: str, x) -> np.ndarray:
    """The 4x4 matrix of an elementary transform at x, or a stack of them (shape x.shape + (4, 4))."""
    x = np.asarray(x, dtype=float)
    H = np.broadcast_to(np.eye(4), x.shape + (4, 4)).copy()
    if kind.startswith("trans_"):
        H[..., "xyz".index(kind[-1]), 3] = x
        return H
    c, s = np.cos(x), np.sin(x)
    i, j = {"rot_x": (1, 2), "rot_y": (2, 0), "rot_z": (0, 1)}[kind]
    H[..., i, i], H[..., i, j], H[..., j, i], H[..., j, j] = c, -s, s, c
    return H


def _features(r: Reader, node: Located, want: list[str]):
    kind = r.kind(node, "features", want)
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


# -- model space, goal, controller -----------------------------------------------------------


def _coplanar(r: Reader, node: Located) -> CoplanarPoints:
    """N >= 4 points of a face; no three collinear, else c is not injective (Section 4.3.2)."""
    m = r.mapping(node, "features", ["kind", "points"])
    pts = r.list_of(m["points"], "features.points", lambda n, p: tuple(r.numbers(n, p, length=2)),
                    min_length=4, max_length=MAX_POINTS, what="points [x, y]")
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
    return CoplanarPoints(points=tuple((float(x), float(y)) for x, y in pts))


def _model_space(r: Reader, node: Located, want: str, kind: str, configuration, features, camera=None):
    got = r.kind(node, "model_space", ["ordered_interval", "box_torus"])
    if got != want:
        r.fail(node.value["kind"].mark, "model_space.kind", f"a `{kind}` configuration uses the `{want}` model space",
               f"write `kind: {want}`")
    if got == "ordered_interval":
        m = r.mapping(node, "model_space", ["kind", "collars", "k"])
        n = len(features.l) if features else 3
        collars = r.numbers(m["collars"], "model_space.collars", length=n + 1, gt=0.0)
        bound = (2 * n + 3) / 2
        k = r.number(m["k"], "model_space.k", what="the NF exponent k")
        if not k > bound:
            r.fail(m["k"].mark, "model_space.k",
                   f"the NF exponent k must exceed (2n+3)/2 = {bound:g} for n = {n} features, got {_num(k)}: below "
                   "that bound (21) is not a navigation function (Proposition 3)",
                   f"choose k > {bound:g}, for example k: {math.floor(bound) + 1}")
        if not k <= MAX_K:
            r.fail(m["k"].mark, "model_space.k",
                   f"the NF exponent k must be at most {MAX_K}, got {_num(k)}: this cap is nfgen's, not the paper's "
                   f"(beyond it s^k under- or overflows a double near the goal and the collars)",
                   f"choose k between {math.floor(bound) + 1} and {MAX_K}; a k just above {bound:g} is the usual choice")
        k = int(k) if float(k).is_integer() else float(k)
        return OrderedInterval(collars=tuple(float(c) for c in collars), k=k)

    if isinstance(features, CoplanarPoints) or (features is None and kind == "se3"):
        # Section 4.3: Z = [-1, 1]^5 x S^1 through f of (33); no collars, a workspace instead
        m = r.mapping(node, "model_space", ["kind", "workspace", "K", "kappa"], ["limit_gain", "limit_band"])
        w = r.mapping(m["workspace"], "model_space.workspace", ["delta_min", "delta_max", "theta_max"])
        lo = r.number(w["delta_min"], "model_space.workspace.delta_min", gt=0.0, what="a depth")
        hi = r.number(w["delta_max"], "model_space.workspace.delta_max", gt=0.0, what="a depth")
        if not lo < hi:
            r.fail(w["delta_max"].mark, "model_space.workspace.delta_max",
                   f"expected delta_max > delta_min = {lo:g}, got {hi:g}", "the far plane must lie beyond the near one")
        th = r.number(w["theta_max"], "model_space.workspace.theta_max", gt=0.0, lt=math.pi / 2,
                      what="the facing bound theta_max of (32), in radians, below pi/2:",
                      fix="choose theta_max below pi/2 = 1.5708, e.g. 1.0")
        K = _gain(r, m["K"], "model_space.K", 5)
        kappa = r.numbers(m["kappa"], "model_space.kappa", length=1, gt=0.0)
        return BoxTorus(collars=(), K=K, kappa=tuple(map(float, kappa)), workspace=Workspace(float(lo), float(hi), float(th)),
                        **_limit_terms(r, m, configuration))
    if isinstance(configuration, JointSpace):
        n = sum(b is not None for b in configuration.bounds)
        m_ = len(configuration.bounds) - n
        widths = [hi - lo for b in configuration.bounds if b is not None for lo, hi in [b]]
    else:
        # a feature's image box (each coordinate against the image's width or height) and circles
        # (features that failed to load: read the collars as a pointer's, the chain's other kind)
        fk = FEATURE_KINDS[features.kind if features is not None else "pointer"]
        n, m_ = fk.box, fk.angles
        widths = [hi - lo for lo, hi in zip(camera.y_min, camera.y_max)] if camera is not None else None
    m = r.mapping(node, "model_space", ["kind", "collars", "K", "kappa"], ["limit_gain", "limit_band"])
    collars = r.numbers(m["collars"], "model_space.collars", length=n, gt=0.0)
    for i, (c, w) in enumerate(zip(collars, widths or [])):
        if 2 * c >= w:
            r.fail(m["collars"].value[i].mark, f"model_space.collars[{i}]",
                   f"the collar {c:g} leaves nothing of a box {w:g} wide (I_rho needs 2 rho_{i + 1} < {w:g})",
                   f"choose a collar below {w / 2:g}")
    K = _gain(r, m["K"], "model_space.K", n)
    kappa = r.numbers(m["kappa"], "model_space.kappa", length=m_, min_length=0, gt=0.0)
    return BoxTorus(collars=tuple(map(float, collars)), K=K, kappa=tuple(map(float, kappa)),
                    **_limit_terms(r, m, configuration))


def _limit_terms(r: Reader, m: dict, configuration) -> dict:
    """lambda and the band of the joint-limit terms of phi-bar; only a chain with limits has them."""
    out = {}
    for key, what, bounds, fix in (
            ("limit_gain", "a positive gain", {"gt": 0.0}, "choose a positive weight such as 1.0 (the scale of K)"),
            ("limit_band", "the share of each half-range next to a limit where the limit terms act",
             {"gt": 0.0, "le": 1.0}, "choose a share in (0, 1], such as 0.25")):
        if key not in m:
            continue
        if not (isinstance(configuration, Chain) and any(lim is not None for lim in configuration.limits)):
            r.fail(m[key].mark, f"model_space.{key}", "only a chain with `limits` has joint-limit terms in its NF",
                   f"remove `{key}`, or give the chain `limits:`")
        out[key] = float(r.number(m[key], f"model_space.{key}", what=what, fix=fix, **bounds))
    return out


def _goal(r: Reader, node: Located, nq: int | None) -> tuple[float, ...]:
    m = r.mapping(node, "goal", ["q"])
    q = r.numbers(m["q"], "goal.q", length=nq)
    return tuple(float(v) for v in q)


def _identity(n: int):
    return tuple(tuple(1.0 if i == j else 0.0 for j in range(n)) for i in range(n))


def _controller(r: Reader, node: Located, nq: int | None) -> Controller:
    m = r.mapping(node, "controller", ["Kd"], ["metric", "step", "Kp", "gravity_compensation"])
    kd = _gain(r, m["Kd"], "controller.Kd", nq)
    metric = _gain(r, m["metric"], "controller.metric", nq) if "metric" in m else None
    step = r.number(m["step"], "controller.step", ge=MIN_STEP, what="a step size alpha",
                    fix=f"choose alpha between {MIN_STEP:g} and 2, e.g. 0.5") if "step" in m else None
    kp = r.number(m["Kp"], "controller.Kp", gt=0.0, what="a positive potential gain Kp",
                  fix="give Kp in the plant's energy units (N m for an arm), e.g. 1.0") if "Kp" in m else 1.0
    compensate = r.boolean(m["gravity_compensation"], "controller.gravity_compensation",
                           fix="write `gravity_compensation: true` or `false`") if "gravity_compensation" in m else False
    if kd is None or nq is None:
        raise Invalid("controller")
    return Controller(Kd=kd, metric=metric or _identity(nq), step=None if step is None else float(step),
                      Kp=float(kp), gravity_compensation=compensate)


def _compensated(r: Reader, top, dynamics) -> None:
    """u adds g(q) only where the spec gives the plant's gravity."""
    if dynamics is None or dynamics.gravity is None:
        node = top["controller"].value["gravity_compensation"]
        r.fail(node.mark, "controller.gravity_compensation",
               "gravity compensation needs the plant's gravity torque g(q), and the spec gives no `dynamics.gravity`",
               "add `dynamics:` with the links' masses and `gravity: [0, 0, -9.81]`, or remove gravity_compensation")


# -- dynamics ---------------------------------------------------------------------------------

#: Keys of one rigid body; a chain's link also has its joint's motor.
BODY_KEYS = ("mass", "com", "inertia")
MOTOR_KEYS = ("motor_inertia", "gear_ratio", "viscous", "consistent")


def _dynamics(r: Reader, node: Located, configuration):
    """The `dynamics:` section (docs/spec.md, "dynamics"): links of a chain, the body of se2/se3,
    or the constant mass matrix of joints measured directly."""
    kind = configuration.kind
    if kind == "joint_space":
        m = r.mapping(node, "dynamics", ["mass_matrix"])
        n = configuration.dimension
        mat = _gain(r, m["mass_matrix"], "dynamics.mass_matrix", n)
        return Dynamics(mass_matrix=mat)
    if kind == "chain":
        m = r.mapping(node, "dynamics", ["links"], ["gravity"])
        gravity = _gravity(r, m, 3)
        _one_link_per_joint(r, node, configuration)
        links = m["links"]
        r.remember(links, "dynamics.links")
        if not isinstance(links.value, dict):
            r.fail(links.mark, "dynamics.links", f"expected a mapping from joint name to its link, got a {links.kind}",
                   f"write one entry per joint, e.g. `{configuration.joints[0]}: {{mass: 1.0, com: [0, 0, 0], "
                   "inertia: [0.01, 0.01, 0.01, 0, 0, 0]}`")
        lm = r.mapping(links, "dynamics.links", configuration.joints)
        bodies, bad = [], False
        for j in configuration.joints:
            try:
                bodies.append(_body(r, lm[j], f"dynamics.links.{j}", planar=False, motor=True))
            except Invalid:
                bad = True
        if bad:
            raise Invalid("dynamics.links")
        return Dynamics(bodies=tuple(bodies), gravity=gravity)
    m = r.mapping(node, "dynamics", ["body"], ["gravity"])
    planar = kind == "se2"
    gravity = _gravity(r, m, 2 if planar else 3)
    return Dynamics(bodies=(_body(r, m["body"], "dynamics.body", planar=planar, motor=False),), gravity=gravity)


def _gravity(r: Reader, m: dict, n: int):
    if "gravity" not in m:
        return None
    g = [float(v) for v in r.numbers(m["gravity"], "dynamics.gravity", length=n)]
    return tuple(g + [0.0] * (3 - n))


def _one_link_per_joint(r: Reader, node: Located, chain) -> None:
    """A link is the body between two joints: each joint must move one transform, one per entry."""
    seen: dict[str, int] = {}
    for i, t in enumerate(chain.transforms):
        if t.value.joint is None:
            continue
        if t.value.joint in seen:
            r.fail(node.mark, "dynamics", f"joint {t.value.joint!r} moves two transforms, so no one link is its own",
                   "give each joint one transform when the spec has `dynamics:`")
        others = [u.value.joint for u in chain.transforms[i + 1:chain.entry_ends[i]] if u.value.joint is not None]
        if others:
            r.fail(node.mark, "dynamics", f"joints {t.value.joint!r} and {others[0]!r} move the same transform entry",
                   "write the second joint's motion as its own elementary transform")
        seen[t.value.joint] = i


def _body(r: Reader, node: Located, path: str, planar: bool, motor: bool):
    """One rigid body: mass > 0 (a chain's link may be massless: 0), centre of mass, inertia
    about it, positive definite (positive semi-definite for a massless link) and within the
    triangle inequality of principal moments, unless ``consistent: false``."""
    m = r.mapping(node, path, BODY_KEYS, MOTOR_KEYS if motor else ())
    mass = r.number(m["mass"], f"{path}.mass", **({"ge": 0.0} if motor else {"gt": 0.0}), what="a mass [kg]",
                    fix="give the mass in kg" + (" (0 for a massless link)" if motor else ", greater than 0"))
    com = [float(v) for v in r.numbers(m["com"], f"{path}.com", length=2 if planar else 3)]
    if planar:
        izz = r.number(m["inertia"], f"{path}.inertia", gt=0.0, what="the inertia Izz about the centre of mass [kg m^2]",
                       fix="give the planar body's moment of inertia about its centre of mass, e.g. 0.01")
        return RigidBody(float(mass), (com[0], com[1], 0.0), (0.0, 0.0, float(izz), 0.0, 0.0, 0.0))
    inertia = tuple(float(v) for v in r.numbers(m["inertia"], f"{path}.inertia", length=6))
    consistent = r.boolean(m["consistent"], f"{path}.consistent", fix="write `consistent: false` to accept an "
                           "identified tensor that breaks the triangle inequality") if "consistent" in m else True
    ixx, iyy, izz, ixy, iyz, ixz = inertia
    tensor = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    moments = exact.eigenvalues_symmetric(tensor)
    # with mass: three positive moments; massless: none negative (decided exactly, so an
    # ill-conditioned but definite tensor such as a thin rod's passes on every machine)
    definite = exact.is_positive_definite(tensor, semi=mass == 0)
    if mass > 0 or any(v != 0.0 for v in inertia):
        if not definite:
            r.fail(m["inertia"].mark, f"{path}.inertia",
                   f"the inertia tensor is not positive definite: principal moments {_moments(moments)}",
                   "give [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] about the centre of mass; a rigid body with mass has three "
                   "positive principal moments (a thin rod's smallest is tiny, not 0)")
        if consistent:
            a, b, c = sorted(moments)
            if a + b < c * (1 - 1e-9):
                r.fail(m["inertia"].mark, f"{path}.inertia",
                       f"the principal moments {_moments(moments)} break the triangle inequality "
                       f"({a:.6g} + {b:.6g} < {c:.6g}): no rigid body has this inertia",
                       "correct the tensor, or, for identified parameters known not to be physically consistent, "
                       "add `consistent: false` to accept them")
    if mass == 0.0 and any(v != 0.0 for v in com):
        r.fail(m["com"].mark, f"{path}.com", "a massless link has no centre of mass",
               "give the link its mass, or write com: [0, 0, 0]")
    out = {"motor_inertia": 0.0, "gear_ratio": 1.0, "viscous": 0.0}
    for key in ("motor_inertia", "viscous"):
        if key in m:
            out[key] = float(r.number(m[key], f"{path}.{key}", ge=0.0, what="a non-negative number",
                                      fix="give the motor's rotor inertia [kg m^2] or viscous friction [N m s/rad]"))
    if "gear_ratio" in m:
        ratio = r.number(m["gear_ratio"], f"{path}.gear_ratio", what="a gear ratio")
        if ratio == 0:
            r.fail(m["gear_ratio"].mark, f"{path}.gear_ratio", "a gear ratio of 0 connects no motor",
                   "give the ratio of motor to joint speed (its sign is the motor's direction), e.g. 62.6")
        out["gear_ratio"] = float(ratio)
    return RigidBody(float(mass), (com[0], com[1], com[2]), inertia, consistent=consistent, **out)


def _moments(moments) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in moments) + "]"


def _gain(r: Reader, node: Located, path: str, n: int | None):
    """A positive scalar, a positive vector (diagonal) or a symmetric positive definite matrix."""
    if n is None:
        return None
    if not isinstance(node.value, list):
        g = r.number(node, path, gt=0.0, what="a positive gain")
        return tuple(tuple(float(g) if i == j else 0.0 for j in range(n)) for i in range(n))
    kinds = [isinstance(item.value, list) for item in node.value]
    if kinds and 0 < sum(kinds) < len(kinds):
        # a matrix is all rows, a diagonal all numbers: point at the entries that are neither
        rows_win = sum(kinds) * 2 > len(kinds)
        for i, is_row in enumerate(kinds):
            if is_row != rows_win:
                r.note(node.value[i].mark, f"{path}[{i}]",
                       f"expected {'a row of numbers' if rows_win else 'a number'} like the other entries "
                       f"({'a matrix written as rows' if rows_win else 'the diagonal of the gain'}), got a "
                       f"{node.value[i].kind}", "write every entry the same way: all numbers, or all rows")
        raise Invalid(path)
    if node.value and isinstance(node.value[0].value, list):
        rows = r.matrix(node, path, n, n)
        if any(rows[i][j] != rows[j][i] for i in range(n) for j in range(i)):
            r.fail(node.mark, path, "expected a symmetric matrix", "make the matrix equal to its transpose")
        if not exact.is_positive_definite(rows):
            r.fail(node.mark, path, f"expected a positive definite matrix, smallest eigenvalue "
                   f"{exact.eigenvalues_symmetric(rows)[0]:.3g}",
                   "use positive diagonal gains or a matrix with positive eigenvalues")
        return tuple(tuple(float(v) for v in row) for row in rows)
    diag = r.numbers(node, path, length=n, gt=0.0)
    return tuple(tuple(float(diag[i]) if i == j else 0.0 for j in range(n)) for i in range(n))
