"""The kernel IR: the straight-line programs the derivation hands to the printers.

A kernel is a list of steps: `Let` binds a temporary, `Guard` requires conditions (each
``expr > 0``) and names the error returned otherwise, `Store` writes one output element.  A
`FunctionDef` is what the derivation asks for (its inputs, named intermediates, checks and
outputs); `lowering.lower` turns one into a `Kernel`, `family.lower_family` several into a
`Family`.  The error codes of generated functions live here, with the helpers that read and
rewrite steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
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
    "DEGENERATE_IMAGE": (6, "the image determines no pose: points coincide or are collinear, or lie behind the camera"),
    "UNDISTORT": (8, "a raw pixel could not be undistorted: the iteration did not converge, or the point lies beyond "
                     "where the lens model is one-to-one (far outside the sensor)"),
}


#: A status of position_step that is not an error (its output is a usable command).
RECOVERED = 7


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
    bindings: tuple[tuple[tuple[sp.Symbol, sp.Expr], ...], ...]   # layers of named intermediates
    checks: tuple[Check, ...]
    outputs: tuple[tuple[Arg, tuple[sp.Expr, ...]], ...]
    returns_bool: bool = False
    public: bool = True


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
    public: bool = True
    family: str | None = None      # the `Family` whose C function computes it (None: its own)


@lru_cache(maxsize=1 << 16)
def free_symbols(expr: sp.Expr) -> frozenset:
    """expr.free_symbols, remembered: every kernel of a spec splits the same layers into levels and
    stages the same shared definitions (SymPy walks the expression each time it is asked)."""
    return frozenset(expr.free_symbols)


def step_exprs(step) -> tuple:
    """The expressions a step is computed from: a guard's conditions, a definition's or a store's
    expression."""
    return step.conditions if isinstance(step, Guard) else (step.expr,)


def step_reads(step) -> frozenset:
    """The symbols a step reads (each expression's remembered by `free_symbols`)."""
    exprs = step_exprs(step)
    return free_symbols(exprs[0]) if len(exprs) == 1 else frozenset().union(*map(free_symbols, exprs))


def mapped_step(step, f, symbol=None):
    """``step`` with ``f`` applied to each of its expressions (and ``symbol`` to a `Let`'s own)."""
    if isinstance(step, Let):
        return Let(symbol(step.symbol) if symbol else step.symbol, f(step.expr))
    if isinstance(step, Guard):
        return Guard(tuple(f(c) for c in step.conditions), step.error)
    return Store(step.output, step.index, f(step.expr))


def renamed_expr(expr: sp.Expr, rename: dict, memo: dict) -> sp.Expr:
    """``expr`` with its symbols renamed one to one, rebuilt without evaluating: a renaming
    changes no value and no structure, only the order SymPy would sort a sum's or product's
    arguments in, which the printers sort for themselves (a Min or Max is rebuilt unevaluated,
    which sorts its arguments); re-evaluating every node (SymPy's flatten and its assumption
    queries) took 0.1-0.3 s of the PUMA's 2.9 s derivation.  Where evaluation would rewrite a
    renamed argument (cos(r1 - r2) as cos(r2 - r1)) the text may differ, never the value; the
    committed specs' kernels, whose functions read named intermediates and temporaries, print
    byte for byte as before (tests/test_printing_kernel.py holds the Buehler arm's to it)."""
    if expr.is_Atom:
        return rename.get(expr, expr) if expr.is_Symbol else expr
    if expr in memo:
        return memo[expr]
    args = tuple(renamed_expr(a, rename, memo) for a in expr.args)
    if args == expr.args:
        out = expr
    elif expr.is_Add or expr.is_Mul:
        out = expr._from_args(args, expr.is_commutative)
    elif expr.is_Pow or isinstance(expr, (sp.Function, sp.core.function.Application, sp.Min, sp.Max)):
        out = expr.func(*args, evaluate=False)
    else:
        out = expr.func(*args)
    memo[expr] = out
    return out


def renamed_step(step, rename: dict, memo: dict):
    """``step`` with its symbols (and a `Let`'s own) renamed by `renamed_expr`."""
    return mapped_step(step, lambda e: renamed_expr(e, rename, memo), lambda s: rename.get(s, s))
