"""Kernels: the straight-line programs the derivation hands to the printers.

A kernel is a list of steps: `Let` binds a temporary, `Guard` requires conditions (each
``expr > 0``) and names the error returned otherwise, `Store` writes one output element.
`lower` builds one from a `FunctionDef`: its named intermediates (y = c(q), z = g(y), the
collar gaps, ...) stay atoms, one common-subexpression elimination runs over their definitions
and all guards and outputs, and each temporary is placed just before the first step that needs
it, so nothing is computed before the guard that makes it well defined (no 1/depth before
depth > 0 has been checked).  `lower_family` lowers several functions together: one CSE over
all of them, each step tagged with the functions that need it (a `Family`, which the C target
prints once), and each function's own kernel from the same steps.
"""

from __future__ import annotations

import bisect
import heapq
import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from math import prod

import numpy as np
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
    family: str | None = None      # the `Family` whose C function computes it (None: its own)


@lru_cache(maxsize=1 << 16)
def _free_symbols(expr: sp.Expr) -> frozenset:
    """expr.free_symbols, remembered: every kernel of a spec splits the same layers into levels and
    stages the same shared definitions (SymPy walks the expression each time it is asked)."""
    return frozenset(expr.free_symbols)


def step_exprs(step) -> tuple:
    """The expressions a step is computed from: a guard's conditions, a definition's or a store's
    expression."""
    return step.conditions if isinstance(step, Guard) else (step.expr,)


def step_reads(step) -> frozenset:
    """The symbols a step reads (each expression's remembered by `_free_symbols`)."""
    exprs = step_exprs(step)
    return _free_symbols(exprs[0]) if len(exprs) == 1 else frozenset().union(*map(_free_symbols, exprs))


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
        out.append(_mapped_step(step, visit))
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
    rename: dict = {}
    for s in steps:              # (a family may define one temporary in two places: `_after_own_guards`)
        if isinstance(s, Let) and s.symbol in temporaries and s.symbol not in rename:
            rename[s.symbol] = next(names)
    memo: dict = {}
    return [_renamed_step(s, rename, memo) for s in steps]


def _mapped_step(step, f, symbol=None):
    """``step`` with ``f`` applied to each of its expressions (and ``symbol`` to a `Let`'s own)."""
    if isinstance(step, Let):
        return Let(symbol(step.symbol) if symbol else step.symbol, f(step.expr))
    if isinstance(step, Guard):
        return Guard(tuple(f(c) for c in step.conditions), step.error)
    return Store(step.output, step.index, f(step.expr))


def _renamed_step(step, rename: dict, memo: dict):
    """``step`` with its symbols (and a `Let`'s own) renamed by `_renamed`."""
    return _mapped_step(step, lambda e: _renamed(e, rename, memo), lambda s: rename.get(s, s))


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
    estimate = count_ops(expr) + sum(size.get(s, 0) for s in _free_symbols(expr))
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


def _lowered_layers(levels: tuple, given: frozenset = frozenset()) -> _Layers:
    """Each layer of named intermediates CSE'd on its own, in order (see `lower`), from the
    longest prefix of ``levels`` already lowered.  A symbol of ``given`` (one that another member
    of a family reads as an input) is always defined, never an alias, and never matched
    (`_define`)."""
    if not levels:
        return _EMPTY
    if (levels, given) in _LAYER_CACHE:
        return _LAYER_CACHE[levels, given]
    state = _lowered_layers(levels[:-1], given)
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


def _reduced_groups(bindings, checks, outputs, given=frozenset()):
    """The definitions (the layers' and this function's CSE temporaries, in order), the CSE
    temporaries among them, and the groups to place: one per check ("guard", its error, its
    conditions) and one per output ("store", its name, its entries), each CSE-reduced."""
    state = _lowered_layers(tuple(_levels(bindings)), given)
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


