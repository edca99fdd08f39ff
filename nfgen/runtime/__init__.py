"""Hand-written numerics, as plain source files the targets paste in verbatim (CasADi's model).

One file per routine and target, named alike: ``c/NAME.c``, ``python/NAME.py`` (scalar numpy)
and ``python_batch/NAME.py`` (stacked rows).  The Python files are modules that import and lint
on their own: their first line declares what they call (``# requires: a b``), and what follows
the line `PYTHON_MARKER` is pasted into a generated module, the root first and then what it
requires, in the order each lists (`python_order`); above the marker they import the routines
they call and the names a generated module defines (`python.standalone`).

Each C routine is a file `c/NAME.c` whose first line declares the routines it calls
(``/* requires: a b */``) and which names everything through the placeholders ``nfr_`` (the
routine prefix, replaced by the spec's name), ``NFR_OK`` / ``NFR_ERR_<KEY>`` (the return codes
of the generated header) and ``NFR_<SETTING>`` (a constant of `settings.POSE`).  ``paste``
resolves the requirements, dependencies first, and substitutes; a placeholder left over is an
error at generation, never at C compile time.  The files compile on their own (see
tests/test_runtime.py, which unit-tests them against numpy).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from nfgen.runtime.settings import POSE, PoseSettings

#: The C sources, read as package data (a wheel ships them: pyproject's package-data).
C_DIR = resources.files("nfgen.runtime") / "c"
_REQUIRES = re.compile(r"/\* requires:([a-z0-9_ ]*)\*/\n")
_TOKEN = re.compile(r"\bNFR_[A-Z0-9_]+\b")


@dataclass(frozen=True)
class Routine:
    """One runtime routine: its name, the routines it calls and its C text (placeholders kept)."""

    name: str
    requires: tuple[str, ...]
    text: str


@lru_cache(maxsize=None)
def routines() -> dict[str, Routine]:
    out = {}
    for path in sorted((p for p in C_DIR.iterdir() if p.name.endswith(".c")), key=lambda p: p.name):
        text = path.read_text(encoding="ascii")
        match = _REQUIRES.match(text)
        if match is None:
            raise RuntimeError(f"{path}: the first line must be /* requires: ... */")
        name = path.name[:-2]
        out[name] = Routine(name, tuple(match.group(1).split()), text[match.end():])
    if not out:
        raise RuntimeError(f"no runtime C sources in {C_DIR}: the package is incomplete (reinstall nfgen)")
    for r in out.values():
        for dep in r.requires:
            if dep not in out:
                raise RuntimeError(f"runtime routine {r.name} requires {dep}, which has no file {C_DIR / (dep + '.c')}")
    return out


def closure(names) -> list[str]:
    """``names`` and everything they require, each after what it requires (then by name)."""
    table, order, seen = routines(), [], set()

    def visit(name, path=()):
        if name in seen:
            return
        if name not in table:
            raise KeyError(f"no runtime routine {name!r} (known: {', '.join(sorted(table))})")
        if name in path:
            raise RuntimeError(f"runtime routines require each other in a cycle: {' -> '.join(path + (name,))}")
        for dep in sorted(table[name].requires):
            visit(dep, path + (name,))
        seen.add(name)
        order.append(name)

    for name in sorted(names):
        visit(name)
    return order


def substitute(text: str, prefix: str, codes: dict[str, str], settings: PoseSettings = POSE) -> str:
    """``text`` with nfr_ -> PREFIX_, NFR_OK / NFR_ERR_* -> ``codes`` and NFR_<SETTING> -> its value."""
    tokens = {**settings.tokens(), **codes}

    def replace(match):
        token = match.group(0)
        if token not in tokens:
            raise KeyError(f"runtime placeholder {token} has no value (settings: {', '.join(sorted(settings.tokens()))})")
        return tokens[token]

    return _TOKEN.sub(replace, re.sub(r"\bnfr_", f"{prefix}_", text))


def paste(names, prefix: str, codes: dict[str, str], settings: PoseSettings = POSE) -> str:
    """The C text of the routines ``names`` need, in dependency order, substituted."""
    table = routines()
    return "\n".join(substitute(table[n].text, prefix, codes, settings) for n in closure(names))


#: The line after which a Python runtime file is pasted into generated modules.
PYTHON_MARKER = "# -- pasted into generated modules from here --\n"
_PY_REQUIRES = re.compile(r"# requires:([a-z0-9_ ]*)\n")


@lru_cache(maxsize=None)
def python_routines(folder: str) -> dict[str, Routine]:
    """The Python routines of ``folder`` (`python` or `python_batch`): name -> Routine, the text
    being what follows `PYTHON_MARKER`."""
    out = {}
    directory = resources.files("nfgen.runtime") / folder
    for path in sorted((p for p in directory.iterdir() if p.name.endswith(".py")), key=lambda p: p.name):
        if path.name in ("__init__.py", "standalone.py"):
            continue
        text = path.read_text(encoding="utf-8")
        match = _PY_REQUIRES.match(text)
        if match is None or PYTHON_MARKER not in text:
            raise RuntimeError(f"{path}: a runtime file starts with '# requires: ...' and has the line {PYTHON_MARKER!r}")
        out[path.name[:-3]] = Routine(path.name[:-3], tuple(match.group(1).split()),
                                      text.split(PYTHON_MARKER, 1)[1].lstrip("\n"))
    for r in out.values():
        for dep in r.requires:
            if dep not in out:
                raise RuntimeError(f"runtime routine {folder}/{r.name} requires {dep}, which has no file")
    return out


def python_order(names, folder: str, done=frozenset()) -> list[str]:
    """``names`` that have a Python form in ``folder``, then what they require, breadth first in
    the order each file lists them, without those in ``done`` (pasted already)."""
    table, order, seen = python_routines(folder), [], set(done)
    queue = [n for n in names if n in table]
    while queue:
        name = queue.pop(0)
        if name in seen:
            continue
        seen.add(name)
        order.append(name)
        queue.extend(table[name].requires)
    return order


def paste_python(names, folder: str = "python", settings: PoseSettings = POSE) -> str:
    """The text of the Python routines ``names``, as `python_order` gives them, two blank lines
    apart, with the settings tokens NFR_<SETTING> replaced by their values as in C (the committed
    routines read the settings from the module's constants instead, `_COINCIDENT` and the like)."""
    table, tokens = python_routines(folder), settings.tokens()

    def replace(match):
        if match.group(0) not in tokens:
            raise KeyError(f"runtime placeholder {match.group(0)} has no value in Python "
                           f"(settings: {', '.join(sorted(tokens))})")
        return tokens[match.group(0)]

    return "\n\n".join(_TOKEN.sub(replace, table[n].text.rstrip("\n") + "\n") for n in names)


def python_routine(folder: str, name: str):
    """The runtime routine ``name`` of ``folder`` as a Python function (its file imports on its
    own): where nfgen computes with the very code the generated modules paste (the ideal image
    box of `nfgen.lens` undistorts with the python-batch `undistort_*`)."""
    import importlib

    if name not in python_routines(folder):
        raise KeyError(f"no Python runtime routine {name!r} in {folder}")
    return getattr(importlib.import_module(f"nfgen.runtime.{folder}.{name}"), f"_{name}")


__all__ = ["PYTHON_MARKER", "python_routine", "POSE", "PoseSettings", "Routine", "closure", "paste", "paste_python", "python_order",
           "python_routines", "routines", "substitute"]
