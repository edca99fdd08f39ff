"""The `parameters` section, and what the kinematic sections share: values (a number, a joint or
a parameter, with a sign and an offset), lists of elementary transforms, names (docs/spec.md,
"`parameters`")."""

from __future__ import annotations

import re

from nfgen.spec.model import Elementary, Value
from nfgen.spec.reader import MAX_MAGNITUDE, Reader
from nfgen.spec.source import Located

#: Names of nfgen's generated symbols (configuration, image, model coordinates, temporaries,
#: pose entries ...): a parameter may not look like one.
RESERVED_NAME = re.compile(r"\A(?:(?:q|qd|y|z|zm|zc|t|p|r|v|w|f|d|e|H|W|xi|frame|link|Rp)[0-9_]*[0-9]|dyn_\w*)\Z")


#: Sizes at most: the derivation's work grows with them (each transform is a product of 4x4s).
MAX_PARAMETERS = 64


MAX_TRANSFORMS = 48


ELEMENTARY = ("rot_x", "rot_y", "rot_z", "trans_x", "trans_y", "trans_z")


DH_KEYS = ("theta", "d", "a", "alpha")


_VALUE = re.compile(r"\s*(-)?\s*([A-Za-z][A-Za-z0-9_]*)\s*(?:([+-])\s*((?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?))?\s*\Z")


def read_parameters(r: Reader, node: Located) -> dict[str, float]:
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


def read_value(r: Reader, node: Located, path: str, joints: tuple[str, ...], params: dict[str, float],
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


def read_transforms(r: Reader, node: Located, path: str, joints: tuple[str, ...], params: dict[str, float],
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
            v = {k: read_value(r, m[k], f"{sub}.dh.{k}", joints, params, allow_joint) for k in DH_KEYS}
            out += [Elementary("rot_z", v["theta"]), Elementary("trans_z", v["d"]),
                    Elementary("trans_x", v["a"]), Elementary("rot_x", v["alpha"])]
        elif key in ELEMENTARY:
            out.append(Elementary(key, read_value(r, value, f"{sub}.{key}", joints, params, allow_joint)))
        else:
            import difflib
            close = difflib.get_close_matches(key, [*ELEMENTARY, "dh"], n=1)
            r.fail(item.key_marks[key], f"{sub}.{key}", "unknown transform",
                   (f"did you mean `{close[0]}`? " if close else "") + f"use one of {', '.join(ELEMENTARY)}, dh")
        if ends is not None:
            ends += [len(out)] * (len(out) - len(ends))
    return out


def read_names(r: Reader, node: Located, path: str, length: int | None = None) -> tuple[str, ...]:
    names = tuple(r.list_of(node, path, r.identifier, length=length, what="names"))
    if len(set(names)) != len(names):
        r.fail(node.mark, path, f"names must differ, got {list(names)}", "give each coordinate its own name")
    return names


def identity_matrix(n: int):
    return tuple(tuple(1.0 if i == j else 0.0 for j in range(n)) for i in range(n))
