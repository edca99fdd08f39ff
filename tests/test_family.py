"""Kernels lowered together (`family.lower_family`, the C target's one function per spec):
each member computes what it computes lowered alone, the family's own order computes the same
for every member, symbols two members read differently are renamed apart, the guards keep each
member's order between errors, no division comes ahead of a member's own guard, and the C
without inlining (-O0: `want` tested at run time) agrees with the inlined C."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from nfgen.derivation.functions import definitions, derive
from nfgen.derivation.family import lower_family, merged_checks
from nfgen.derivation.ir import Arg, Check, FunctionDef, Guard, Let, Store
from nfgen.derivation.lowering import clear_layer_cache, lower, operations
from nfgen.pipeline import build_problem
from nfgen.printing import PythonPrinter
from nfgen.spec import load_spec
from support import ROOT, CModule, compile_shared, is_predicate, load_python, manifest_of, sample_domain, valid_input

_PRINTER = PythonPrinter()


class Refused(Exception):
    """A guard failed: the kernel returns this error."""


def _compiled(expr, code: dict):
    """``expr`` printed by the Python printer and compiled, once per expression (``code``)."""
    if expr not in code:
        code[expr] = compile(_PRINTER.doprint(expr), "<step>", "eval")
    return code[expr]


def run(steps, values: dict, code: dict) -> dict:
    """Steps (`Let`, `Guard`, `Store`) evaluated in order on floats, as the generated Python
    evaluates them (each expression printed by its printer); {output: {index: value}}."""
    env = {"math": math, **{str(s): v for s, v in values.items()}}
    out: dict = {}
    for step in steps:
        if isinstance(step, Guard):
            for c in step.conditions:
                if not eval(_compiled(c, code), env) > 0:
                    raise Refused(step.error)
        else:
            value = eval(_compiled(step.expr, code), env)
            if isinstance(step, Let):
                env[str(step.symbol)] = value
            else:
                out.setdefault(step.output, {})[step.index] = value
    return out


def outcome(steps, values, code):
    try:
        return run(steps, values, code)
    except Refused as e:
        return str(e)


def family_run(family, member: str, inputs: dict, code: dict):
    """The family's steps as its C function runs them for ``member``: the unpacked inputs it reads,
    then, in the family's order, every step a member's need gave ``member`` among its members."""
    values = {s: inputs[a][i] for s, a, i, members in family.unpack if member in members}
    return outcome([step for members, step in family.steps if member in members], values, code)


def _same(a, b, tol=1e-12):
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    if a.keys() != b.keys():
        return False
    for name in a:
        x = np.array([a[name][i] for i in sorted(a[name])])
        y = np.array([b[name][i] for i in sorted(b[name])])
        if x.shape != y.shape or not np.allclose(x, y, rtol=tol, atol=1e-14):
            return False
    return True


q0, s, t = sp.symbols("q0 s t", real=True)


def test_symbols_two_members_read_differently_are_renamed_apart():
    """``s`` is an intermediate q0 + 1 in one member, 2 q0 in another, and an input of a third: in
    the family the two definitions have names of their own, the input keeps the name of the one it
    shares (each call computes one member, from its own value), and every member computes what it
    computes alone."""
    q = Arg("q", (1,), (q0,))
    fns = [
        FunctionDef("a", "", (q,), (((s, q0 + 1),), ((t, s * s),)), (Check((s,), "OUTSIDE_DOMAIN"),),
                    ((Arg("y", (1,)), (t + s,)),)),
        FunctionDef("b", "", (q,), (((s, 2 * q0),),), (), ((Arg("y", (2,)), (s + 1, sp.sqrt(s * s + 1))),)),
        FunctionDef("c", "", (Arg("s", (1,), (s,)),), (), (Check((1 - s,), "OUTSIDE_MODEL"),),
                    ((Arg("y", (1,)), (3 * s,)),)),
    ]
    clear_layer_cache()
    family, members = lower_family("kernels", fns)
    alone = []
    for fn in fns:
        clear_layer_cache()
        alone.append(lower(fn))
    clear_layer_cache()
    defined = [step.symbol for _, step in family.steps if isinstance(step, Let)]
    assert len(defined) == len(set(defined))                      # each name defined once
    assert len({sym for sym, _, _, _ in family.unpack}) == len(family.unpack)
    code: dict = {}
    for x, z in [(0.7, 0.2), (-3.0, 0.9), (0.1, 1.5)]:
        inputs = {"q": [x], "s": [z]}
        for fn, kernel, solo in zip(fns, members, alone):
            values = {sym: inputs[a.name][i] for a in fn.inputs for i, sym in enumerate(a.symbols)}
            want = outcome(solo.steps, values, code)
            assert _same(outcome(kernel.steps, values, code), want), fn.name
            got = family_run(family, fn.name, inputs, code)
            assert _same({"y": got[fn.name]} if isinstance(got, dict) else got, want), fn.name
    assert family_run(family, "a", {"q": [-2.0], "s": [0.0]}, code) == "OUTSIDE_DOMAIN"
    assert family_run(family, "c", {"q": [0.0], "s": [2.0]}, code) == "OUTSIDE_MODEL"


def test_an_input_named_as_another_members_intermediate_is_never_read_for_it():
    """``b`` defines s = q0 + 1; ``a`` reads s as an input and computes q0 + 1 from its own q0 too.
    They share the name s (what both compute from s is lowered once), yet a's q0 + 1 is not read
    as its input s (`lowered_layers` never matches a definition another member reads as an
    input); ``c`` reads r, which ``b`` defines as a plain copy of q0 (lowering would make it an
    alias): c's r is renamed apart instead."""
    r = sp.Symbol("r", real=True)
    q = Arg("q", (1,), (q0,))
    fns = [
        FunctionDef("b", "", (q,), (((s, q0 + 1), (r, q0)),), (), ((Arg("y", (2,)), (s * s + 1, r * s)),)),
        FunctionDef("a", "", (q, Arg("s", (1,), (s,))), (), (Check((5 - s,), "OUTSIDE_DOMAIN"),),
                    ((Arg("y", (2,)), (s * s + 1, (q0 + 1) ** 2 + s)),)),
        FunctionDef("c", "", (Arg("r", (1,), (r,)),), (), (), ((Arg("y", (1,)), (3 * r,)),)),
    ]
    clear_layer_cache()
    family, members = lower_family("kernels", fns)
    clear_layer_cache()
    assert [k.inputs[1].symbols for k in members if k.name == "a"] == [(s,)]      # the name is shared
    unpacked = {(a, i): sym for sym, a, i, _ in family.unpack}
    assert unpacked["s", 0] == s and unpacked["r", 0] != r
    code: dict = {}
    assert family_run(family, "a", {"q": [0.5], "s": [3.0], "r": [0.0]}, code) == {"a": {0: 10.0, 1: 5.25}}
    assert family_run(family, "b", {"q": [0.5], "s": [3.0], "r": [0.0]}, code) == {"b": {0: 3.25, 1: 0.75}}
    assert family_run(family, "c", {"q": [0.5], "s": [3.0], "r": [2.0]}, code) == {"c": {0: 6.0}}
    assert family_run(family, "a", {"q": [0.5], "s": [6.0], "r": [0.0]}, code) == "OUTSIDE_DOMAIN"


