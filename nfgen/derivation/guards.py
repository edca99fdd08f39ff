"""What a kernel's guards prove: where a division, root or logarithm is defined given the
guards passed before it (`defined_where`), where a member of a family may compute a step after
fewer of its own guards (`after_own_guards`), and which input entries a member's guards refuse
whenever they are not finite (`covered`), so that they need no finiteness test of their own.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
import sympy as sp

from nfgen.derivation.ir import Guard, Let, free_symbols, step_reads
from nfgen.symbolic import powers_in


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


def defined_where(expr: sp.Expr, facts: frozenset, definitions: dict) -> bool:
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


#: The values an input is probed at by `covered_entries`: a guard that refuses all three refuses any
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


def covered_entries(member: str, tagged, unpack) -> frozenset:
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
                for sym in free_symbols(e):
                    if sym in definitions and sym not in cone:
                        cone[sym] = definitions[sym]
                        stack.append(cone[sym])
            read = {sym for e in (condition, *cone.values()) for sym in free_symbols(e) if sym in inputs}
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


def _own_stages(tagged: list) -> dict:
    """For each member, the index (in ``tagged``) of its first guard or store that needs each
    symbol it reads, directly or through its definitions: where its own kernel (`place`) puts the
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


def after_own_guards(tagged: list) -> list:
    """The family's steps with no division, root or logarithm (`_partial`) computed for a member
    ahead of a guard that its own kernel computes it after, unless the member's guards already
    passed prove it defined (`defined_where`: 1/sqrt(x) after x > 0).  `place` puts a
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
                    or defined_where(step.expr, facts, definitions))):
                moved.add(step.symbol)
                items[i].discard(m)
                copies.setdefault((stage, i), set()).add(m)
    order = [((i, 0, 0), members, tagged[i][1]) for i, members in enumerate(items) if members]
    order += [((stage, -1, i), members, tagged[i][1]) for (stage, i), members in copies.items()]
    order.sort(key=lambda item: item[0])
    return [(frozenset(members), step) for _, members, step in order]
