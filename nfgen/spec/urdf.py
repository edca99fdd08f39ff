"""Reading a URDF robot description (issue 33): the serial chain between two links, written as
the `chain` kind's elementary transforms, with its joint limits and its links' inertials.

The file is read with the standard library's expat parser, which gives every element's line for
the error messages: no DOCTYPE and so no entity is accepted (an entity bomb is refused before
it is expanded), the size is capped, xacro macros are refused (run xacro first).  Each joint on
the chain from ``base`` to ``tip`` becomes its origin -- ``trans_x/y/z`` of xyz, then
``rot_z``/``rot_y``/``rot_x`` of the fixed-axis rpy, as URDF composes R = Rz(yaw) Ry(pitch)
Rx(roll) -- and, if it moves, one elementary transform of its joint variable about or along its
axis.  Each elementary transform is its own spec entry, so the frame at the end of a joint's
entry is the URDF frame of its child link, the frame its inertial is written in
(docs/spec.md, `dynamics`).  Angles within `SNAP` of a multiple of pi/2 (URDFs write
1.57079632679) become that multiple exactly, each snap recorded.

The links' inertials are lumped along fixed joints into the link of the moving joint above
them, with exact arithmetic (mpmath, one rounding per printed number, as `nfgen.exact`).
"""

from __future__ import annotations

import hashlib
import math
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

from nfgen.errors import Diagnostic, SpecError
from nfgen.spec.source import read_file
from nfgen.spec.urdf_inertia import lumped_links

#: Bytes of URDF read at most (the UR5's is 12 kB, a humanoid's a few hundred kB).
MAX_BYTES = 4_000_000
#: Elements at most.
MAX_ELEMENTS = 100_000
#: An angle or an axis component this close to a multiple of pi/2 (or to 0, +-1) is snapped to it.
SNAP = 1e-9
JOINT_TYPES = ("fixed", "revolute", "continuous", "prismatic")
AXES = "xyz"


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    column: int
    children: list["Element"] = field(default_factory=list)

    def first(self, tag: str) -> "Element | None":
        return next((c for c in self.children if c.tag == tag), None)


@dataclass(frozen=True)
class Origin:
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Inertial:
    mass: float
    origin: Origin
    inertia: tuple[tuple[float, ...], ...]      # 3x3, about the centre of mass, in the origin's axes


@dataclass(frozen=True)
class Link:
    name: str
    line: int
    inertial: Inertial | None


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: Origin
    axis: tuple[float, float, float]
    limit: tuple[float, float] | None
    line: int


@dataclass(frozen=True)
class Robot:
    file: str
    name: str
    links: dict[str, Link]
    joints: dict[str, Joint]
    sha256: str


@dataclass(frozen=True)
class Snap:
    joint: str
    what: str          # e.g. "origin rpy[0]", "axis[2]"
    read: float
    exact: str         # e.g. "pi/2", "-1"

    def as_dict(self) -> dict:
        return {"joint": self.joint, "what": self.what, "read": self.read, "as": self.exact}


@dataclass(frozen=True)
class ChainOfRobot:
    """A chain of the robot as plain spec data: joint names, transforms (``{"rot_z": "q"}``,
    ``{"trans_x": 0.1}``, one per entry), limits and lumped link inertials keyed by joint."""

    joints: list[str]
    transforms: list[dict]
    limits: dict[str, list[float]]
    links: dict[str, dict]
    snaps: list[Snap]


class _Refusal(Exception):
    def __init__(self, line: int, column: int, where: str, message: str, fix: str):
        super().__init__(message)
        self.line, self.column, self.where, self.message, self.fix = line, column, where, message, fix


def _refuse(element: Element | None, where: str, message: str, fix: str):
    raise _Refusal(element.line if element else 1, element.column if element else 1, where, message, fix)


# -- the XML ------------------------------------------------------------------------------------