def test_no_division_comes_ahead_of_the_guard_that_makes_it_defined():
    """``c`` needs 1/q0 for a guard of its own (after its q0 > 0.1); ``a`` needs it only for its
    output, after its guard q0 > 0, which the merged order puts after c's: ``a`` gets its own copy
    after that guard.  Evaluating the family's order for ``a`` at q0 = 0 then refuses instead of
    dividing by zero (Python's float division raises, so the check would fail)."""
    q = Arg("q", (1,), (q0,))
    g3 = Check((q0 + 3,), "OUTSIDE_MODEL")
    fns = [
        FunctionDef("c", "", (q,), (), (Check((q0 - 0.1,), "NOT_VISIBLE"), Check((5 - 1 / q0,), "OUTSIDE_DOMAIN"), g3),
                    ((Arg("y", (1,)), (1 / q0 + 1,)),)),
        FunctionDef("a", "", (q,), (), (g3, Check((q0,), "OUTSIDE_MODEL")), ((Arg("y", (1,)), (2 / q0,)),)),
    ]
    clear_layer_cache()
    family, _ = lower_family("kernels", fns)
    clear_layer_cache()
    code: dict = {}
    assert family_run(family, "a", {"q": [0.0]}, code) == "OUTSIDE_MODEL"
    assert family_run(family, "c", {"q": [0.0]}, code) == "NOT_VISIBLE"
    assert family_run(family, "a", {"q": [0.5]}, code) == {"a": {0: 4.0}}
    assert family_run(family, "c", {"q": [0.5]}, code) == {"c": {0: 3.0}}
    divisions = [tags for tags, step in family.steps if isinstance(step, Let) and step.expr == 1 / q0]
    assert divisions == [{"c"}, {"a"}]                  # one copy for each, a's after its own guards