def _operations(steps) -> int:
    """The operations of a kernel's steps (`op_count` remembers each expression's count)."""
    return int(sum(count_ops(e) for s in steps for e in step_exprs(s)))


def _place(name: str, definitions, groups) -> tuple[list, list[int]]:
    """The steps of ``groups`` in order, each definition placed just before the first group that
    needs it (directly or through another), so nothing is computed before the guards ahead of
    its first use; definitions no group needs are left out.  Returns the steps and, for each
    guard and store among them, the index of its group (a guard whose conditions all hold drops
    out)."""
    stage = {sym: len(groups) for sym, _ in definitions}
    for g, (_, _, exprs) in enumerate(groups):
        for e in exprs:
            for s in _free_symbols(e):
                if s in stage:
                    stage[s] = min(stage[s], g)
    for sym, expr in reversed(definitions):
        if stage[sym] < len(groups):
            for s in _free_symbols(expr):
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
    steps, hoisted = _hoist_power_bases(steps)
    # counted before the renaming, which changes no count: most steps are then the definitions
    # of the shared layers, already counted
    ops = _operations(steps)
    steps = _renumber(steps, temporaries | hoisted)
    return Kernel(fn.name, fn.doc, fn.inputs, tuple(arg for arg, _ in fn.outputs), tuple(steps), fn.returns_bool,
                  ops, fn.public)


def lower(fn: FunctionDef) -> Kernel:
    """Lower ``fn`` to a kernel (see the module doc).

    Each layer of named intermediates is CSE'd on its own, in order, and later expressions have
    every subexpression that an earlier layer computed replaced by its symbol.  So y = c(q), the
    collar gaps and the guards built on them are computed by the same operations in every
    kernel: near the boundary of D, `in_domain` and `nf_gradient` round alike and agree.
    """
    definitions, temporaries, groups = _reduced_groups(fn.bindings, fn.checks, fn.outputs)
    return _kernel(fn, _place(fn.name, definitions, groups)[0], temporaries)


@dataclass(frozen=True)
class Family:
    """Kernels of one derivation lowered together, so that the C target prints what they share
    once.  One CSE runs over the guards and outputs of all ``members``; each step carries the
    members whose computation needs it (``steps``: (members, step) in the family's order, a
    member's output stored as `Store` (member, index, expr)), and ``unpack`` reads the inputs
    ((symbol, input name, index, members)).  A call computes one member: the steps it needs, in
    this order.  The member kernels `lower_family` returns hold the same steps, each placed
    after the member's own guards (what the Python targets print).  In the family's order no
    division, root or logarithm is computed for a member after fewer of its guards than its own
    kernel computes it after, unless the guards it has passed prove it defined, and nothing reads
    such a value for the member before that (`_after_own_guards`); other arithmetic another member
    needs for an earlier guard may be, and nothing is stored before the member's guards have
    passed."""

    name: str
    members: tuple[str, ...]
    inputs: tuple[tuple[Arg, tuple[str, ...]], ...]     # (input, the members that take it)
    unpack: tuple[tuple[sp.Symbol, str, int, frozenset], ...]
    steps: tuple[tuple[frozenset, Let | Guard | Store], ...]
    #: (member, the (input, index) entries one of its guards refuses when non-finite), `_covered`
    covered: tuple[tuple[str, frozenset], ...] = ()


