"""Kernels: the straight-line programs the derivation hands to the printers.

A kernel is a list of steps: `Let` binds a temporary, `Guard` requires conditions (each
``expr > 0``) and names the error returned otherwise, `Store` writes one output element.
`lower` builds one from a `FunctionDef` with a single common-subexpression elimination over
all guards and outputs, then places each temporary just before the first step that needs it,
so nothing is computed before the guard that makes it well defined (no 1/depth before
depth > 0 has been checked).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import prod

import sympy as sp

#: Error codes of generated functions; 0 is success.  The C header and the Python module
#: both define them as NAME_ERR_<key> / ERR_<key>.
ERRORS = {
    "NONFINITE": (1, "an input is NaN or infinite"),
    "NOT_VISIBLE": (2, "q is outside the visible set V (a feature behind the camera, out of view or occluded)"),
    "OUTSIDE_DOMAIN": (3, "the point is outside the safe set D = c^-1(I_rho), or y outside I_rho"),
    "OUTSIDE_MODEL": (4, "z is outside the interior of the model space Z"),
    "NUMERIC": (5, "a result overflowed to a non-finite value"),
}


@dataclass(frozen=True)
class Arg:
    name: str
    shape: tuple[int, ...]
    symbols: tuple[sp.Symbol, ...] = ()

    @property
    def size(self) -> int:
        return prod(self.shape) if self.shape else 1


@dataclass(frozen=True)
class Check:
    conditions: tuple[sp.Expr, ...]
    error: str


@dataclass(frozen=True)
class FunctionDef:
    """A generated function before lowering: inputs, guards in order, outputs as expressions."""

    name: str
    doc: str
    inputs: tuple[Arg, ...]
    checks: tuple[Check, ...]
    outputs: tuple[tuple[Arg, tuple[sp.Expr, ...]], ...]
    returns_bool: bool = False


@dataclass(frozen=True)
class Let:
    symbol: sp.Symbol
    expr: sp.Expr


@dataclass(frozen=True)
class Guard:
    conditions: tuple[sp.Expr, ...]
    error: str


@dataclass(frozen=True)
class Store:
    output: str
    index: int
    expr: sp.Expr


@dataclass(frozen=True)
class Kernel:
    name: str
    doc: str
    inputs: tuple[Arg, ...]
    outputs: tuple[Arg, ...]
    steps: tuple[Let | Guard | Store, ...]
    returns_bool: bool
    ops: int = field(default=0)


def lower(fn: FunctionDef) -> Kernel:
    """CSE over every guard and output of ``fn``; temporaries placed lazily (see module doc)."""
    groups: list[tuple[str, object, list[sp.Expr]]] = []
    for check in fn.checks:
        groups.append(("guard", check.error, list(check.conditions)))
    for arg, exprs in fn.outputs:
        groups.append(("store", arg.name, list(exprs)))
    flat = [e for _, _, exprs in groups for e in exprs]
    temps = sp.numbered_symbols("t", real=True)
    replacements, reduced = sp.cse(flat, symbols=temps, order="canonical")

    # stage of a temporary = index of the first group that needs it (directly or through another)
    defined = {sym: i for i, (sym, _) in enumerate(replacements)}
    stage = {sym: len(groups) for sym in defined}
    pos = 0
    for g, (_, _, exprs) in enumerate(groups):
        for e in reduced[pos:pos + len(exprs)]:
            for s in e.free_symbols:
                if s in stage:
                    stage[s] = min(stage[s], g)
        pos += len(exprs)
    for sym, expr in reversed(replacements):
        for s in expr.free_symbols:
            if s in stage:
                stage[s] = min(stage[s], stage[sym])

    steps: list[Let | Guard | Store] = []
    pos = 0
    for g, (what, label, exprs) in enumerate(groups):
        steps.extend(Let(sym, expr) for sym, expr in replacements if stage[sym] == g)
        part = reduced[pos:pos + len(exprs)]
        pos += len(exprs)
        if what == "guard":
            conds = tuple(c for c in part if not (c.is_number and float(c) > 0))
            if any(c.is_number for c in conds):
                raise ValueError(f"{fn.name}: a domain condition is never satisfied: {conds}")
            if conds:
                steps.append(Guard(conds, label))
        else:
            steps.extend(Store(label, i, e) for i, e in enumerate(part))
    ops = sum(sp.count_ops(s.expr) if not isinstance(s, Guard) else sum(sp.count_ops(c) for c in s.conditions)
              for s in steps)
    return Kernel(fn.name, fn.doc, fn.inputs, tuple(arg for arg, _ in fn.outputs), tuple(steps), fn.returns_bool, int(ops))