def test_a_shared_step_reading_a_division_waits_for_each_members_own_guard():
    """``a`` needs s = 1/q0 + 3 for a guard of its own (after its q0 > 0.1); ``b`` needs s only for
    its output, after its own q0 > 0, which the merged order puts after a's guard.  ``b`` gets
    its own copies of 1/q0 and of s, which reads it though it divides by nothing, after q0 > 0:
    evaluating the family's order for ``b`` at q0 = 0 refuses instead of dividing by zero."""
    p = sp.Symbol("p", real=True)
    q = Arg("q", (1,), (q0,))
    g3 = Check((q0 + 3,), "NOT_VISIBLE")
    layers = (((p, 1 / q0),), ((s, p + 3),))
    fns = [
        FunctionDef("a", "", (q,), layers, (Check((q0 - 0.1,), "NOT_VISIBLE"), Check((5 - s,), "OUTSIDE_DOMAIN"), g3),
                    ((Arg("y", (1,)), (s,)),)),
        FunctionDef("b", "", (q,), layers, (g3, Check((q0,), "OUTSIDE_MODEL")), ((Arg("y", (1,)), (2 * s,)),)),
    ]
    clear_layer_cache()
    family, _ = lower_family("kernels", fns)
    clear_layer_cache()
    code: dict = {}
    assert family_run(family, "b", {"q": [0.0]}, code) == "OUTSIDE_MODEL"
    assert family_run(family, "b", {"q": [0.5]}, code) == {"b": {0: 10.0}}
    assert family_run(family, "a", {"q": [0.0]}, code) == "NOT_VISIBLE"
    assert family_run(family, "a", {"q": [0.25]}, code) == "OUTSIDE_DOMAIN"
    copies = [tags for tags, step in family.steps if isinstance(step, Let) and step.symbol == s]
    assert copies == [{"a"}, {"b"}]


def test_a_division_is_proved_defined_only_by_sums_and_roots_of_what_the_guards_passed():
    """kernel._defined_where: with x > 0 passed, 1/x, 1/sqrt(x), 1/sqrt(a^2 + x) and log(x) are
    defined, and so is 1/t for a temporary t = a^2 + x; sqrt(a^2 + b^2) needs no guard.  Not
    proved: 1/x without the guard, 1/sqrt(a^2 + b^2) (zero at a = b = 0), 1/(x y) with x, y > 0 (a
    product of positive doubles may underflow to 0), 1/x^2 and 1/x^(3/2) (the same), sqrt(x - 1),
    asin(x)."""
    from nfgen.derivation.guards import defined_where
    a, b, x, y, t = sp.symbols("a b x y t", real=True)
    facts = frozenset({x, y})
    definitions = {t: a ** 2 + x}
    for expr in (1 / x, 1 / sp.sqrt(x), 1 / sp.sqrt(a ** 2 + x), sp.log(x), 1 / t, sp.sqrt(a ** 2 + b ** 2), q0 + 1):
        assert defined_where(expr, facts, definitions), expr
    assert not defined_where(1 / x, frozenset(), definitions)
    for expr in (1 / sp.sqrt(a ** 2 + b ** 2), 1 / (x * y), 1 / x ** 2, x ** sp.Rational(-3, 2), 1 / (t * x),
                 1 / sp.sqrt(x ** sp.Rational(3, 2)), sp.sqrt(x - 1), sp.asin(x)):
        assert not defined_where(expr, facts, definitions), expr


def test_merged_guards_keep_every_members_order_between_errors():
    """Each member tests all its checks, once each; between checks of different errors in its
    own order (the error it returns when several fail), and a check members share is tested once
    where their orders allow it (within one error a member's checks may come in any order: it
    returns that error whichever fails first)."""
    a, b, c, d = (Check((sp.Symbol(n, real=True),), "OUTSIDE_DOMAIN") for n in "abcd")
    v, w = (Check((sp.Symbol(n, real=True),), "NOT_VISIBLE") for n in "vw")
    e = Check((sp.Symbol("a", real=True),), "NOT_VISIBLE")          # the conditions of a, another error
    orders = [(a, b, c), (b, d), (a, d, c), (e, a), (c, b), (v, a, w, b), (w, c, v)]
    fns = [FunctionDef(f"f{i}", "", (), (), order, ()) for i, order in enumerate(orders)]
    merged = merged_checks(fns)
    def runs(checks):
        return [k.error for j, k in enumerate(checks) if j == 0 or checks[j - 1].error != k.error]

    for i, order in enumerate(orders):
        mine = [check for check, members in merged if i in members]
        assert sorted(map(str, mine)) == sorted(map(str, order)), i          # every check, once
        assert runs(mine) == runs(list(order)), i                            # the errors in its order
    sequence = [check for check, _ in merged]
    assert sequence.count(a) == 1 and sequence.count(b) == 1 and sequence.count(d) == 1
    assert len(sequence) < sum(len(o) for o in orders)                       # shared checks merged