def _apart(fns, apart=frozenset()):
    """The members with every symbol that two of them give different meanings renamed apart in
    all but one (an intermediate named alike with another definition, an input entry named alike
    with another input's): in a family each symbol has one value for each member.  A symbol one
    member reads as an input and another defines keeps its name in both (the measured pose H
    beside H(q), z beside the chart's z = g(y)), so what both compute from it is lowered once;
    each call computes one member, from its own value.  Returns (members, each member's renaming,
    to undo in its own kernel, and the symbols so shared, which `_lowered_layers` keeps atoms),
    in the members' order.  The symbols of ``apart`` are renamed apart where they are inputs."""
    defined: dict[sp.Symbol, sp.Expr] = {}
    read_as: dict[sp.Symbol, tuple] = {}       # symbol -> (input, index) of the members that read it so
    again: dict[tuple, sp.Symbol] = {}      # (symbol, meaning) -> its name apart, the same in every member
    taken = set()
    for fn in fns:
        for a in fn.inputs:
            taken.update(a.symbols)
        for layer in fn.bindings:
            taken.update(s for s, _ in layer)
    # the members that name the most intermediates keep their names (the chain of q, not the
    # small functions of an image or a pose that read some of its names as inputs)
    order = sorted(range(len(fns)), key=lambda m: -sum(len(layer) for layer in fns[m].bindings))
    out, renamings = [None] * len(fns), [None] * len(fns)
    for m in order:
        fn = fns[m]
        rename: dict[sp.Symbol, sp.Symbol] = {}
        memo: dict = {}

        def fresh(sym, what, meanings):
            if (sym, what) not in again:
                k = 1
                while sp.Symbol(f"{sym.name}_{k}", real=True) in taken:
                    k += 1
                again[sym, what] = sp.Symbol(f"{sym.name}_{k}", real=True)
                taken.add(again[sym, what])
                meanings[again[sym, what]] = what
            rename[sym] = again[sym, what]
            memo.clear()            # what was renamed before, under the renaming as it was
            return rename[sym]

        inputs = []
        for a in fn.inputs:
            symbols = []
            for i, s in enumerate(a.symbols):
                key = (a.name, i)
                if s in apart or read_as.setdefault(s, key) != key:
                    s = fresh(s, key, read_as)
                symbols.append(s)
            inputs.append(Arg(a.name, a.shape, tuple(symbols)))
        layers = []
        for layer in fn.bindings:
            renamed = []
            for s, e in layer:
                e = _renamed(e, rename, memo) if not _free_symbols(e).isdisjoint(rename) else e
                if defined.setdefault(s, e) != e:
                    s = fresh(s, e, defined)
                renamed.append((s, e))
            layers.append(tuple(renamed))
        if rename:
            checks = tuple(Check(tuple(_renamed(c, rename, memo) for c in ch.conditions), ch.error)
                           for ch in fn.checks)
            outputs = tuple((a, tuple(_renamed(e, rename, memo) for e in exprs)) for a, exprs in fn.outputs)
            fn = FunctionDef(fn.name, fn.doc, tuple(inputs), tuple(layers), checks, outputs, fn.returns_bool,
                             fn.public)
        out[m] = fn
        renamings[m] = {new: old for old, new in rename.items()}
    return out, renamings, frozenset(defined.keys() & read_as.keys())


def _merged_checks(fns) -> list[tuple[Check, frozenset]]:
    """The members' checks in one sequence that keeps each member's order between checks of
    different errors (a check the members share, the same conditions and error, once), each
    with the members that test it.  Consecutive checks of one member with the same error may
    come in any order (the function returns that error, its outputs NaN, whichever fails
    first), so each matches the earliest equal check after the member's previous error's.

    The members with the most checks come first, and a check no member before has is put as
    late as the member's order allows (just before its next check found among the others'): a
    member that tests few (a function of an image, of a pose, of z) then meets the others' guards
    where they come, not ahead of them, and what it shares with them is computed after the guards
    that make it defined for them (`_place` puts a definition before its first guard)."""
    merged: list[list] = []
    for m in sorted(range(len(fns)), key=lambda m: -len(fns[m].checks)):
        checks = fns[m].checks
        start = reach = 0      # after the member's checks of its previous error; after all of its so far
        error = None
        found, after = [], []
        for check in checks:
            if check.error != error:
                start, error = reach, check.error
            at = next((i for i in range(start, len(merged)) if merged[i][0] == check), None)
            found.append(at)
            after.append(reach)
            if at is not None:
                merged[at][1].add(m)
                reach = max(reach, at + 1)
        inserts, following = [], len(merged)
        for k in range(len(checks) - 1, -1, -1):
            if found[k] is None:
                inserts.append((max(after[k], following), k))
            else:
                following = found[k]
        for at, k in sorted(inserts, reverse=True):     # from the end, a later check first
            merged.insert(at, [checks[k], {m}])
    return [(check, frozenset(members)) for check, members in merged]


