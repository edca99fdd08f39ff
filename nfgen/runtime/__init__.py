"""Hand-written numerics, as plain source files the targets paste in verbatim (CasADi's model).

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


__all__ = ["POSE", "PoseSettings", "Routine", "closure", "paste", "routines", "substitute"]
