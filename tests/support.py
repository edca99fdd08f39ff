"""Helpers shared by the tests: load generated Python, compile and call generated C."""

from __future__ import annotations

import ctypes

import numpy as np

from pathlib import Path

from nfgen.harness import (  # noqa: F401  (re-exported to the tests)
    C_FLAGS, CModule, compile_shared, have, load_python, manifest_of, sample_domain)

ROOT = Path(__file__).resolve().parents[1]
SPECS = sorted((ROOT / "specs").glob("*.yaml"))
GCC_FLAGS = list(C_FLAGS)


def without_dynamics(text: str) -> str:
    """A spec's YAML without its `dynamics:` section and gravity compensation: the base of variants
    that change the kinematics (a link per joint no longer holds)."""
    import re
    text = re.sub(r"^dynamics:\n(?:(?:[ #].*)?\n)*", "", text, flags=re.M)
    return re.sub(r"^  gravity_compensation:.*\n", "", text, flags=re.M)


def is_predicate(f: dict) -> bool:
    """A manifest entry of a function returning a truth value (in_domain, in_safe_set)."""
    return f["outputs"] == [["inside", []]]


def rotation(axis: str, a: float) -> np.ndarray:
    """The 3x3 rotation about the x, y or z axis by a radians (complex where a is, for complex steps)."""
    c, s = np.cos(a), np.sin(a)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    R = np.eye(3, dtype=complex if np.iscomplexobj(a) else float)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def wrap(x):
    """Angles into (-pi, pi]."""
    return np.arctan2(np.sin(x), np.cos(x))


def camera_from_world(look_at: dict) -> np.ndarray:
    """^cH_w of a spec's `look_at: {eye, target, up}`, computed here independently of nfgen: the
    camera z-axis from eye to target, image rows growing against `up`."""
    eye, target, up = (np.array(look_at[k], dtype=float) for k in ("eye", "target", "up"))
    zc = (target - eye) / np.linalg.norm(target - eye)
    yc = -(up - up @ zc * zc)
    yc /= np.linalg.norm(yc)
    H = np.eye(4)
    H[:3, :3] = np.array([np.cross(yc, zc), yc, zc])
    H[:3, 3] = -H[:3, :3] @ eye
    return H


def valid_input(py, name, q, rng):
    """An input of the given name that belongs with the configuration q of D."""
    if name == "q":
        return q
    if name == "qdot":
        return rng.normal(size=q.size)
    if name == "y":
        return py.camera_map(q)
    if name == "z":
        return py.model_map(q)
    if name == "H":
        return py.model_to_pose(py.model_map(q)).ravel()
    raise AssertionError(name)


def _elementary(kind: str, x: float) -> np.ndarray:
    H = np.eye(4)
    if kind.startswith("trans_"):
        H["xyz".index(kind[-1]), 3] = x
        return H
    H[:3, :3] = rotation(kind[-1], x)
    return H


#: A DH row is Rz(theta) Tz(d) Tx(a) Rx(alpha) (docs/spec.md).
DH = (("rot_z", "theta"), ("trans_z", "d"), ("trans_x", "a"), ("rot_x", "alpha"))


def spec_value(v, params: dict):
    """(joint name or None, sign, constant) of a spec value: a number, a parameter or joint name,
    or '[-]name +- number', read here from the YAML independently of nfgen."""
    if isinstance(v, (int, float)):
        return None, 1.0, float(v)
    v = v.replace(" ", "")
    sign = -1.0 if v.startswith("-") else 1.0
    v = v.lstrip("-")
    name, offset = v, 0.0
    for op in ("+", "-"):
        if op in v:
            name, number = v.split(op, 1)
            offset = float(number) * (1 if op == "+" else -1)
            break
    if name in params:
        return None, 1.0, sign * params[name] + offset
    return name, sign, offset


def transform_entries(spec: dict) -> list[list[tuple]]:
    """A chain spec's transform entries (a DH row is one entry of four), each a list of
    (kind, joint or None, sign, constant)."""
    params = spec.get("parameters", {})
    out = []
    for t in spec["configuration"]["transforms"]:
        (kind, v), = t.items()
        rows = [(k, v[key]) for k, key in DH] if kind == "dh" else [(kind, v)]
        out.append([(k, *spec_value(x, params)) for k, x in rows])
    return out


def chain_world_pose(spec: dict, q) -> np.ndarray:
    """^wH_b(q) of a `chain` spec (its YAML as a dict), computed here from the transforms as
    docs/spec.md defines them, independently of nfgen."""
    joints = dict(zip(spec["configuration"]["joints"], np.asarray(q, dtype=float)))
    H = np.eye(4)
    for entry in transform_entries(spec):
        for kind, joint, sign, c in entry:
            H = H @ _elementary(kind, c if joint is None else sign * joints[joint] + c)
    return H