def _tagged(steps, tags, read_in: dict) -> tuple[list[tuple[frozenset, Let | Guard | Store]], dict]:
    """Each step with the members that need it: a guard's and a store's given (``tags``, in step
    order, for the steps that are not `Let`s), a definition's the union of its users' but those
    that read the symbol as an input (``read_in``: symbol -> those members, `_apart`); and for
    every symbol read, the members that read it (an input's: the members that unpack it)."""
    given = iter(tags)
    fixed = [None if isinstance(s, Let) else next(given) for s in steps]
    need: dict[sp.Symbol, set] = {}
    out = []
    for step, members in zip(reversed(steps), reversed(fixed)):
        if isinstance(step, Let):
            members = frozenset(need.get(step.symbol, ())).difference(read_in.get(step.symbol, ()))
        for s in step_reads(step):
            need.setdefault(s, set()).update(members)
        out.append((members, step))
    return out[::-1], need


def _partial(expr: sp.Expr) -> bool:
    """Whether ``expr`` holds an operation defined on part of the reals only: a division, a root
    (a power with a negative or fractional exponent), log, asin or acos."""
    return any(not (p.exp.is_Integer and p.exp >= 0) for p in powers_in(expr)) or expr.has(sp.log, sp.asin, sp.acos)


_POSITIVE, _NON_NEGATIVE = 2, 1


def _sign(expr: sp.Expr, facts: frozenset, definitions: dict, memo: dict) -> int:
    """What IEEE arithmetic guarantees of ``expr``'s sign where each of ``facts`` is > 0:
    `_POSITIVE`, `_NON_NEGATIVE` or 0 (nothing), through the definitions of its symbols.  A fact,
    a positive number, a sum of non-negative terms one of them positive, a power below 1 (a root)
    or a negative power (a reciprocal, +inf at worst) of a positive value are positive; a product,
    another power, an absolute value or a root of a non-negative value are non-negative only (a
    product of positive doubles, x^(3/2) = x sqrt(x) among them, may underflow to 0)."""
    if expr in facts:
        return _POSITIVE
    if expr.is_Number:
        return _POSITIVE if expr > 0 else _NON_NEGATIVE if expr == 0 else 0
    if expr in memo:
        return memo[expr]
    memo[expr] = 0          # (a symbol's definition never reads itself; this ends any cycle)
    if expr.is_Symbol:
        out = _sign(definitions[expr], facts, definitions, memo) if expr in definitions else 0
    elif expr.is_Add:
        signs = [_sign(a, facts, definitions, memo) for a in expr.args]
        out = 0 if 0 in signs else _POSITIVE if _POSITIVE in signs else _NON_NEGATIVE
    elif expr.is_Mul:
        out = _NON_NEGATIVE if all(_sign(a, facts, definitions, memo) for a in expr.args) else 0
    elif expr.is_Pow and expr.exp.is_Rational:
        base = _sign(expr.base, facts, definitions, memo)
        if expr.exp.is_Integer and expr.exp > 0:
            out = _NON_NEGATIVE if expr.exp % 2 == 0 or base else 0
        elif expr.exp < 0:
            out = _POSITIVE if base == _POSITIVE else 0
        else:                       # a fractional power, defined for a non-negative base
            out = min(base, _NON_NEGATIVE) if expr.exp > 1 else base
    elif isinstance(expr, sp.Abs):
        out = _NON_NEGATIVE
    elif isinstance(expr, sp.Max):
        out = max(_sign(a, facts, definitions, memo) for a in expr.args)
    elif isinstance(expr, sp.Min):
        out = min(_sign(a, facts, definitions, memo) for a in expr.args)
    else:
        out = 0
    memo[expr] = out
    return out


