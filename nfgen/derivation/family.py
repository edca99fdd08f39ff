"""Kernels lowered together (`lower_family`): one CSE over all the functions of a derivation,
each step tagged with the functions that need it (a `Family`, which the C target prints once),
and each function's own kernel from the same steps.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import sympy as sp

from nfgen.derivation.guards import after_own_guards, covered_entries
from nfgen.derivation.ir import (
    Arg,
    Check,
    FunctionDef,
    Guard,
    Kernel,
    Let,
    Store,
    free_symbols,
    renamed_expr,
    renamed_step,
    step_reads,
)
from nfgen.derivation.lowering import (
    hoist_power_bases,
    levels_of,
    lowered_layers,
    operations,
    place,
    reduced_groups,
    renumber,
)
from nfgen.errors import DerivationError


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
    such a value for the member before that (`after_own_guards`); other arithmetic another member
    needs for an earlier guard may be, and nothing is stored before the member's guards have
    passed."""

    name: str
    members: tuple[str, ...]
    inputs: tuple[tuple[Arg, tuple[str, ...]], ...]     # (input, the members that take it)
    unpack: tuple[tuple[sp.Symbol, str, int, frozenset], ...]
    steps: tuple[tuple[frozenset, Let | Guard | Store], ...]
    #: (member, the (input, index) entries one of its guards refuses when non-finite), `covered_entries`
    covered: tuple[tuple[str, frozenset], ...] = ()


def _apart(fns, apart=frozenset()):
    """The members with every symbol that two of them give different meanings renamed apart in
    all but one (an intermediate named alike with another definition, an input entry named alike
    with another input's): in a family each symbol has one value for each member.  A symbol one
    member reads as an input and another defines keeps its name in both (the measured pose H
    beside H(q), z beside the chart's z = g(y)), so what both compute from it is lowered once;
    each call computes one member, from its own value.  Returns (members, each member's renaming,
    to undo in its own kernel, and the symbols so shared, which `lowered_layers` keeps atoms),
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
                e = renamed_expr(e, rename, memo) if not free_symbols(e).isdisjoint(rename) else e
                if defined.setdefault(s, e) != e:
                    s = fresh(s, e, defined)
                renamed.append((s, e))
            layers.append(tuple(renamed))
        if rename:
            checks = tuple(Check(tuple(renamed_expr(c, rename, memo) for c in ch.conditions), ch.error)
                           for ch in fn.checks)
            outputs = tuple((a, tuple(renamed_expr(e, rename, memo) for e in exprs)) for a, exprs in fn.outputs)
            fn = FunctionDef(fn.name, fn.doc, tuple(inputs), tuple(layers), checks, outputs, fn.returns_bool,
                             fn.public)
        out[m] = fn
        renamings[m] = {new: old for old, new in rename.items()}
    return out, renamings, frozenset(defined.keys() & read_as.keys())


def merged_checks(fns) -> list[tuple[Check, frozenset]]:
    """The members' checks in one sequence that keeps each member's order between checks of
    different errors (a check the members share, the same conditions and error, once), each
    with the members that test it.  Consecutive checks of one member with the same error may
    come in any order (the function returns that error, its outputs NaN, whichever fails
    first), so each matches the earliest equal check after the member's previous error's.

    The members with the most checks come first, and a check no member before has is put as
    late as the member's order allows (just before its next check found among the others'): a
    member that tests few (a function of an image, of a pose, of z) then meets the others' guards
    where they come, not ahead of them, and what it shares with them is computed after the guards
    that make it defined for them (`place` puts a definition before its first guard)."""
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


#: How far ahead (in the family's order) `_grouped` takes a step to join the run before it.
GROUPING_REACH = 128


def _grouped(tagged: list) -> list:
    """The family's steps with those between two guards reordered so that steps the same members
    need come together (the C target tests ``want`` once per run of them): a stable list
    schedule that takes, of the steps whose definitions have all been taken, the first one with
    the members of the step taken last, else the first one.  Guards keep their places, so no
    step moves across a guard and each member's steps keep the guards `after_own_guards` gave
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
    distinct layer lowered once), their guards merged (`merged_checks`), one CSE over all guards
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
    copies = lowered_layers(tuple(levels_of(layers)), given).copies
    if copies:
        # a definition that lowering makes a copy of another symbol (planar's z = y) would have
        # been an alias: the members that read it as an input read their own name instead
        fns, renamings, given = _apart(written, copies)
        layers = distinct_layers(fns)
    merged = merged_checks(fns)
    outputs = [(Arg(fn.name, fn.outputs[0][0].shape), fn.outputs[0][1]) for fn in fns if fn.outputs]
    definitions, temporaries, groups = reduced_groups(layers, [c for c, _ in merged], outputs, given)
    index = {fn.name: m for m, fn in enumerate(fns)}
    group_members = [members for _, members in merged] + [frozenset({index[a.name]}) for a, _ in outputs]

    steps, origins = place(name, definitions, groups)
    steps, hoisted = hoist_power_bases(steps)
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
    tagged = _grouped(after_own_guards(tagged))
    steps = renumber([step for _, step in tagged], temporaries | hoisted)
    names = tuple(fn.name for fn in fns)
    tagged = tuple((frozenset(names[m] for m in members), step) for (members, _), step in zip(tagged, steps))
    kernels = tuple(_member(fn, name, tagged, renamings[m]) for m, fn in enumerate(fns))
    # an input is read where a member that reads it is wanted (one that reads none of it unpacks nothing)
    # (and takes it: a member that defines a symbol another reads as an input computes it)
    unpack = tuple((s, a, i, members) for s, a, i in entries
                   if (members := frozenset(names[m] for m in readers.get(s, ())) & frozenset(takers[a])))
    covered = tuple((m, covered_entries(m, tagged, unpack)) for m in names)
    return (Family(name, names, tuple((inputs[n], tuple(takers[n])) for n in inputs), unpack, tagged,
                   tuple((m, c) for m, c in covered if c)),
            tuple(kernels))


def own_steps(member: str, tagged, output: str) -> list:
    """The family's steps ``member`` needs (of ``tagged``: (members, step)), each definition placed
    again just before the first of its own guards and stores that needs it (`place`), its stores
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
    return place(member, definitions, groups)[0]


def _member(fn: FunctionDef, family: str, tagged, back: dict) -> Kernel:
    """The kernel of member ``fn``: the family's steps it needs (the same objects, so its names and
    text are the family's) in its own order (`own_steps`), and the symbols renamed apart (`_apart`)
    renamed ``back``."""
    steps = own_steps(fn.name, tagged, fn.outputs[0][0].name if fn.outputs else fn.name)
    ops = operations(steps)
    inputs = fn.inputs
    if back:
        memo: dict = {}
        steps = [renamed_step(s, back, memo) for s in steps]
        inputs = tuple(Arg(a.name, a.shape, tuple(back.get(s, s) for s in a.symbols)) for a in inputs)
    return Kernel(fn.name, fn.doc, inputs, tuple(arg for arg, _ in fn.outputs), tuple(steps), fn.returns_bool,
                  ops, fn.public, family)