def _parse(data: bytes) -> Element:
    parser = xml.parsers.expat.ParserCreate()
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[Element] = []
    roots: list[Element] = []
    count = [0]

    def here() -> tuple[int, int]:
        return parser.CurrentLineNumber, parser.CurrentColumnNumber + 1

    def doctype(*_):
        line, column = here()
        raise _Refusal(line, column, "<!DOCTYPE>", "a DOCTYPE (entities are never expanded here)",
                       "delete the DOCTYPE and write the values the entities stood for")

    def start(tag, attrs):
        line, column = here()
        count[0] += 1
        if count[0] > MAX_ELEMENTS:
            raise _Refusal(line, column, f"<{tag}>", f"more than {MAX_ELEMENTS} elements", "a robot needs far fewer")
        if tag.startswith("xacro:") or any(k.startswith("xacro:") or "${" in v for k, v in attrs.items()):
            raise _Refusal(line, column, f"<{tag}>", "a xacro macro file, not a URDF",
                           "expand it first: `xacro arm.urdf.xacro > arm.urdf`, and name the .urdf in the spec")
        element = Element(tag, dict(attrs), line, column)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    def end(tag):
        stack.pop()

    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = doctype
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as exc:
        raise _Refusal(exc.lineno, exc.offset + 1, "", f"not well-formed XML ({xml.parsers.expat.errors.messages[exc.code]})",
                       "fix the XML at this position") from None
    if not roots or roots[0].tag != "robot":
        _refuse(roots[0] if roots else None, "", "the root element is not <robot>", "give a URDF file")
    return roots[0]


def _numbers(element: Element, key: str, n: int, where: str, default=None) -> tuple[float, ...]:
    text = element.attrs.get(key)
    if text is None:
        if default is None:
            _refuse(element, where, f"<{element.tag}> has no `{key}`", f"write {key}=\"...\" with {n} numbers")
        return default
    parts = text.replace(",", " ").split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        _refuse(element, where, f"{key}=\"{text}\" is not {n} numbers", f"write {n} numbers separated by spaces")
    if len(values) != n:
        _refuse(element, where, f"{key}=\"{text}\" has {len(values)} numbers, expected {n}",
                f"write {n} numbers separated by spaces")
    if not all(math.isfinite(v) and abs(v) <= 1e6 for v in values):
        _refuse(element, where, f"{key}=\"{text}\" is not finite (or beyond 1e6)", "write finite numbers in SI units")
    return values


def _origin(element: Element | None, where: str) -> Origin:
    if element is None:
        return Origin()
    return Origin(_numbers(element, "xyz", 3, where, (0.0, 0.0, 0.0)), _numbers(element, "rpy", 3, where, (0.0, 0.0, 0.0)))


def _name(element: Element, what: str) -> str:
    name = element.attrs.get("name")
    if not name:
        _refuse(element, f"<{what}>", f"a <{what}> without a name", f"give the {what} a name=\"...\"")
    return name


def _inertial(element: Element | None, where: str) -> Inertial | None:
    if element is None:
        return None
    mass_element, inertia_element = element.first("mass"), element.first("inertia")
    if mass_element is None:
        _refuse(element, where, "an <inertial> without <mass>", "give <mass value=\"...\"/> (kg)")
    mass, = _numbers(mass_element, "value", 1, where)
    if mass < 0:
        _refuse(mass_element, where, f"a negative mass {mass}", "give the mass in kg, >= 0")
    values = {}
    for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        values[key] = _numbers(inertia_element, key, 1, where, (0.0,))[0] if inertia_element is not None else 0.0
    v = values
    inertia = ((v["ixx"], v["ixy"], v["ixz"]), (v["ixy"], v["iyy"], v["iyz"]), (v["ixz"], v["iyz"], v["izz"]))
    return Inertial(mass, _origin(element.first("origin"), where), inertia)


