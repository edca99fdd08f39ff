"""`configuration: {kind: urdf, file, base, tip, limits, tool}` (issue 33): the URDF's chain between
two links, read by `nfgen.spec.urdf` and written into the spec tree as the `chain` kind it is --
joints, transforms (then `tool`, constant transforms after the tip: a tag on the flange), limits
-- and, with `dynamics: {links: from-urdf}`, its links' inertials.
Everything after this point (validation, geometry, derivation, the manifest) sees a chain.

The tree keeps the spec's positions: a mistake the chain's own checks find in what the URDF
said is reported at the spec's `configuration.file` line, and one inside the URDF at its line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from nfgen.spec.reader import Reader
from nfgen.spec.source import Located, Mark
from nfgen.spec.urdf import chain_of, read_robot

FROM_URDF = "from-urdf"
#: What `dynamics.per_joint` may add to a link read from the URDF (a URDF holds no drive data).
PER_JOINT = ("motor_inertia", "gear_ratio", "viscous", "consistent")


@dataclass(frozen=True)
class RobotSource:
    """What the spec read from outside itself, for the spec's hash and the manifest."""

    file: str                  # as the spec names it, relative to the spec
    sha256: str
    base: str
    tip: str
    snaps: tuple

    def as_dict(self) -> dict:
        return {"file": self.file, "sha256": self.sha256, "base": self.base, "tip": self.tip,
                "snaps": [s.as_dict() for s in self.snaps]}


def is_urdf(tree: Located) -> bool:
    if not isinstance(tree.value, dict) or "configuration" not in tree.value:
        return False
    node = tree.value["configuration"]
    return isinstance(node.value, dict) and "kind" in node.value and node.value["kind"].value == "urdf"


def expand_urdf(r: Reader, tree: Located, spec_file: str) -> tuple[Located, RobotSource]:
    """The spec tree with its `urdf` configuration written as a `chain` (and `links: from-urdf`
    filled in); SpecError for the URDF's own mistakes."""
    node = tree.value["configuration"]
    m = r.mapping(node, "configuration", ["kind", "file", "base", "tip"], ["limits", "tool"])
    name = r.string(m["file"], "configuration.file", max_length=400)
    base = r.string(m["base"], "configuration.base")
    tip = r.string(m["tip"], "configuration.tip")
    limits_node = m.get("limits")
    from_urdf = limits_node is not None and limits_node.value == FROM_URDF
    path = Path(spec_file).parent / name
    if not path.exists():
        r.fail(m["file"].mark, "configuration.file", f"no such URDF file {path}",
               "give the URDF's path relative to the spec's directory")
    robot = read_robot(path)
    chain = chain_of(robot, base, tip, from_urdf, spec_file, m["file"].mark)
    mark = m["file"].mark
    configuration = {"kind": "chain", "joints": chain.joints, "transforms": chain.transforms}
    if from_urdf:
        configuration["limits"] = chain.limits
    new = dict(tree.value)
    new["configuration"] = _located(configuration, mark)
    if "tool" in m:             # constant transforms after the tip: a tag or a tool mounted on the flange
        if not isinstance(m["tool"].value, list):
            r.fail(m["tool"].mark, "configuration.tool", "expected a list of elementary transforms",
                   "write e.g. `tool: [{trans_z: 0.01}, {rot_x: 3.141592653589793}]`")
        new["configuration"].value["transforms"].value.extend(m["tool"].value)
    if limits_node is not None and not from_urdf:
        new["configuration"].value["limits"] = limits_node
        new["configuration"].key_marks["limits"] = node.key_marks.get("limits", mark)
    dynamics = tree.value.get("dynamics")
    if dynamics is not None and isinstance(dynamics.value, dict) and "links" in dynamics.value \
            and dynamics.value["links"].value == FROM_URDF:
        links = _located(chain.links, dynamics.value["links"].mark)
        extra = dynamics.value.get("per_joint")
        if extra is not None:
            for joint, keys in r.mapping(extra, "dynamics.per_joint", [], chain.joints).items():
                for key, value in r.mapping(keys, f"dynamics.per_joint.{joint}", [], PER_JOINT).items():
                    links.value[joint].value[key] = value
                    links.value[joint].key_marks[key] = keys.key_marks[key]
        rest = {k: v for k, v in dynamics.value.items() if k != "per_joint"}
        new["dynamics"] = Located({**rest, "links": links}, dynamics.mark, dict(dynamics.key_marks))
    source = RobotSource(name, robot.sha256, base, tip, tuple(chain.snaps))
    return Located(new, tree.mark, dict(tree.key_marks)), source


def _located(value, mark: Mark) -> Located:
    if isinstance(value, dict):
        return Located({k: _located(v, mark) for k, v in value.items()}, mark, {k: mark for k in value})
    if isinstance(value, list):
        return Located([_located(v, mark) for v in value], mark)
    return Located(value, mark)
