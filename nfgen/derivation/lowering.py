"""Lowering one function to a kernel: named intermediates (y = c(q), z = g(y), the collar gaps,
...) stay atoms, one common-subexpression elimination runs over their definitions and all
guards and outputs, and each temporary is placed just before the first step that needs it, so
nothing is computed before the guard that makes it well defined (no 1/depth before depth > 0
has been checked).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.derivation.ir import (
    FunctionDef,
    Guard,
    Kernel,
    Let,
    Store,
    free_symbols,
    mapped_step,
    renamed_step,
    step_exprs,
)
from nfgen.derivation.op_count import count_ops
from nfgen.errors import DerivationError
from nfgen.printing.powers import printed_as_product
from nfgen.symbolic import powers_in

#: Operations at most in an intermediate's expansion in the inputs that `lower` matches against
#: (what a long expansion matches is matched as written too).  The committed specs, the test
#: specs (tests/specs: the three-joint box-torus, two PUMA variants) and the box-torus curve of
#: benchmarks/codegen_scaling.py generate the same bytes with 50 as with 200 and 4000; 50 builds
#: a third fewer expansions (0.1-0.2 s of the committed specs' generation); 20 changes the PUMA's.
MAX_EXPANSION = 50


def levels_of(layers) -> list:
    """The layers split further so that no intermediate uses one of its own level.

    A layer may define r and then y = A r / r_3; CSE of one level defines its temporaries before
    its intermediates, so an intermediate used within its own level would be read before it is
    written.  Level of b = 1 + the highest level of the intermediates (of the layer) it uses."""
    out = []
    for layer in layers:
        level: dict[sp.Symbol, int] = {}
        for sym, expr in layer:
            level[sym] = 1 + max((level[s] for s in free_symbols(expr) if s in level), default=-1)
        for k in range(max(level.values(), default=-1) + 1):
            out.append(tuple((sym, expr) for sym, expr in layer if level[sym] == k))
    return out


def hoist_power_bases(steps: list) -> tuple[list, set]:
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
        out.append(mapped_step(step, visit))
    return out, set(hoisted.values())


def renumber(steps, temporaries) -> list:
    """Temporaries renamed t0, t1, ... in the order they are computed (for a reader of the code)."""
    names = iter(sp.numbered_symbols("t", real=True))
    rename: dict = {}
    for s in steps:              # (a family may define one temporary in two places: `after_own_guards`)
        if isinstance(s, Let) and s.symbol in temporaries and s.symbol not in rename:
            rename[s.symbol] = next(names)
    memo: dict = {}
    return [renamed_step(s, rename, memo) for s in steps]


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
    copies: frozenset = frozenset()    # symbols of ``given`` defined as another symbol or a number


_EMPTY = _Layers((), {}, {}, {}, {}, frozenset(), 0, {}, {})


#: (levels of a prefix) -> _Layers; cleared by `clear_layer_cache` (each derivation starts anew)
_LAYER_CACHE: dict[tuple, _Layers] = {}


def clear_layer_cache() -> None:
    _LAYER_CACHE.clear()


def _define(definitions, expanded, patterns, size, powers, sym, expr, written=None, given=frozenset()) -> None:
    definitions.append((sym, expr))
    if sym in given:
        # a symbol another member reads as an input (`_apart`): an atom, like an input, and never
        # matched, so no expression of that member is read as this definition's value
        expanded[sym], size[sym] = sym, 0
        return
    # the expansion in the inputs, while it stays small: along a long chain it would grow
    # without bound (a frame of 20 joints expanded in q), and such an intermediate is only
    # matched as written; so is a clamp (Min/Max), whose expansion SymPy would evaluate by
    # comparing its expanded arguments (a tenth of a second per clamp of a measured pose)
    estimate = count_ops(expr) + sum(size.get(s, 0) for s in free_symbols(expr))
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


def lowered_layers(levels: tuple, given: frozenset = frozenset()) -> _Layers:
    """Each layer of named intermediates CSE'd on its own, in order (see `lower`), from the
    longest prefix of ``levels`` already lowered.  A symbol of ``given`` (one that another member
    of a family reads as an input) is always defined, never an alias, and never matched
    (`_define`)."""
    if not levels:
        return _EMPTY
    if (levels, given) in _LAYER_CACHE:
        return _LAYER_CACHE[levels, given]
    state = lowered_layers(levels[:-1], given)
    definitions, alias = list(state.definitions), dict(state.alias)
    expanded, patterns, size = dict(state.expanded), dict(state.patterns), dict(state.size)
    powers = dict(state.powers)
    temporaries = set(state.cse_temporaries)
    temps = _Temporaries(state.next_temporary)
    named = dict(state.named)
    copies = set(state.copies)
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
        if (expr.is_Symbol or expr.is_number) and sym not in given:
            alias[sym] = expr
        else:
            if expr.is_Symbol or expr.is_number:
                copies.add(sym)
            pending.append((sym, expr))
    replacements, reduced = sp.cse([e for _, e in pending], symbols=temps, order="canonical")
    for t, e in replacements:
        temporaries.add(t)
        _define(definitions, expanded, patterns, size, powers, t, e)
    for (sym, written), e in zip(pending, reduced):
        if e.is_Symbol and sym not in given:
            alias[sym] = e
        else:
            if e.is_Symbol:
                copies.add(sym)
            _define(definitions, expanded, patterns, size, powers, sym, e, written, given)
    out = _Layers(tuple(definitions), alias, expanded, patterns, size, frozenset(temporaries), temps.next, named,
                  powers, frozenset(copies))
    _LAYER_CACHE[levels, given] = out
    return out


def reduced_groups(bindings, checks, outputs, given=frozenset()):
    """The definitions (the layers' and this function's CSE temporaries, in order), the CSE
    temporaries among them, and the groups to place: one per check ("guard", its error, its
    conditions) and one per output ("store", its name, its entries), each CSE-reduced."""
    state = lowered_layers(tuple(levels_of(bindings)), given)
    cse_temporaries, definitions = set(state.cse_temporaries), list(state.definitions)
    alias, patterns, powers = state.alias, state.patterns, state.powers   # read only from here on
    temps = _Temporaries(state.next_temporary)

    def prepare(expr: sp.Expr) -> sp.Expr:
        return _match_powers(expr.xreplace(alias).xreplace(patterns), powers, patterns)

    groups: list[tuple[str, str, list[sp.Expr]]] = []
    for check in checks:
        groups.append(("guard", check.error, [prepare(c) for c in check.conditions]))
    for arg, exprs in outputs:
        groups.append(("store", arg.name, [prepare(e) for e in exprs]))
    replacements, reduced = sp.cse([e for _, _, exprs in groups for e in exprs], symbols=temps, order="canonical")
    for t, e in replacements:           # nothing is prepared after these: no patterns to record
        cse_temporaries.add(t)
        definitions.append((t, e))
    out, pos = [], 0
    for what, label, exprs in groups:
        out.append((what, label, reduced[pos:pos + len(exprs)]))
        pos += len(exprs)
    return definitions, cse_temporaries, out


def _always_holds(condition: sp.Expr) -> bool:
    """A guard's condition that is a positive number: it drops out of the guard."""
    return bool(condition.is_number and float(condition) > 0)


