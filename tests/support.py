"""Helpers shared by the tests: load generated Python, compile and call generated C."""

from __future__ import annotations

import ctypes
import math
import os

import numpy as np
import pytest

from pathlib import Path

from nfgen.harness import (  # noqa: F401  (re-exported to the tests)
    C_FLAGS, CModule, compile_shared, have, load_python, manifest_of, raw_image, sample_domain)
from nfgen.simulate.truth import (  # noqa: F401  (the independent kinematics, re-exported)
    DH, camera_from_world, chain_world_pose, elementary as _elementary, rotation, spec_value, transform_entries)

ROOT = Path(__file__).resolve().parents[1]
#: Every committed spec: what `nfgen check`, the golden, packaging and reproducibility tests hold.
ALL_SPECS = sorted((ROOT / "specs").glob("*.yaml"))
#: Specs a test proves equal to another to 1e-12, function by function (tests/test_urdf.py: the
#: URDF PUMA is the DH PUMA); the suite-wide numeric tests run their twin only.
TWINS = {"puma560_urdf": "puma560"}
#: The robots' tag variants (issue 34): their parent's chain with a calibrated camera and a marker.
#: Every path of their code is one of spatial_tag's (the lens) or their parent's (the chain), which
#: the suite-wide tests run; tests/test_tag_variants.py holds each to the truth model and OpenCV.
VARIANTS = {"puma560_tag": "puma560_urdf", "ur5_eye_to_hand_tag": "ur5_eye_to_hand",
            "ur5_eye_in_hand_tag": "ur5_eye_in_hand"}
SPECS = [p for p in ALL_SPECS if p.stem not in TWINS and p.stem not in VARIANTS]
GCC_FLAGS = list(C_FLAGS)
#: A test that needs clang runs where it is installed: the README's test command works on a machine
#: without it.  CI's .ci/run installs it and sets NFGEN_REQUIRE_CLANG, so there a missing clang
#: fails these tests rather than skipping them.
NEEDS_CLANG = pytest.mark.skipif(not have("clang") and not os.environ.get("NFGEN_REQUIRE_CLANG"),
                                 reason="clang is not installed (.ci/run installs it)")


def doubles_around(v: float, steps: int) -> list[float]:
    """v and the ``steps`` doubles on each side of it, ascending."""
    below, above = [], []
    lo = hi = float(v)
    for _ in range(steps):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
        below.append(lo)
        above.append(hi)
    return below[::-1] + [float(v)] + above


def without_dynamics(text: str) -> str:
    """A spec's YAML without its `dynamics:` section and gravity compensation: the base of variants
    that change the kinematics (a link per joint no longer holds); `Kd: critical`, which needs the
    plant, becomes K_d = 1."""
    import re
    text = re.sub(r"^dynamics:\n(?:(?:[ #].*)?\n)*", "", text, flags=re.M)
    text = re.sub(r"^  Kd: critical.*\n", "  Kd: 1.0\n", text, flags=re.M)
    return re.sub(r"^  gravity_compensation:.*\n", "", text, flags=re.M)


def is_predicate(f: dict) -> bool:
    """A manifest entry of a function returning a truth value (in_domain, in_safe_set)."""
    return f["outputs"] == [["inside", []]]


def success_codes(manifest: dict, name: str) -> set[int]:
    """The return codes with which a C function delivers a usable output: 0, and for safe_control
    its statuses (SAFE_*: a finite command from a recovery law, not an error)."""
    if name != "safe_control":
        return {0}
    return {0} | {v for k, v in manifest.get("statuses", {}).items() if k.startswith("SAFE_")}


def wrap(x):
    """Angles into (-pi, pi]."""
    return np.arctan2(np.sin(x), np.cos(x))


def valid_input(py, name, q, rng):
    """An input of the given name that belongs with the configuration q of D."""
    if name == "q":
        return q
    if name == "qdot":
        return rng.normal(size=q.size)
    if name in ("y", "y_raw"):
        return raw_image(py, py.camera_map(q))
    if name == "z":
        return py.model_map(q)
    if name == "H":
        return py.model_to_pose(py.model_map(q)).ravel()
    raise AssertionError(name)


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


def urdf_with_full_angles(path, directory) -> "Path":
    """A copy of a URDF with its 12-digit pi/2 and pi (1.57079632679, 3.14159265359) written to the
    last bit, so that Pinocchio reads the robot nfgen's snapping makes of them (5e-12 rad apart
    otherwise).  The copy's path."""
    import re

    full = {"1.57079632679": repr(math.pi / 2), "3.14159265359": repr(math.pi)}
    text = re.sub(r"(?<![\d.])(1\.57079632679|3\.14159265359)(?!\d)", lambda m: full[m.group(1)],
                  Path(path).read_text())
    copy = Path(directory) / Path(path).name
    copy.write_text(text)
    return copy