@pytest.fixture(scope="module")
def buehler():
    """The Buehler arm's function definitions, each lowered alone, and its derivation's family."""
    problem = build_problem(load_spec(ROOT / "specs" / "buehler.yaml"))
    defs, _, _ = definitions(problem.spec, problem.geometry, problem.model)
    alone = {}
    for fn in defs:
        clear_layer_cache()
        alone[fn.name] = lower(fn)
    clear_layer_cache()
    family, members = lower_family("kernels", [d for d in defs if len(d.outputs) <= 1])
    clear_layer_cache()
    return defs, alone, family, {k.name: k for k in members}


def test_each_member_computes_what_it_computes_lowered_alone(buehler, rng):
    """At points of D and outside it (the committed module's sampler), every member kernel and the
    family's own order for that member give what the function lowered on its own gives: the same
    values (1e-12) and the same refusals."""
    defs, alone, family, members = buehler
    py = load_python(ROOT / "generated" / "buehler" / "buehler.py", "buehler_family")
    points = np.vstack([sample_domain(py, 12, rng, 0.2), rng.normal(scale=1.5, size=(8, py.NQ))])
    code: dict = {}
    refused = 0
    for q in points:
        inputs = {"q": q, "qdot": rng.normal(size=q.size), "y": py.camera_map(q), "z": py.model_map(q)}
        for fn in defs:
            values = {sym: inputs[a.name][i] for a in fn.inputs for i, sym in enumerate(a.symbols)}
            want = outcome(alone[fn.name].steps, values, code)
            refused += isinstance(want, str)
            assert _same(outcome(members[fn.name].steps, values, code), want), (fn.name, q)
            got = family_run(family, fn.name, inputs, code)
            if isinstance(got, dict) and fn.outputs:
                got = {fn.outputs[0][0].name: got[fn.name]}
            assert _same(got, want), (fn.name, q)
    assert refused > 0          # some points lie outside D: the refusals were compared too


def test_each_member_holds_the_family_steps_it_needs(buehler):
    """A member's kernel is the family's steps tagged with it, no more and no fewer (the same
    steps, reordered after its own guards; a member whose symbols were renamed apart has them
    renamed back, the same operations), every family step is some member's, and every output
    entry is stored."""
    _, _, family, members = buehler
    key = lambda step: (step.index, step.expr) if isinstance(step, Store) else step   # noqa: E731
    for name, kernel in members.items():
        mine = [step for tags, step in family.steps if name in tags]
        assert len(kernel.steps) == len(mine), name
        assert operations(kernel.steps) == operations(mine) == kernel.ops, name
        if name in ("camera_map", "camera_jacobian", "model_map", "nf", "nf_gradient", "in_domain", "mass_matrix"):
            # functions of q, whose names the family keeps (`_apart`): the very same steps
            assert {key(s) for s in kernel.steps} == {key(s) for s in mine}, name
    assert all(tags for tags, _ in family.steps)
    stores = {(step.output, step.index) for _, step in family.steps if isinstance(step, Store)}
    for name, kernel in members.items():
        for arg in kernel.outputs:
            assert {(name, i) for i in range(arg.size)} <= stores, name