def _defined_where(expr: sp.Expr, facts: frozenset, definitions: dict) -> bool:
    """Whether every division, root and logarithm in ``expr`` (`_partial`) is defined wherever
    ``facts`` (conditions, each > 0) hold: a divisor positive, a root's radicand non-negative, a
    logarithm's argument positive (`_sign`); asin and acos are never proved, nor a division by a
    power above 1 or a product with two divisors (the printers divide once, by their product,
    which may underflow to 0)."""
    if expr.has(sp.asin, sp.acos):
        return False
    if any(sum(1 for f in m.args if f.is_Pow and f.exp.is_negative) > 1 for m in expr.atoms(sp.Mul)):
        return False        # printed as one division by their product, which may underflow to 0
    memo: dict = {}
    for p in powers_in(expr):
        if p.exp.is_Integer and p.exp >= 0:
            continue
        if p.exp < -1:
            return False    # a division by b^k, k > 1, which may underflow to 0 for b > 0
        need = _POSITIVE if p.exp < 0 else _NON_NEGATIVE
        if _sign(p.base, facts, definitions, memo) < need:
            return False
    return all(_sign(a.args[0], facts, definitions, memo) == _POSITIVE for a in expr.atoms(sp.log))


def _own_stages(tagged: list) -> dict:
    """For each member, the index (in ``tagged``) of its first guard or store that needs each
    symbol it reads, directly or through its definitions: where its own kernel (`_place`) puts the
    definition."""
    n = len(tagged)
    own: dict = {}
    for i in range(n - 1, -1, -1):
        members, step = tagged[i]
        reads = step_reads(step)
        for m in members:
            stages = own.setdefault(m, {})
            need = stages.get(step.symbol, n) if isinstance(step, Let) else i
            for s in reads:
                if stages.get(s, n) > need:
                    stages[s] = need
    return own


def _after_own_guards(tagged: list) -> list:
    """The family's steps with no division, root or logarithm (`_partial`) computed for a member
    ahead of a guard that its own kernel computes it after, unless the member's guards already
    passed prove it defined (`_defined_where`: 1/sqrt(x) after x > 0).  `_place` puts a
    definition before the first guard or store of any member that needs it, and another member
    may need it sooner.  Such a member gets its own copy of the definition where its own kernel
    has it, just before its first guard or store that needs it (`_own_stages`), and so do its
    definitions that read a moved one, however cheap, so that nothing it computes reads a value
    not yet defined for it.  Returns (members, step) in the new order; a copy's members are
    disjoint from the original's, members with the same place share a copy."""
    own = _own_stages(tagged)
    definitions = {step.symbol: step.expr for _, step in tagged if isinstance(step, Let)}
    guards: dict = {}
    for i, (members, step) in enumerate(tagged):
        if isinstance(step, Guard):
            for m in members:
                guards.setdefault(m, []).append(i)
    items = [set(members) for members, _ in tagged]
    copies: dict[tuple[int, int], set] = {}          # (own stage, original index) -> members
    for m, stages in own.items():
        positions, facts, moved = guards.get(m, []), frozenset(), set()
        passed = 0
        for i, (members, step) in enumerate(tagged):
            if m not in members:
                continue
            if isinstance(step, Guard):
                passed += 1
                # (a condition CSE named: its definition holds too)
                facts = facts.union(step.conditions, (definitions[c] for c in step.conditions if c in definitions))
                continue
            if not isinstance(step, Let):
                continue
            stage = stages[step.symbol]
            if not (moved.isdisjoint(step_reads(step)) and (
                    not _partial(step.expr) or bisect.bisect_left(positions, stage) <= passed
                    or _defined_where(step.expr, facts, definitions))):
                moved.add(step.symbol)
                items[i].discard(m)
                copies.setdefault((stage, i), set()).add(m)
    order = [((i, 0, 0), members, tagged[i][1]) for i, members in enumerate(items) if members]
    order += [((stage, -1, i), members, tagged[i][1]) for (stage, i), members in copies.items()]
    order.sort(key=lambda item: item[0])
    return [(frozenset(members), step) for _, members, step in order]


