"""Kernels: the straight-line programs the derivation hands to the printers.

A kernel is a list of steps: `Let` binds a temporary, `Guard` requires conditions (each
``expr > 0``) and names the error returned otherwise, `Store` writes one output element.
`lower` builds one from a `FunctionDef`: its named intermediates (y = c(q), z = g(y), the
collar gaps, ...) stay atoms, one common-subexpression elimination runs over their definitions
and all guards and outputs, and each temporary is placed just before the first step that needs
it, so nothing is computed before the guard that makes it well defined (no 1/depth before
depth > 0 has been checked).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from math import prod

import sympy as sp

from nfgen.derivation.op_count import count_ops
from nfgen.errors import DerivationError
from nfgen.printing.powers import printed_as_product
from nfgen.symbolic import powers_in

#: Error codes of generated functions; 0 is success.  The C header and the Python module
#: both define them as NAME_ERR_<key> / ERR_<key>.
ERRORS = {
    "NONFINITE": (1, "an input is NaN or infinite"),
    "NOT_VISIBLE": (2, "q is outside the visible set V (a feature behind the camera, out of view or occluded)"),
    "OUTSIDE_DOMAIN": (3, "the point is outside the safe set D = c^-1(I_rho), or y outside I_rho"),
    "OUTSIDE_MODEL": (4, "z is outside the interior of the model space Z"),
    "NUMERIC": (5, "a result overflowed to a non-finite value"),
    "DEGENERATE_IMAGE": (6, "the image determines no pose: points coincide or are collinear, or lie behind the camera"),
}


#: Operations at most in an intermediate's expansion in the inputs that `lower` matches against
#: (what a long expansion matches is matched as written too).  The committed specs, the test
#: specs (tests/specs: the three-joint box-torus, two PUMA variants) and the box-torus curve of
#: benchmarks/codegen_scaling.py generate the same bytes with 50 as with 200 and 4000; 50 builds
#: a third fewer expansions (0.1-0.2 s of the committed specs' generation); 20 changes the PUMA's.
MAX_EXPANSION = 50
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


@lru_cache(maxsize=1 << 16)
def _free_symbols(expr: sp.Expr) -> frozenset:
    """expr.free_symbols, remembered: every kernel of a spec splits the same layers into levels and
    stages the same shared definitions (SymPy walks the expression each time it is asked)."""
    return frozenset(expr.free_symbols)


def _levels(layers) -> list:
    """The layers split further so that no intermediate uses one of its own level.

    A layer may define r and then y = A r / r_3; CSE of one level defines its temporaries before
    its intermediates, so an intermediate used within its own level would be read before it is
    written.  Level of b = 1 + the highest level of the intermediates (of the layer) it uses."""
    out = []
    for layer in layers:
        level: dict[sp.Symbol, int] = {}
        for sym, expr in layer:
            level[sym] = 1 + max((level[s] for s in _free_symbols(expr) if s in level), default=-1)
        for k in range(max(level.values(), default=-1) + 1):
            out.append(tuple((sym, expr) for sym, expr in layer if level[sym] == k))
    return out


def _hoist_power_bases(steps: list) -> tuple[list, set]:
    """A base that a power repeats (sin(a)*sin(a)) becomes a temporary computed once, just before
    the first step that uses it."""
    names = sp.numbered_symbols("p", real=True)
    hoisted: dict[sp.Expr, sp.Symbol] = {}
    out = []

    def visit(expr):
        if not isinstance(expr, sp.Basic) or expr.is_Atom:
            return expr
        args = [visit(a) for a in expr.args]
        expr = expr.func(*args) if args != list(expr.args) else expr
        if printed_as_product(expr):   # the printers' rule, asked of them
            if expr.base not in hoisted:
                hoisted[expr.base] = next(names)
                out.append(Let(hoisted[expr.base], expr.base))
            return sp.Pow(hoisted[expr.base], expr.exp)
        return expr

    for step in steps:
        if isinstance(step, Let):
            out.append(Let(step.symbol, visit(step.expr)))
        elif isinstance(step, Guard):
            out.append(Guard(tuple(visit(c) for c in step.conditions), step.error))
        else:
            out.append(Store(step.output, step.index, visit(step.expr)))
    return out, set(hoisted.values())


def _renamed(expr: sp.Expr, rename: dict, memo: dict) -> sp.Expr:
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
    args = tuple(_renamed(a, rename, memo) for a in expr.args)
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


def _renumber(steps, temporaries) -> list:
    """Temporaries renamed t0, t1, ... in the order they are computed (for a reader of the code)."""
    names = iter(sp.numbered_symbols("t", real=True))
    rename = {s.symbol: next(names) for s in steps if isinstance(s, Let) and s.symbol in temporaries}
    memo: dict = {}
    out = []
    for s in steps:
        if isinstance(s, Let):
            out.append(Let(rename.get(s.symbol, s.symbol), _renamed(s.expr, rename, memo)))
        elif isinstance(s, Guard):
            out.append(Guard(tuple(_renamed(c, rename, memo) for c in s.conditions), s.error))
        else:
            out.append(Store(s.output, s.index, _renamed(s.expr, rename, memo)))
    return out


@dataclass(frozen=True)
class _Layers:
    """The state of `lower` after a prefix of layers: what every kernel built on those layers
    starts from (a chain's layers are shared by a dozen kernels; they are lowered once)."""

    definitions: tuple
    alias: dict
    expanded: dict
    patterns: dict
    size: dict
    cse_temporaries: frozenset
    next_temporary: int
    named: dict         # each named intermediate as its layer wrote it
    powers: dict        # base -> ((exponent, symbol), ...): the symbols that are a power of a base


_EMPTY = _Layers((), {}, {}, {}, {}, frozenset(), 0, {}, {})
#: (levels of a prefix) -> _Layers; cleared by `clear_layer_cache` (each derivation starts anew)
_LAYER_CACHE: dict[tuple, _Layers] = {}


def clear_layer_cache() -> None:
    _LAYER_CACHE.clear()


def _define(definitions, expanded, patterns, size, powers, sym, expr, written=None) -> None:
    definitions.append((sym, expr))
    # the expansion in the inputs, while it stays small: along a long chain it would grow
    # without bound (a frame of 20 joints expanded in q), and such an intermediate is only
    # matched as written; so is a clamp (Min/Max), whose expansion SymPy would evaluate by
    # comparing its expanded arguments (a tenth of a second per clamp of a measured pose)
    estimate = count_ops(expr) + sum(size.get(s, 0) for s in expr.free_symbols)
    if estimate <= MAX_EXPANSION and not expr.has(sp.Min, sp.Max):
        full = expr.xreplace(expanded)
        size[sym] = estimate
    else:
        full = sym
        size[sym] = 0
    expanded[sym] = full
    # match later uses as written (in earlier intermediates), as defined (in the temporaries of its
    # layer's CSE) and fully expanded (in inputs)
    for form in dict.fromkeys((written, expr, full)):      # each distinct form once, in this order
        if form is not None and not form.is_Atom:
            patterns.setdefault(form, sym)
            if form.is_Pow and form.exp.is_Rational:
                powers[form.base] = powers.get(form.base, ()) + ((form.exp, sym),)


def _match_powers(expr: sp.Expr, powers: dict, patterns: dict) -> sp.Expr:
    """Every power b^e whose base an intermediate s = b^r already raises, with e = k r for an
    integer k, as s^k: 1/sqrt(x) is 1/T where T = sqrt(x) is named, and 1/T^2 is t^2 where t = 1/T
    (`xreplace` matches whole subexpressions only; a power so made is matched against ``patterns``
    again), so a square root or reciprocal that a layer named is not computed again."""
    if not powers:
        return expr
    targets = [p for p in powers_in(expr) if p.base in powers and p.exp.is_Rational]
    if not targets:
        return expr

    def rewritten(e):
        for r, s in powers[e.base]:
            k = e.exp / r
            # never a division where b^e has none (b^(3/2) from s = b^(-1/2)), and an integer
            # power of b stays one (b^2 is cheaper than s^4 from s = sqrt(b))
            if k.is_Integer and (k > 0 or e.exp < 0) and (r.is_Integer or not e.exp.is_Integer):
                power = s if k == 1 else s ** k
                return patterns.get(power, power)
        return e

    if not any(t.base.has(*targets) for t in targets):
        # no such power inside another's base (the usual case): one substitution, which rebuilds
        # only the paths to them
        return expr.xreplace({t: rewritten(t) for t in targets})

    def walk(e):
        if e.is_Atom:
            return e
        args = tuple(walk(a) for a in e.args)
        if args != e.args:
            e = e.func(*args)
        if e.is_Pow and e.base in powers and e.exp.is_Rational:
            return rewritten(e)
        return e

    return walk(expr)


class _Temporaries:
    """t0, t1, ... from ``start``, counting how many were taken (CSE skips names its expressions
    already hold, so it may take more than it defines)."""

    def __init__(self, start: int):
        self.next = start

    def __iter__(self):
        return self

    def __next__(self) -> sp.Symbol:
        self.next += 1
        return sp.Symbol(f"t{self.next - 1}", real=True)


def _lowered_layers(levels: tuple) -> _Layers:
    """Each layer of named intermediates CSE'd on its own, in order (see `lower`), from the
    longest prefix of ``levels`` already lowered."""
    if not levels:
        return _EMPTY
    if levels in _LAYER_CACHE:
        return _LAYER_CACHE[levels]
    state = _lowered_layers(levels[:-1])
    definitions, alias = list(state.definitions), dict(state.alias)
    expanded, patterns, size = dict(state.expanded), dict(state.patterns), dict(state.size)
    powers = dict(state.powers)
    temporaries = set(state.cse_temporaries)
    temps = _Temporaries(state.next_temporary)
    named = dict(state.named)
    pending = []
    for sym, expr in levels[-1]:
        if sym in named:
            # two stages name the same intermediate (a chain's world frames, read by the pose and
            # by the plant): it is defined once, where it was first named
            if named[sym] != expr:
                raise DerivationError(f"{sym} is named twice with different definitions")
            continue
        named[sym] = expr
        expr = _match_powers(expr.xreplace(alias).xreplace(patterns), powers, patterns)
        if expr.is_Symbol or expr.is_number:
            alias[sym] = expr
        else:
            pending.append((sym, expr))
    replacements, reduced = sp.cse([e for _, e in pending], symbols=temps, order="canonical")
    for t, e in replacements:
        temporaries.add(t)
        _define(definitions, expanded, patterns, size, powers, t, e)
    for (sym, written), e in zip(pending, reduced):
        if e.is_Symbol:
            alias[sym] = e
        else:
            _define(definitions, expanded, patterns, size, powers, sym, e, written)
    out = _Layers(tuple(definitions), alias, expanded, patterns, size, frozenset(temporaries), temps.next, named,
                  powers)
    _LAYER_CACHE[levels] = out
    return out


def lower(fn: FunctionDef) -> Kernel:
    """Lower ``fn`` to a kernel (see the module doc).

    Each layer of named intermediates is CSE'd on its own, in order, and later expressions have
    every subexpression that an earlier layer computed replaced by its symbol.  So y = c(q), the
    collar gaps and the guards built on them are computed by the same operations in every
    kernel: near the boundary of D, `in_domain` and `nf_gradient` round alike and agree.
    """
    state = _lowered_layers(tuple(_levels(fn.bindings)))
    cse_temporaries, definitions = set(state.cse_temporaries), list(state.definitions)
    alias, patterns, powers = state.alias, state.patterns, state.powers   # read only from here on
    temps = _Temporaries(state.next_temporary)

    def prepare(expr: sp.Expr) -> sp.Expr:
        return _match_powers(expr.xreplace(alias).xreplace(patterns), powers, patterns)

    groups: list[tuple[str, str, list[sp.Expr]]] = []
    for check in fn.checks:
        groups.append(("guard", check.error, [prepare(c) for c in check.conditions]))
    for arg, exprs in fn.outputs:
        groups.append(("store", arg.name, [prepare(e) for e in exprs]))
    replacements, reduced = sp.cse([e for _, _, exprs in groups for e in exprs], symbols=temps, order="canonical")
    for t, e in replacements:           # nothing is prepared after these: no patterns to record
        cse_temporaries.add(t)
        definitions.append((t, e))

    # stage of a definition = index of the first group that needs it (directly or through another)
    stage = {sym: len(groups) for sym, _ in definitions}
    pos = 0
    for g, (_, _, exprs) in enumerate(groups):
        for e in reduced[pos:pos + len(exprs)]:
            for s in e.free_symbols:
                if s in stage:
                    stage[s] = min(stage[s], g)
        pos += len(exprs)
    for sym, expr in reversed(definitions):
        for s in _free_symbols(expr):
            if s in stage:
                stage[s] = min(stage[s], stage[sym])

    steps: list[Let | Guard | Store] = []
    pos = 0
    for g, (what, label, exprs) in enumerate(groups):
        steps.extend(Let(sym, expr) for sym, expr in definitions if stage[sym] == g)
        part = reduced[pos:pos + len(exprs)]
        pos += len(exprs)
        if what == "guard":
            conds = tuple(c for c in part if not (c.is_number and float(c) > 0))
            if any(c.is_number for c in conds):
                raise DerivationError(f"{fn.name}: a condition of its domain is never satisfied ({conds}): the "
                                      "function would fail everywhere")
            if conds:
                steps.append(Guard(conds, label))
        else:
            steps.extend(Store(label, i, e) for i, e in enumerate(part))
    steps, hoisted = _hoist_power_bases(steps)
    # counted before the renaming, which changes no count: most steps are then the definitions
    # of the shared layers, already counted (`op_count` remembers each expression's count)
    ops = sum(count_ops(s.expr) if not isinstance(s, Guard) else sum(count_ops(c) for c in s.conditions)
              for s in steps)
    steps = _renumber(steps, cse_temporaries | hoisted)
    return Kernel(fn.name, fn.doc, fn.inputs, tuple(arg for arg, _ in fn.outputs), tuple(steps), fn.returns_bool,
                  int(ops), fn.public)
