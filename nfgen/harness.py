"""Loading and calling generated code: the harness shared by the tests, `benchmarks/` and the CLI.

``load_python`` imports a generated module from its file, ``compile_shared`` builds generated C
into a shared library with the warning flags the contract promises, ``CModule`` calls it through
ctypes with the shapes of the manifest, and ``sample_domain`` draws configurations of D.
"""

from __future__ import annotations

import ctypes
import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np

from nfgen import processes

#: The flags the generated C must compile under without a diagnostic (docs/contract.md).
C_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")


def load_python(path: Path, name: str | None = None):
    """The generated Python module at ``path``, imported under ``name`` (default: its stem + _gen)."""
    spec = importlib.util.spec_from_file_location(name or Path(path).stem + "_gen", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class CompileError(RuntimeError):
    """The C compiler refused a file or printed a diagnostic."""


def compile_shared(c_file: Path, out_dir: Path, flags=(), compiler: str = "gcc") -> Path:
    """``c_file`` built into a shared library in ``out_dir`` (-O2 and ``flags``); any diagnostic
    is a CompileError (the generated code must be warning-free)."""
    c_file, out_dir = Path(c_file), Path(out_dir)
    lib = out_dir / f"lib{c_file.stem}_{abs(hash((compiler, tuple(flags)))) % 10**8}.so"
    cmd = [compiler, *C_FLAGS, "-O2", "-fPIC", "-shared", *flags, "-o", str(lib), str(c_file), "-lm"]
    result = processes.run(cmd, capture_output=True, text=True)
    if result.returncode != 0 or result.stderr:
        raise CompileError(f"{' '.join(cmd)}\n{result.stderr}")
    return lib


class CModule:
    """The generated C of one spec, called through ctypes with the manifest's shapes."""

    def __init__(self, lib: Path, manifest: dict):
        self.lib = ctypes.CDLL(str(lib))
        self.name = manifest["name"]
        self.functions = {f["name"]: f for f in manifest["functions"]}
        self.errors = manifest["errors"]

    def call(self, fn: str, *inputs):
        """(return code, outputs) of NAME_fn; outputs is None for a function returning a truth value."""
        f = self.functions[fn]
        c_fn = getattr(self.lib, f"{self.name}_{fn}")
        c_fn.restype = ctypes.c_int
        args, keep = [], []
        for (_, shape), value in zip(f["inputs"], inputs):
            a = np.ascontiguousarray(np.asarray(value, dtype=float).reshape(shape))
            keep.append(a)
            args.append(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        if f["outputs"] == [["inside", []]]:
            return c_fn(*args), None
        outs = []
        for _, shape in f["outputs"]:
            o = np.full(shape, 12345.0)
            outs.append(o)
            args.append(o.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        rc = c_fn(*args)
        out = outs[0]
        return rc, (float(out[0]) if list(out.shape) == [1] else out)


def manifest_of(directory: Path) -> dict:
    """The manifest (NAME.json) of a directory of generated files."""
    (path,) = Path(directory).glob("*.json")
    return json.loads(path.read_text())


def have(tool: str) -> bool:
    return shutil.which(tool) is not None


def sample_domain(module, n: int, rng: np.random.Generator, scale) -> np.ndarray:
    """n points of D drawn around the goal (Gaussian of the given scale, rejected outside D)."""
    points = []
    goal = np.asarray(module.Q_GOAL, dtype=float)
    tries = 0
    while len(points) < n:
        tries += 1
        if tries > 10000 * n:
            raise RuntimeError(f"could not sample {n} points of D around q* at scale {scale}")
        q = goal + rng.normal(size=goal.size) * scale
        if module.in_domain(q):
            points.append(q)
    return np.array(points)


def near_and_far(module, n: int, rng: np.random.Generator) -> np.ndarray:
    """n configurations around the goal, half near it (most in D) and half drawn wide (many
    outside D, where implementations must fail alike)."""
    goal = np.asarray(module.Q_GOAL, dtype=float)
    scale = 0.15 * np.maximum(1.0, np.abs(goal))
    return np.vstack([goal + rng.normal(size=(n // 2, goal.size)) * scale * 0.5,
                      goal + rng.normal(size=(n - n // 2, goal.size)) * scale * 4.0])


def raw_image(py, y) -> np.ndarray:
    """What a distorted camera measures for the ideal image y of a generated module: y through
    the lens of the module's own constants (an input maker for tests and benchmarks, not a
    reference: tests/test_lens.py holds the lens to OpenCV's); y itself for an ideal pinhole."""
    y = np.asarray(y, dtype=float)
    if not hasattr(py, "undistort_points"):
        return y
    from nfgen.lens.ideal_box import distort_pixels

    k = py._LENS_COEFFICIENTS
    u, v = distort_pixels("equidistant" if len(k) == 4 else "rational_polynomial", k, py._LENS_CAMERA, y[0::2], y[1::2])
    out = np.empty(len(y))
    out[0::2], out[1::2] = u, v
    return out


def through_inverse_camera_map(function: dict) -> bool:
    """Whether a manifest function goes through the iterative c^-1 (it is pose_from_image or
    calls it): its results agree between implementations only to where Levenberg-Marquardt stops."""
    return function["name"] == "pose_from_image" or "pose_from_image" in function.get("calls", {}).get("composites", ())


def agree(expected, got, tol: float = 1e-12, whole: bool = False) -> bool:
    """The same NaN pattern (and truth value, for a predicate) and, elsewhere, |got - expected| <=
    tol * max(1, |expected|) entry by entry, or with ``whole`` tol * max(1, max |expected|) (the
    scale of the whole result, for a pose whose tiny entries carry no relative accuracy)."""
    if isinstance(expected, (bool, np.bool_)) or isinstance(got, (bool, np.bool_)):
        return bool(expected) == bool(got)
    a, b = np.atleast_1d(np.asarray(expected, dtype=float)), np.atleast_1d(np.asarray(got, dtype=float))
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    ok = ~np.isnan(a)
    if not np.any(ok):
        return True
    scale = max(1.0, float(np.max(np.abs(a[ok])))) if whole else np.maximum(1.0, np.abs(a[ok]))
    return bool(np.all(np.abs(a[ok] - b[ok]) <= tol * scale))