#: How far ahead (in the family's order) `_grouped` takes a step to join the run before it.
GROUPING_REACH = 128


def _grouped(tagged: list) -> list:
    """The family's steps with those between two guards reordered so that steps the same members
    need come together (the C target tests ``want`` once per run of them): a stable list
    schedule that takes, of the steps whose definitions have all been taken, the first one with
    the members of the step taken last, else the first one.  Guards keep their places, so no
    step moves across a guard and each member's steps keep the guards `_after_own_guards` gave
    them; a stretch that defines a symbol twice (copies for disjoint members) keeps its order."""
    out, start = [], 0
    for end in [i for i, (_, step) in enumerate(tagged) if isinstance(step, Guard)] + [len(tagged)]:
        out += _scheduled(tagged[start:end])
        if end < len(tagged):
            out.append(tagged[end])
        start = end + 1
    return out


def _scheduled(stretch: list) -> list:
    """`_grouped`'s schedule of one stretch of `Let`s and `Store`s between guards."""
    defined = [step.symbol for _, step in stretch if isinstance(step, Let)]
    if len(stretch) < 3 or len(set(defined)) < len(defined):
        return stretch
    at = {step.symbol: i for i, (_, step) in enumerate(stretch) if isinstance(step, Let)}
    waits = [0] * len(stretch)
    readers: dict[int, list[int]] = {}
    last_store: dict[frozenset, int] = {}     # a member's stores keep their order (`_member` reads it)
    for i, (members, step) in enumerate(stretch):
        before = {at.get(sym) for sym in step_reads(step)}
        if isinstance(step, Store):
            before.add(last_store.get(members))
            last_store[members] = i
        for j in before:
            if j is not None and j < i:
                waits[i] += 1
                readers.setdefault(j, []).append(i)
    ready_all: list[int] = []
    ready_by: dict[frozenset, list[int]] = {}
    for i, n in enumerate(waits):
        if n == 0:
            heapq.heappush(ready_all, i)
            heapq.heappush(ready_by.setdefault(stretch[i][0], []), i)
    taken = [False] * len(stretch)
    out, current = [], None
    while len(out) < len(stretch):
        same = ready_by.get(current)
        while same and taken[same[0]]:
            heapq.heappop(same)
        while taken[ready_all[0]]:
            heapq.heappop(ready_all)
        if same and same[0] - ready_all[0] <= GROUPING_REACH:
            i = heapq.heappop(same)
        else:
            i = heapq.heappop(ready_all)
        taken[i] = True
        current = stretch[i][0]
        out.append(stretch[i])
        for r in readers.get(i, ()):
            waits[r] -= 1
            if waits[r] == 0:
                heapq.heappush(ready_all, r)
                heapq.heappush(ready_by.setdefault(stretch[r][0], []), r)
    return out


