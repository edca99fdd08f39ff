"""The truth model's own reading of a URDF (issue 33): the chain from `base` to `tip` with
ElementTree and numpy, apart from nfgen's reader (`nfgen.spec.urdf`), whose snapping and exact
arithmetic it does not share."""

from __future__ import annotations

import functools
import os

import numpy as np

from nfgen.simulate.frames import rotation


def _root(path: str):
    """The URDF's XML root, read once per version of the file (the truth, its plant and the
    starts all ask for it)."""
    stat = os.stat(path)
    return _parsed(path, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=8)
def _parsed(path: str, mtime_ns: int, size: int):
    import xml.etree.ElementTree as ET

    return ET.parse(path).getroot()


def urdf_chain(configuration: dict) -> tuple[list[str], list[list[tuple]]]:
    """(joint names, transform entries) of a `urdf` configuration, read from the URDF here with
    ElementTree and numpy -- apart from nfgen's own reader (`nfgen.spec.urdf`), whose snapping
    and exact arithmetic it does not share.  Each joint is one entry: its origin as a constant
    4x4 (kind "matrix"), then its motion about or along its axis.  ``configuration["path"]`` is
    the URDF's path (`problem.load_problem` resolves it against the spec's directory)."""
    root = _root(configuration["path"])
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain, link = [], configuration["tip"]
    while link != configuration["base"]:
        joint = by_child[link]
        chain.append(joint)
        link = joint.find("parent").get("link")
    joints, entries = [], []
    for joint in reversed(chain):
        origin = joint.find("origin")
        xyz = np.array((origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split(), dtype=float)
        roll, pitch, yaw = np.array((origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split(), dtype=float)
        M = np.eye(4)
        M[:3, :3] = rotation("z", yaw) @ rotation("y", pitch) @ rotation("x", roll)
        M[:3, 3] = xyz
        entry = [("matrix", None, 1.0, M)]
        if joint.get("type") != "fixed":
            axis = np.array((joint.find("axis").get("xyz") if joint.find("axis") is not None else "1 0 0").split(),
                            dtype=float)
            k = int(np.argmax(np.abs(axis)))
            entry.append((("rot_" if joint.get("type") in ("revolute", "continuous") else "trans_") + "xyz"[k],
                          joint.get("name"), float(np.sign(axis[k])), 0.0))
            joints.append(joint.get("name"))
        entries.append(entry)
    return joints, entries


def urdf_limited(configuration: dict) -> set[str]:
    """The joints of a URDF with limits (revolute or prismatic with a <limit>)."""
    return {j.get("name") for j in _root(configuration["path"]).findall("joint")
            if j.get("type") in ("revolute", "prismatic") and j.find("limit") is not None}


def chain_joints(spec: dict) -> list[str]:
    configuration = spec["configuration"]
    return urdf_chain(configuration)[0] if configuration["kind"] == "urdf" else configuration["joints"]

