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
import subprocess
from pathlib import Path

import numpy as np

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
    result = subprocess.run(cmd, capture_output=True, text=True)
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