def lower_family(name: str, fns) -> tuple[Family, tuple[Kernel, ...]]:
    """Lower ``fns`` (at most one output each) together: their layers in one sequence (each
    distinct layer lowered once), their guards merged (`_merged_checks`), one CSE over all guards
    and outputs, each step tagged with the members that need it (`_tagged`).  Returns the
    `Family` and each member's kernel (`_member`), whose steps are the family's it needs."""
    for fn in fns:
        if len(fn.outputs) > 1:
            raise DerivationError(f"{fn.name} has {len(fn.outputs)} outputs; a family member has at most one")
    def distinct_layers(fns) -> tuple:        # each distinct layer once, in the order the members name them
        return tuple(dict.fromkeys(layer for fn in fns for layer in fn.bindings))

    written = fns
    fns, renamings, given = _apart(written)
    layers = distinct_layers(fns)
    copies = _lowered_layers(tuple(_levels(layers)), given).copies
    if copies:
        # a definition that lowering makes a copy of another symbol (planar's z = y) would have
        # been an alias: the members that read it as an input read their own name instead
        fns, renamings, given = _apart(written, copies)
        layers = distinct_layers(fns)
    merged = _merged_checks(fns)
    outputs = [(Arg(fn.name, fn.outputs[0][0].shape), fn.outputs[0][1]) for fn in fns if fn.outputs]
    definitions, temporaries, groups = _reduced_groups(layers, [c for c, _ in merged], outputs, given)
    index = {fn.name: m for m, fn in enumerate(fns)}
    group_members = [members for _, members in merged] + [frozenset({index[a.name]}) for a, _ in outputs]

    steps, origins = _place(name, definitions, groups)
    steps, hoisted = _hoist_power_bases(steps)
    entries: dict[tuple, None] = {}       # (symbol, input, index), each once, in order
    takers: dict[str, list] = {}
    inputs: dict[str, Arg] = {}
    read_in: dict[sp.Symbol, set] = {}    # symbol -> the members that read it as an input
    for m, fn in enumerate(fns):
        for a in fn.inputs:
            if a.name in inputs and inputs[a.name].shape != a.shape:
                raise DerivationError(f"family {name}: input {a.name} has shapes {inputs[a.name].shape} and {a.shape}")
            inputs.setdefault(a.name, a)
            takers.setdefault(a.name, []).append(fn.name)
            entries.update(((s, a.name, i), None) for i, s in enumerate(a.symbols))
            for sym in a.symbols:
                read_in.setdefault(sym, set()).add(m)
    tagged, readers = _tagged(steps, [group_members[g] for g in origins], read_in)
    tagged = _grouped(_after_own_guards(tagged))
    steps = _renumber([step for _, step in tagged], temporaries | hoisted)
    names = tuple(fn.name for fn in fns)
    tagged = tuple((frozenset(names[m] for m in members), step) for (members, _), step in zip(tagged, steps))
    kernels = tuple(_member(fn, name, tagged, renamings[m]) for m, fn in enumerate(fns))
    # an input is read where a member that reads it is wanted (one that reads none of it unpacks nothing)
    # (and takes it: a member that defines a symbol another reads as an input computes it)
    unpack = tuple((s, a, i, members) for s, a, i in entries
                   if (members := frozenset(names[m] for m in readers.get(s, ())) & frozenset(takers[a])))
    covered = tuple((m, _covered(m, tagged, unpack)) for m in names)
    return (Family(name, names, tuple((inputs[n], tuple(takers[n])) for n in inputs), unpack, tagged,
                   tuple((m, c) for m, c in covered if c)),
            tuple(kernels))


#: The values an input is probed at by `_covered`: a guard that refuses all three refuses any
#: non-finite value of it.
NON_FINITE = (math.inf, -math.inf, math.nan)


def _polynomial(expr: sp.Expr) -> bool:
    """Whether ``expr`` is built of sums, products and non-negative integer powers alone, whose
    IEEE value class (NaN, +-infinity, finite) at a non-finite input does not depend on how the
    printer groups or orders the terms (inf - inf is NaN, 0 * inf is NaN, in any order)."""
    if expr.is_Symbol or expr.is_Number:
        return True
    if expr.is_Pow:
        return bool(expr.exp.is_Integer and expr.exp >= 0) and _polynomial(expr.base)
    return (expr.is_Add or expr.is_Mul) and all(_polynomial(a) for a in expr.args)