def read_robot(path: Path) -> Robot:
    """The links and joints of a URDF file; SpecError (file:line) on anything nfgen cannot read."""
    file = str(path)
    data = read_file(path, MAX_BYTES, "the URDF, relative to the spec (`configuration.file`)",
                     "strip meshes and other robots out of it")
    if path.suffix == ".xacro":
        raise SpecError([Diagnostic(file, 1, 1, "", "a xacro file, not a URDF",
                                    "expand it first: `xacro arm.urdf.xacro > arm.urdf`")])
    try:
        root = _parse(data)
        links, joints = {}, {}
        for element in root.children:
            if element.tag == "link":
                name = _name(element, "link")
                if name in links:
                    _refuse(element, f"<link name={name!r}>", f"a second link named {name!r}", "give each link its own name")
                links[name] = Link(name, element.line, _inertial(element.first("inertial"), f"<link name={name!r}>"))
            elif element.tag == "joint":
                joint = _joint(element)
                if joint.name in joints:
                    _refuse(element, f"<joint name={joint.name!r}>", f"a second joint named {joint.name!r}",
                            "give each joint its own name")
                joints[joint.name] = joint
    except _Refusal as exc:
        raise SpecError([Diagnostic(file, exc.line, exc.column, exc.where, exc.message, exc.fix)]) from None
    return Robot(file, root.attrs.get("name", ""), links, joints, hashlib.sha256(data).hexdigest())


def _joint(element: Element) -> Joint:
    name = _name(element, "joint")
    where = f"<joint name={name!r}>"
    kind = element.attrs.get("type")
    if kind not in JOINT_TYPES:
        _refuse(element, where, f"joint type {kind!r} is not one nfgen reads", f"use one of {', '.join(JOINT_TYPES)}")
    if element.first("mimic") is not None:
        _refuse(element.first("mimic"), where, "a mimic joint (its angle follows another joint's)",
                "remove <mimic> and give the joint its own coordinate, or end the chain before it")
    ends = []
    for tag in ("parent", "child"):
        e = element.first(tag)
        if e is None or not e.attrs.get("link"):
            _refuse(e or element, where, f"the joint has no <{tag} link=\"...\"/>", f"name its {tag} link")
        ends.append(e.attrs["link"])
    axis = (1.0, 0.0, 0.0)
    if kind != "fixed" and element.first("axis") is not None:
        axis = _numbers(element.first("axis"), "xyz", 3, where)
        if not any(axis):
            _refuse(element.first("axis"), where, "the joint's axis is zero", "give a unit axis such as xyz=\"0 0 1\"")
    limit = None
    if kind in ("revolute", "prismatic") and element.first("limit") is not None:
        e = element.first("limit")
        lower, = _numbers(e, "lower", 1, where, (0.0,))
        upper, = _numbers(e, "upper", 1, where, (0.0,))
        if not lower < upper:
            _refuse(e, where, f"the limits [{lower}, {upper}] are empty", "give lower < upper")
        limit = (lower, upper)
    return Joint(name, kind, ends[0], ends[1], _origin(element.first("origin"), where), axis, limit, element.line)


# -- the chain ----------------------------------------------------------------------------------

