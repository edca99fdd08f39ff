"""Table-driven unit tests of the printers (precedence, integer and half-integer powers, the pow
fallback), of `lowering.lower` (no temporary before its guard, guards in order, an empty domain
refused), of `symbolic.total_jacobian` (against SymPy's derivative of the inlined form), of
`matmul` (against SymPy's products) and of `read_roots`."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
import sympy as sp

from nfgen.derivation.ir import Arg, Check, FunctionDef, Guard, Let, Store, step_exprs
from nfgen.derivation.lowering import lower
from nfgen.derivation.op_count import count_ops
from nfgen.errors import DerivationError
from nfgen.harness import compile_shared
from nfgen.printing import CPrinter, PythonPrinter
from nfgen.printing.batch import BatchPrinter
from nfgen.printing.arithmetic import ArithmeticPrinting
from nfgen.printing.powers import printed_as_product
from nfgen.symbolic import inline, matmul, read_roots, total_jacobian
from support import ROOT

x, y = sp.symbols("x y", real=True)

#: expression, whether it prints without pow(), a C substring it must contain
POWERS = [
    (x ** 2, True, "x*x"),
    (x ** 3, True, "x*x*x"),
    (x ** -2, True, "1.0/(x*x)"),
    (x ** sp.Rational(3, 2), True, "x*sqrt(x)"),
    (x ** sp.Rational(-1, 2), True, "1.0/sqrt(x)"),
    (x ** sp.Rational(1, 2), True, "sqrt(x)"),
    (x ** sp.Float(2.0), True, "x*x"),
    (x ** sp.Float(2.5), True, "sqrt(x)"),
    (y / x ** 2, True, "y/(x*x)"),              # a product replacing a power keeps its parentheses
    ((x + y) ** 2, True, "(x + y)*(x + y)"),
    (-x ** 2, True, "-(x*x)"),
    (2 / (x + y) ** 3, True, "/((x + y)*(x + y)*(x + y))"),
    (x ** sp.Rational(1, 3), False, "pow(x, "),
    (x ** sp.Float(0.7), False, "pow(x, 0.7)"),
    (sp.sin(x) ** 2 * sp.cos(y) ** -1, True, "/cos(y)"),
]


@pytest.mark.parametrize("expr, no_pow, text", POWERS, ids=[str(e[0]) for e in POWERS])
def test_c_and_python_print_powers_as_the_table_says(expr, no_pow, text):
    c, py, batch = CPrinter().doprint(expr), PythonPrinter().doprint(expr), BatchPrinter().doprint(expr)
    assert ("pow(" not in c) == no_pow and ("pow(" not in py) == no_pow and ("power(" not in batch) == no_pow
    assert text in c, c
    values = {x: 1.7, y: 0.3}
    want = float(expr.subs(values))
    got_py = eval(py, {"math": math, "x": 1.7, "y": 0.3})
    got_batch = eval(batch, {"numpy": np, "x": np.array([1.7, 1.7]), "y": np.array([0.3, 0.3])})
    assert got_py == pytest.approx(want, rel=1e-14)
    np.testing.assert_allclose(got_batch, want, rtol=1e-14)


def test_c_printed_powers_evaluate_like_sympy(tmp_path):
    """Every entry of the table compiled as C (one file) and evaluated at points where x > 0."""
    printer = CPrinter()
    body = "\n".join(f"double f{i}(double x, double y) {{ (void)x; (void)y; return {printer.doprint(e)}; }}"
                     for i, (e, _, _) in enumerate(POWERS))
    source = tmp_path / "powers.c"
    source.write_text("#include <math.h>\n" + "\n".join(f"double f{i}(double x, double y);" for i in range(len(POWERS)))
                      + "\n" + body + "\n")
    lib = ctypes.CDLL(str(compile_shared(source, tmp_path)))
    for i, (e, _, _) in enumerate(POWERS):
        f = getattr(lib, f"f{i}")
        f.restype, f.argtypes = ctypes.c_double, [ctypes.c_double, ctypes.c_double]
        for xv, yv in ((1.7, 0.3), (0.2, 2.5), (3.0, -0.4)):
            want = complex(e.subs({x: xv, y: yv}).evalf())
            if want.imag == 0:
                assert f(xv, yv) == pytest.approx(want.real, rel=1e-14), (e, xv, yv)


def test_the_kernel_asks_the_printer_which_powers_are_products():
    assert printed_as_product((x + y) ** 2) and printed_as_product(sp.sin(x) ** sp.Rational(3, 2))
    assert not printed_as_product(x ** 2)                   # an atom base needs no name
    assert not printed_as_product((x + y) ** -1) and not printed_as_product(sp.sqrt(x + y))
    assert not printed_as_product((x + y) ** sp.Rational(1, 3))


def _kernel(bindings, checks, outputs):
    return lower(FunctionDef("f", "test", (Arg("x", (1,), (x,)),), bindings, checks,
                             tuple((Arg(f"o{i}", (1,)), (e,)) for i, e in enumerate(outputs))))


def test_no_temporary_before_its_guard():
    d = sp.Symbol("d", real=True)
    k = _kernel((((d, x - 1),),), (Check((d,), "OUTSIDE_DOMAIN"),), [1 / sp.sqrt(d) + sp.log(d) * sp.sqrt(d)])
    guard = next(i for i, s in enumerate(k.steps) if isinstance(s, Guard))
    for i, s in enumerate(k.steps):
        expr = s.expr if isinstance(s, (Let, Store)) else None
        if expr is not None and (expr.has(sp.sqrt(d)) or expr.has(sp.log(d)) or expr.atoms(sp.Pow)):
            assert i > guard, f"{s} computed before the guard d > 0"


def test_guards_keep_their_order_and_each_its_error():
    a, b = sp.symbols("a b", real=True)
    k = _kernel((((a, x + 2),), ((b, 1 / a),)), (Check((a,), "NOT_VISIBLE"), Check((b - 1,), "OUTSIDE_DOMAIN")),
                [b * b])
    guards = [s for s in k.steps if isinstance(s, Guard)]
    assert [g.error for g in guards] == ["NOT_VISIBLE", "OUTSIDE_DOMAIN"]
    first = k.steps.index(guards[0])
    assert all(not (isinstance(s, Let) and s.expr.has(1 / a)) for s in k.steps[:first])


def test_a_guard_that_never_holds_is_a_derivation_error():
    with pytest.raises(DerivationError, match="never satisfied"):
        _kernel((), (Check((sp.Integer(-1),), "OUTSIDE_DOMAIN"),), [x])


def test_a_guard_that_always_holds_is_dropped():
    k = _kernel((), (Check((sp.Integer(2),), "OUTSIDE_DOMAIN"),), [x + 1])
    assert not any(isinstance(s, Guard) for s in k.steps)
    assert any(isinstance(s, Store) for s in k.steps)


def test_total_jacobian_through_layers_equals_the_inlined_derivative(rng):
    q = sp.symbols("q0:3", real=True)
    a, b, c = sp.symbols("a b c", real=True)
    bindings = ((a, sp.sin(q[0]) * q[1]), (b, a ** 2 + sp.cos(q[2])), (c, sp.atan2(b, a) + q[0] * b))
    exprs = [c * a, b / (1 + a ** 2), sp.sqrt(1 + c ** 2)]
    jac = total_jacobian(exprs, q, bindings)
    direct = sp.Matrix([inline(e, bindings) for e in exprs]).jacobian(sp.Matrix(q))
    for _ in range(5):
        point = dict(zip(q, rng.uniform(0.2, 1.2, size=3)))
        got = np.array(inline(jac, bindings).subs(point).evalf(), dtype=float)
        want = np.array(direct.subs(point).evalf(), dtype=float)
        np.testing.assert_allclose(got, want, rtol=1e-12)


def test_total_jacobian_uses_a_known_closed_form():
    q = sp.symbols("q0:2", real=True)
    a = sp.Symbol("a", real=True)
    known = {a: sp.Matrix([[7, 0]])}          # a deliberately different "closed form" is used as given
    jac = total_jacobian([a * q[1]], q, ((a, q[0] ** 2),), known)
    assert sp.simplify(jac[0, 0] - 7 * q[1]) == 0 and sp.simplify(jac[0, 1] - a) == 0


def test_matmul_builds_sympys_products(rng):
    """symbolic.matmul gives the very expressions of SymPy's A * B (and A * B * C), zeros and
    numbers included, and refuses shapes that do not align."""
    q = sp.symbols("q0:3", real=True)
    pool = [sp.Integer(0), sp.Integer(1), sp.Float(0.5), sp.sin(q[0]), q[1] * q[2], sp.sqrt(1 + q[0] ** 2),
            -q[2], sp.atan2(q[1], q[0]) / 3]
    for _ in range(10):
        A, B, C = (sp.Matrix(r, c, [pool[i] for i in rng.integers(0, len(pool), r * c)])
                   for r, c in ((2, 3), (3, 4), (4, 1)))
        assert matmul(A, B) == A * B
        assert matmul(A, B, C) == A * B * C
    with pytest.raises(ValueError, match="do not align"):
        matmul(sp.eye(2), sp.eye(3))


def test_read_roots_reads_each_power_of_the_sum_as_one_of_the_root():
    """read_roots: with s = u^2 + v^2 -> r, s^-1 is r^-2, sqrt(s) is r, s^(3/2) is r^3 and s itself
    r^2 where it is a node of the expression (u s, not s flattened into a larger sum); other sums
    are left alone; with s -> 1 (an identity) every power of it is 1."""
    u, v, r = sp.symbols("u v r", real=True)
    s = u ** 2 + v ** 2
    expr = u / s + sp.sqrt(s) + v * s ** sp.Rational(3, 2) + u * s + 1 / (u ** 2 + 1)
    got = read_roots(expr, {s: r})
    assert sp.expand(got - (u / r ** 2 + r + v * r ** 3 + u * r ** 2 + 1 / (u ** 2 + 1))) == 0
    assert read_roots(u / s + sp.sqrt(s), {s: sp.Integer(1)}) == u + 1
    assert read_roots(sp.Matrix([u / s, v]), {s: r}) == sp.Matrix([u / r ** 2, v])


def _stock(printer_class: type) -> type:
    """``printer_class`` with SymPy's own dispatch, parentheses, sums and products (the methods
    that `ArithmeticPrinting` replaces, taken from the next class in its MRO that defines them)."""
    mro = printer_class.__mro__
    after = mro[mro.index(ArithmeticPrinting) + 1:]
    names = ("_print", "parenthesize", "_print_Add", "_print_Mul")
    return type(f"Stock{printer_class.__name__}", (printer_class,),
                {n: next(c.__dict__[n] for c in after if n in c.__dict__) for n in names})


def _random_expression(rng, depth=3):
    """A random expression of the kinds kernels hold: sums and products with signs, numbers,
    powers (integer, half-integer), quotients, sin/cos/atan2/sqrt, Min/Max (all real)."""
    a, b, c = sp.symbols("a b c", real=True)
    if depth == 0:
        return [a, b, c, sp.Integer(3), sp.Float(0.25), sp.Rational(-2, 3), -a][rng.integers(0, 7)]
    u, v = _random_expression(rng, depth - 1), _random_expression(rng, depth - 1)
    kind = rng.integers(0, 11)
    return [u + v, u - v, u * v, -u * v, u / (v * v + 2), u ** 2, (1 + u * u) ** sp.Rational(-3, 2),
            sp.sin(u) * sp.cos(v), sp.atan2(u, v), sp.Max(u, v, evaluate=False) - 2 * sp.Min(u, c, evaluate=False),
            sp.sqrt(1 + u * u) / (c * c + 1 - v)][kind]


@pytest.fixture(scope="module")
def kernel_expressions():
    """Every expression of the Buehler arm's kernel steps (as the printers get them: renamed by
    `lowering.renumber` without re-evaluation), and 120 random expressions."""
    from nfgen.derivation import derive
    from nfgen.pipeline import build_problem
    from nfgen.spec import load_spec

    problem = build_problem(load_spec(ROOT / "specs" / "buehler.yaml"))
    derivation = derive(problem.spec, problem.geometry, problem.model)
    exprs = [e for k in derivation.kernels for s in k.steps for e in step_exprs(s)]
    rng = np.random.default_rng(7)
    random = 0
    while random < 120:
        try:
            e = _random_expression(rng)
        except ValueError:          # Max/Min of a number that is not real (a zoo of 1/0)
            continue
        if not e.has(sp.zoo, sp.nan, sp.I):
            exprs.append(e)
            random += 1
    return exprs


def test_arithmetic_printing_prints_sympys_text(kernel_expressions):
    """`ArithmeticPrinting` (remembered dispatch and precedence, SymPy's sums and products) gives
    the stock printers' text, character for character, for every step of the Buehler arm's
    kernels and for random expressions, in every target's printer."""
    exprs = kernel_expressions
    for printer in (CPrinter, PythonPrinter, BatchPrinter):
        fast, stock = printer(), _stock(printer)()
        mismatched = [e for e in exprs if fast.doprint(e) != stock.doprint(e)]
        assert not mismatched, f"{printer.__name__}: {mismatched[:3]}"
    assert len(exprs) > 1000


def test_operation_counts_are_sympys(kernel_expressions):
    """`op_count.count_ops` (the manifest's ops, the expansion sizes of `lower`) gives
    `sympy.count_ops`'s number for every kernel expression of the Buehler arm, for random
    expressions, and for the corners of its rules: leading minus signs on sums and products,
    rational and float coefficients, a number times a sum (which SymPy distributes), powers
    with negative and half-integer exponents, Max, and relations and exp (counted by SymPy)."""
    a, b, c = sp.symbols("a b c", real=True)
    corners = [-(a + b), -a - b, -a + b, -2 * a * b, sp.Rational(-2, 3) * a / b, sp.Rational(2, 3) * (a + b) / c,
               -1.0 * a, sp.Float(-0.5) * a * (b + c), 2 * (a + b) / (c * c + 1), a ** -2 * b ** sp.Rational(-1, 2),
               -a ** sp.Rational(-3, 2), 1 / (a * b), sp.Max(a, b - c), sp.exp(a) * b, a ** b, sp.Integer(-3),
               sp.Rational(-1, 4), sp.Float(-2.5), sp.sin(-a) - sp.cos(b) / 3]
    exprs = kernel_expressions + corners
    mismatched = [(e, count_ops(e), sp.count_ops(e)) for e in exprs if count_ops(e) != sp.count_ops(e)]
    assert not mismatched, mismatched[:3]
    assert count_ops(a > b) == sp.count_ops(a > b)


def test_ordered_terms_are_sympys(kernel_expressions):
    """`arithmetic.ordered_terms` (the printers' order of a sum's terms, without evalf for the
    coefficients) is SymPy's `as_ordered_terms` on every sum in the Buehler arm's kernels and in
    random expressions, including sums of a positive number and a negative multiple (SymPy's
    special case) and coefficients that are Rationals, Floats and other numbers."""
    from nfgen.printing.arithmetic import ordered_terms

    a, b = sp.symbols("a b", real=True)
    sums = {s for e in kernel_expressions for s in sp.preorder_traversal(e) if isinstance(s, sp.Add)}
    sums |= {1 - 2 * a, sp.Rational(1, 3) - sp.Float(0.5) * a * b, sp.sqrt(2) * a + b, a - sp.pi * b + 3,
             sp.Float(1e-300) * a - b ** 2, -a - b}
    assert len(sums) > 300
    mismatched = [s for s in sums if ordered_terms(s) != s.as_ordered_terms()]
    assert not mismatched, mismatched[:3]


def test_renaming_without_evaluation_prints_as_renaming_with_it(kernel_expressions):
    """`ir.renamed_expr` (the renumbering of temporaries, rebuilt without SymPy's evaluation) prints
    every step of the Buehler arm's kernels, in every target, exactly as the renamed expression
    SymPy would build (``xreplace``): the printers sort sums, products and Min/Max arguments for
    themselves.  The renaming reverses the names' order, so every sum and product whose order
    depends on them is resorted.  On random expressions, where SymPy's evaluation may rewrite a
    renamed argument (cos(r1 - r2) as cos(r2 - r1)), the two take the same values."""
    from nfgen.derivation.ir import renamed_expr

    a, b, c = sp.symbols("a b c", real=True)
    steps, random = kernel_expressions[:-120], kernel_expressions[-120:]
    random += [sp.Max(a, b) + 1, sp.Min(sp.Max(a, -0.9), c), a * sp.Max(b, c) - sp.Abs(b - a)]
    names = sorted({s for e in steps + random for s in e.free_symbols}, key=lambda s: s.name)
    rename = {s: sp.Symbol(f"r{len(names) - i:04d}", real=True) for i, s in enumerate(names)}
    memo: dict = {}
    for printer in (CPrinter(), PythonPrinter(), BatchPrinter()):
        mismatched = [e for e in steps
                      if printer.doprint(renamed_expr(e, rename, memo)) != printer.doprint(e.xreplace(rename))]
        assert not mismatched, mismatched[:3]
    rng = np.random.default_rng(3)
    for e in random:
        at = {r: sp.Float(rng.uniform(-2, 2)) for r in rename.values()}
        got, want = complex(renamed_expr(e, rename, memo).xreplace(at)), complex(e.xreplace(rename).xreplace(at))
        assert abs(got - want) <= 1e-12 * (1 + abs(want)), e