def _ieee(expr: sp.Expr, values: dict) -> float:
    """``expr`` in IEEE doubles (`_polynomial` expressions), the symbols' values from ``values``."""
    if expr.is_Symbol:
        return values[expr]
    if expr.is_Number:
        return float(expr)
    args = [_ieee(a, values) for a in expr.args]
    with np.errstate(all="ignore"):
        if expr.is_Add:
            return float(np.sum(np.array(args, dtype=np.float64)))
        if expr.is_Mul:
            return float(np.prod(np.array(args, dtype=np.float64)))
        return float(np.float64(args[0]) ** int(expr.exp))


def _covered(member: str, tagged, unpack) -> frozenset:
    """The input entries (name, index) of ``member`` that its guards refuse whenever the entry is
    NaN or infinite, whatever the other inputs: at each value of `NON_FINITE`, one of its
    conditions that reads that one input alone, through definitions (the member's steps, back to
    the inputs) that are polynomials (`_polynomial`), is not > 0 (a joint's two limits together,
    the box coordinate's (1 - z)(1 + z) > 0 alone).  Such an entry needs no finiteness test
    before the guards (the C target tests it after a guard fails, to return NONFINITE, not the
    guard's error)."""
    inputs = {sym: (a, i) for sym, a, i, members in unpack if member in members}
    definitions = {step.symbol: step.expr for members, step in tagged if member in members and isinstance(step, Let)}
    refused: dict[sp.Symbol, set] = {}          # input -> which values of NON_FINITE some guard refuses
    for members, step in tagged:
        if member not in members or not isinstance(step, Guard):
            continue
        for condition in step.conditions:
            cone, stack, ok = {}, [condition], True
            while stack and ok:
                e = stack.pop()
                ok = _polynomial(e)
                for sym in _free_symbols(e):
                    if sym in definitions and sym not in cone:
                        cone[sym] = definitions[sym]
                        stack.append(cone[sym])
            read = {sym for e in (condition, *cone.values()) for sym in _free_symbols(e) if sym in inputs}
            if not ok or len(read) != 1:
                continue
            (x,) = read
            order = [sym for sym in definitions if sym in cone]          # the family's order
            for k, value in enumerate(NON_FINITE):
                values = {x: value}
                for sym in order:
                    values[sym] = _ieee(cone[sym], values)
                if not _ieee(condition, values) > 0:
                    refused.setdefault(x, set()).add(k)
    out = {inputs[x] for x, values in refused.items() if len(values) == len(NON_FINITE)}
    return frozenset(out)


def own_steps(member: str, tagged, output: str) -> list:
    """The family's steps ``member`` needs (of ``tagged``: (members, step)), each definition placed
    again just before the first of its own guards and stores that needs it (`_place`), its stores
    writing ``output``: the order of its own kernel."""
    definitions, groups = [], []
    for members, step in tagged:
        if member not in members:
            continue
        if isinstance(step, Let):
            definitions.append((step.symbol, step.expr))
        elif isinstance(step, Guard):
            groups.append(("guard", step.error, list(step.conditions)))
        elif groups and groups[-1][0] == "store":
            groups[-1][2].append(step.expr)
        else:
            groups.append(("store", output, [step.expr]))
    return _place(member, definitions, groups)[0]


def _member(fn: FunctionDef, family: str, tagged, back: dict) -> Kernel:
    """The kernel of member ``fn``: the family's steps it needs (the same objects, so its names and
    text are the family's) in its own order (`own_steps`), and the symbols renamed apart (`_apart`)
    renamed ``back``."""
    steps = own_steps(fn.name, tagged, fn.outputs[0][0].name if fn.outputs else fn.name)
    ops = _operations(steps)
    inputs = fn.inputs
    if back:
        memo: dict = {}
        steps = [_renamed_step(s, back, memo) for s in steps]
        inputs = tuple(Arg(a.name, a.shape, tuple(back.get(s, s) for s in a.symbols)) for a in inputs)
    return Kernel(fn.name, fn.doc, inputs, tuple(arg for arg, _ in fn.outputs), tuple(steps), fn.returns_bool,
                  ops, fn.public, family)