def chain_of(robot: Robot, base: str, tip: str, limits_from_urdf: bool, spec_file: str, mark) -> ChainOfRobot:
    """The chain from link ``base`` to link ``tip`` (each must exist; tip below base)."""
    def fail(message, fix, line=None, where=""):
        if line is None:
            raise SpecError([Diagnostic(spec_file, mark.line, mark.column, "configuration", message, fix)])
        raise SpecError([Diagnostic(robot.file, line, 1, where, message, fix)])

    for which, link in (("base", base), ("tip", tip)):
        if link not in robot.links:
            import difflib
            close = difflib.get_close_matches(link, list(robot.links), n=1)
            fail(f"configuration.{which}: no link {link!r} in {robot.file}",
                 (f"did you mean {close[0]!r}? " if close else "") + f"links: {', '.join(list(robot.links)[:12])}")
    parent_joint: dict[str, Joint] = {}
    for joint in robot.joints.values():
        for end in (joint.parent, joint.child):
            if end not in robot.links:
                fail(f"joint {joint.name!r} names the link {end!r}, which the file does not define",
                     "define the link or correct the name", joint.line, f"<joint name={joint.name!r}>")
        if joint.child in parent_joint:
            other = parent_joint[joint.child]
            fail(f"link {joint.child!r} is the child of two joints, {other.name!r} and {joint.name!r} (a closed chain)",
                 "nfgen reads serial chains: remove one of the joints", joint.line, f"<joint name={joint.name!r}>")
        parent_joint[joint.child] = joint
    path, link, seen = [], tip, {tip}
    while link != base:
        joint = parent_joint.get(link)
        if joint is None:
            fail(f"the links {base!r} and {tip!r} are not on one chain: going up from {tip!r} ends at {link!r}",
                 f"choose a base above {tip!r} (the root here is {link!r})")
        path.append(joint)
        link = joint.parent
        if link in seen:
            fail(f"the joints form a cycle through link {link!r}", "a URDF is a tree: remove the joint that closes it",
                 joint.line, f"<joint name={joint.name!r}>")
        seen.add(link)
    path.reverse()
    if not any(j.type != "fixed" for j in path):
        fail(f"no joint moves between {base!r} and {tip!r}", "choose links with the arm's joints between them")
    snaps: list[Snap] = []
    transforms: list[dict] = []
    joints, limits = [], {}
    for joint in path:
        transforms += _origin_transforms(joint, snaps)
        if joint.type == "fixed":
            continue
        axis, sign = _axis(joint, snaps, robot.file)
        kind = ("rot_" if joint.type in ("revolute", "continuous") else "trans_") + axis
        transforms.append({kind: joint.name if sign > 0 else f"-{joint.name}"})
        joints.append(joint.name)
        if limits_from_urdf and joint.limit is not None:
            limits[joint.name] = list(joint.limit)      # of the URDF's coordinate, whatever the axis' sign
    links = lumped_links(robot, path)
    return ChainOfRobot(joints, transforms, limits, links, snaps)


def _snapped_angle(value: float, joint: str, what: str, snaps: list[Snap]) -> float:
    quarter = round(value / (math.pi / 2))
    exact = quarter * math.pi / 2
    if value != exact and abs(value - exact) <= SNAP:
        snaps.append(Snap(joint, what, value, _quarter_name(quarter)))
        return exact
    return value


def _quarter_name(quarter: int) -> str:
    if quarter == 0:
        return "0"
    half, odd = divmod(quarter, 2)
    if odd:
        return f"{'-' if quarter < 0 else ''}{abs(quarter) if abs(quarter) != 1 else ''}pi/2"
    return f"{'-' if half < 0 else ''}{abs(half) if abs(half) != 1 else ''}pi"


def _origin_transforms(joint: Joint, snaps: list[Snap]) -> list[dict]:
    out = [{f"trans_{a}": v} for a, v in zip(AXES, joint.origin.xyz) if v != 0.0]
    roll, pitch, yaw = (_snapped_angle(v, joint.name, f"origin rpy[{i}]", snaps) for i, v in enumerate(joint.origin.rpy))
    out += [{f"rot_{a}": v} for a, v in (("z", yaw), ("y", pitch), ("x", roll)) if v != 0.0]
    return out


def _axis(joint: Joint, snaps: list[Snap], file: str) -> tuple[str, int]:
    scale = math.sqrt(sum(a * a for a in joint.axis))
    unit = [a / scale for a in joint.axis]
    big = [i for i, a in enumerate(unit) if abs(abs(a) - 1.0) <= SNAP]
    small = [i for i, a in enumerate(unit) if abs(a) <= SNAP]
    if len(big) != 1 or len(small) != 2:
        raise SpecError([Diagnostic(file, joint.line, 1, f"<joint name={joint.name!r}>",
                                    f"the axis {list(joint.axis)} is not along x, y or z",
                                    "turn the joint's <origin> (and its child's frame) so that the axis is along z; "
                                    "nfgen's chain moves about or along a frame axis")])
    i = big[0]
    for k in small:
        if joint.axis[k] != 0.0:
            snaps.append(Snap(joint.name, f"axis[{k}]", joint.axis[k], "0"))
    return AXES[i], (1 if unit[i] > 0 else -1)