def test_c_without_inlining_agrees_with_the_inlined_c(build_dir, rng):
    """-O0 compiles the family as one function that tests `want` at run time (the fallback of a
    compiler without GCC's always_inline): every function agrees with the -O2 build, bit for bit
    on the refusals and to 1e-12 on the values."""
    directory = ROOT / "generated" / "buehler"
    manifest = manifest_of(directory)
    py = load_python(directory / "buehler.py", "buehler_o0")
    fast = CModule(compile_shared(directory / "buehler.c", build_dir), manifest)
    plain = CModule(compile_shared(directory / "buehler.c", build_dir, flags=("-O0",)), manifest)
    points = np.vstack([sample_domain(py, 30, rng, 0.2), rng.normal(scale=1.5, size=(10, py.NQ))])
    for f in manifest["functions"]:
        for q in points:
            args = tuple(valid_input(py, name, q, rng) for name, _ in f["inputs"])
            rc, out = plain.call(f["name"], *args)
            rc_fast, out_fast = fast.call(f["name"], *args)
            assert rc == rc_fast, (f["name"], q)
            if not is_predicate(f):
                np.testing.assert_allclose(out, out_fast, rtol=1e-12, atol=1e-15, err_msg=f["name"])


def test_an_entry_is_left_to_the_guards_only_where_they_refuse_every_non_finite_value():
    """kernel._covered, on members whose guards read x = (x0, x1, x2): (1 - x0)(1 + x0) > 0
    refuses x0 at NaN and both infinities; x1 > 0 alone lets +inf through, x1 + 1 > 0 and 1 - x1 > 0
    together do not; x0 x2 > 0 reads two inputs, x2 through a root is not a polynomial, so x2 is
    tested first in every member."""
    x = sp.symbols("x0:3", real=True)
    gap, root = sp.Symbol("gap", real=True), sp.Symbol("root", real=True)
    arg = Arg("x", (3,), x)
    out = (Arg("y", (1,)), (x[0] + x[1] + x[2],))

    def member(name, layers, conditions):
        return FunctionDef(name, "", (arg,), layers, (Check(tuple(conditions), "OUTSIDE_DOMAIN"),), (out,))

    fns = [member("box", (((gap, (1 - x[0]) * (1 + x[0])),),), [gap, x[1]]),
           member("limits", (), [x[1] + 1, 1 - x[1], x[0] * x[2]]),
           member("rooted", (((root, sp.sqrt(x[2] ** 2 + 1)),),), [2 - root])]
    family, _ = lower_family("kernels", fns)
    covered = dict(family.covered)
    assert covered == {"box": frozenset({("x", 0)}), "limits": frozenset({("x", 1)})}


def _guard_order_faults(family) -> list:
    """Each member's steps in the family's order against its own kernel's (`family.own_steps`,
    each definition just before its first guard or store that needs it): a division,
    root or logarithm the family computes for a member after fewer of its guards than its own
    kernel does, and not proved defined by the guards passed (`defined_where`); and a symbol a
    member reads before the family has defined it for the member (or unpacked it)."""
    from nfgen.derivation.family import own_steps
    from nfgen.derivation.guards import _partial, defined_where
    from nfgen.derivation.ir import step_reads
    faults = []
    for m in family.members:
        before, passed = {}, 0
        for step in own_steps(m, family.steps, m):
            passed += isinstance(step, Guard)
            if isinstance(step, Let):
                before[step.symbol, step.expr] = passed
        known = {sym for sym, _, _, members in family.unpack if m in members}
        passed, facts, values = 0, [], {}
        for members, step in family.steps:
            if m not in members:
                continue
            unknown = step_reads(step) - known
            if unknown:
                faults.append((m, "reads before it is defined", sorted(map(str, unknown))))
            if isinstance(step, Guard):
                passed += 1
                facts += list(step.conditions) + [values[c] for c in step.conditions if c in values]
            elif isinstance(step, Let):
                known.add(step.symbol)
                values[step.symbol] = step.expr
                if (_partial(step.expr) and before[step.symbol, step.expr] > passed
                        and not defined_where(step.expr, frozenset(facts), values)):
                    faults.append((m, "computed ahead of its own guards", str(step.symbol)))
    return faults


@pytest.mark.parametrize("path", ["specs/buehler.yaml", "specs/planar.yaml", "specs/spatial.yaml", "specs/puma560.yaml",
                                  "tests/specs/joints_n3_m2.yaml"])
def test_no_member_computes_a_division_ahead_of_the_guards_its_own_kernel_has_first(path):
    """In every family of the committed specs and the three-joint box-torus, each member's steps
    in the family's order compute no division, root or logarithm after fewer of its guards than
    its own kernel does (unless the guards passed prove it defined), and read no symbol before
    the family defines it for that member (`_guard_order_faults`)."""
    problem = build_problem(load_spec(ROOT / path))
    derivation = derive(problem.spec, problem.geometry, problem.model)
    assert derivation.families
    for family in derivation.families:
        assert _guard_order_faults(family) == []