def operations(steps) -> int:
    """The operations of a kernel's steps (`op_count` remembers each expression's count)."""
    return int(sum(count_ops(e) for s in steps for e in step_exprs(s)))


def place(name: str, definitions, groups) -> tuple[list, list[int]]:
    """The steps of ``groups`` in order, each definition placed just before the first group that
    needs it (directly or through another), so nothing is computed before the guards ahead of
    its first use; definitions no group needs are left out.  Returns the steps and, for each
    guard and store among them, the index of its group (a guard whose conditions all hold drops
    out)."""
    stage = {sym: len(groups) for sym, _ in definitions}
    for g, (_, _, exprs) in enumerate(groups):
        for e in exprs:
            for s in free_symbols(e):
                if s in stage:
                    stage[s] = min(stage[s], g)
    for sym, expr in reversed(definitions):
        if stage[sym] < len(groups):
            for s in free_symbols(expr):
                if s in stage:
                    stage[s] = min(stage[s], stage[sym])
    at: dict[int, list] = {}
    for sym, expr in definitions:
        at.setdefault(stage[sym], []).append(Let(sym, expr))
    steps: list[Let | Guard | Store] = []
    origins: list[int] = []
    for g, (what, label, part) in enumerate(groups):
        steps.extend(at.get(g, ()))
        if what == "guard":
            conds = tuple(c for c in part if not _always_holds(c))
            if any(c.is_number for c in conds):
                raise DerivationError(f"{name}: a condition of its domain is never satisfied ({conds}): the "
                                      "function would fail everywhere")
            if conds:
                steps.append(Guard(conds, label))
                origins.append(g)
        else:
            steps.extend(Store(label, i, e) for i, e in enumerate(part))
            origins.extend([g] * len(part))
    return steps, origins


def _kernel(fn: FunctionDef, steps: list, temporaries: set) -> Kernel:
    """The kernel of ``fn`` from its placed steps: repeated power bases hoisted, operations
    counted, temporaries renumbered."""
    steps, hoisted = hoist_power_bases(steps)
    # counted before the renaming, which changes no count: most steps are then the definitions
    # of the shared layers, already counted
    ops = operations(steps)
    steps = renumber(steps, temporaries | hoisted)
    return Kernel(fn.name, fn.doc, fn.inputs, tuple(arg for arg, _ in fn.outputs), tuple(steps), fn.returns_bool,
                  ops, fn.public)


def lower(fn: FunctionDef) -> Kernel:
    """Lower ``fn`` to a kernel (see the module doc).

    Each layer of named intermediates is CSE'd on its own, in order, and later expressions have
    every subexpression that an earlier layer computed replaced by its symbol.  So y = c(q), the
    collar gaps and the guards built on them are computed by the same operations in every
    kernel: near the boundary of D, `in_domain` and `nf_gradient` round alike and agree.
    """
    definitions, temporaries, groups = reduced_groups(fn.bindings, fn.checks, fn.outputs)
    return _kernel(fn, place(fn.name, definitions, groups)[0], temporaries)