def project_points(spec: dict, q) -> np.ndarray:
    """The image (u_1, v_1, ..., u_N, v_N) of a chain spec's own coplanar points at q: ^cH_w from
    `look_at`, the chain's pose, A from fx, fy, cx, cy (no skew), all computed in this file."""
    cam = spec["camera"]
    H = camera_from_world(cam["extrinsics"]["look_at"]) @ chain_world_pose(spec, q)
    i = cam["intrinsics"]
    A = np.array([[i["fx"], i.get("skew", 0.0), i["cx"]], [0.0, i["fy"], i["cy"]], [0.0, 0.0, 1.0]])
    out = []
    for x, y in spec["features"]["points"]:
        p = A @ (H @ np.array([x, y, 0.0, 1.0]))[:3]
        out += [p[0] / p[2], p[1] / p[2]]
    return np.array(out)


def gradient_flow(module, q0, t_end=200.0, tol=1e-10, max_steps=20000):
    """Integrate the first-order field qdot = gradient_step(q) (12) from q0 by Heun's method with
    step control; a step that leaves D (gradient_step NaN) or errs by more than 1e-6 is retried
    at half the size.  Returns (q, phi(q), time reached, left): ``left`` is True when the flow
    pressed against dD so hard that the step fell below 1e-12 (a flow that leaves D)."""
    q = np.asarray(q0, dtype=float)
    t, h = 0.0, 1e-2
    f = np.asarray(module.gradient_step(q))
    for _ in range(max_steps):
        if module.nf(q) < tol or t >= t_end:
            break
        q1 = q + h * f
        f1 = np.asarray(module.gradient_step(q1))
        if np.all(np.isfinite(f1)):
            q2 = q + 0.5 * h * (f + f1)
            f2 = np.asarray(module.gradient_step(q2))
            err = 0.5 * h * np.max(np.abs(f1 - f))
            if np.all(np.isfinite(f2)) and err <= 1e-6 * (1 + np.max(np.abs(q))):
                q, f, t = q2, f2, t + h
                h = min(h * 1.5, 1.0)
                continue
        h *= 0.5
        if h < 1e-12:
            return q, module.nf(q), t, True
    return q, module.nf(q), t, False


def limit_terms(q, manifest):
    """beta(q) = lambda sum_j u_j^3 / (1 - u_j), u_j = max(0, (|s_j| - 1 + c_j) / c_j), of
    docs/spec.md, from the manifest's limits, gain and bands; q may be numbers or SymPy symbols
    (then max and |.| are SymPy's, which CasADi translates)."""
    import sympy as sp

    paper = manifest["paper"]
    beta = 0
    for qj, lim, c in zip(q, paper.get("limits", []), paper.get("limit_bands", [])):
        if lim is None:
            continue
        lo, hi = lim
        s = (2 * qj - lo - hi) / (hi - lo)
        symbolic = isinstance(s, sp.Basic)
        u = (sp.Max(0, (sp.Abs(s) - 1 + c) / c) if symbolic else max(0.0, (abs(s) - 1 + c) / c))
        beta = beta + paper["limit_gain"] * u ** 3 / (1 - u)
    return beta


def nf_with_limits(model_nf_value, q, manifest):
    """phi(q) = sigma(phi-bar + beta(q)) from phi~(z) = sigma(phi-bar) (37)."""
    total = model_nf_value / (1 - model_nf_value) + limit_terms(q, manifest)
    return total / (1 + total)


class CField:
    """`nf`, `gradient_step` and `in_domain` of a generated C module with the calling overhead
    cut to one ctypes call (preallocated buffers), for integrating flows in the tests."""

    def __init__(self, c: CModule, nq: int):
        self.nq = nq
        self._q = np.zeros(nq)
        self._out = np.zeros(nq)
        self._phi = np.zeros(1)
        ptr = ctypes.POINTER(ctypes.c_double)
        self._pq, self._pout, self._pphi = (a.ctypes.data_as(ptr) for a in (self._q, self._out, self._phi))
        self._step = getattr(c.lib, f"{c.name}_gradient_step")
        self._nf = getattr(c.lib, f"{c.name}_nf")
        self._in = getattr(c.lib, f"{c.name}_in_domain")

    def gradient_step(self, q):
        self._q[:] = q
        self._step(self._pq, self._pout)
        return self._out.copy()

    def nf(self, q):
        self._q[:] = q
        self._nf(self._pq, self._pphi)
        return float(self._phi[0])

    def in_domain(self, q):
        self._q[:] = q
        return bool(self._in(self._pq))
