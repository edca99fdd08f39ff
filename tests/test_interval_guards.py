"""A guard's bounds on one symbol print as comparisons with the symbol (`printing.intervals`):
checked against the conditions' exact meaning and as printed before (``expr > 0.0`` each), on the doubles next to
both ends, far outside, inside and non-finite, in Python, numpy and compiled C: the same doubles
accepted."""

from __future__ import annotations

import ctypes
import math
import sys
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from nfgen.harness import compile_shared
from nfgen.printing import CPrinter, PythonPrinter
from nfgen.printing.batch import BatchPrinter
from nfgen.printing.intervals import bound, interval_tests
from support import doubles_around

x, w = sp.symbols("x w", real=True)

#: (a, b): the committed specs' joint limits, image edges and collars, and harder ones
INTERVALS = [(-1.2, 1.2), (-2.0, -0.2), (0.0, 528.0), (20.0, 508.0), (-4.0, -2.3), (0.2, 1.6),
             (-0.6841368083416923, 0.6841368083416923), (1e-300, 1e300), (-1e-10, 5.0), (3.0, 3.0 + 4e-15),
             (-7.25, 1e-3), (0.1, 0.30000000000000004), (-1e308, 1e308), (2.0 ** -1000, 2.0 ** -990),
             (None, 3.5), (-0.25, None), (None, 0.0), (0.0, None), (2.0, 1.0)]


def _conditions(a, b) -> list:
    """x > a and x < b as the kernel writes them (x - a > 0, b - x > 0; None: no bound), with a
    looser bound of each side the guard also holds, as a collar's guard holds an image edge."""
    out = []
    if a is not None:
        out += [x + sp.Float(-a) if a else x, x + sp.Float(-(a - 0.5 - abs(a) / 2))]
    if b is not None:
        out += [sp.Float(b) - x if b else -x, sp.Float(b + 0.5 + abs(b) / 2) - x]
    return out


def _as_printed_before(conditions) -> str:
    """The guard's text from the printers' plain form, each condition printed ``expr > 0.0``."""
    return " and ".join(f"{PythonPrinter().doprint(c)} > 0.0" for c in conditions)


def _points(a, b, rng) -> np.ndarray:
    ends = [v for v in (a, b) if v is not None]
    lo, hi = min(ends) - 1.0, max(ends) + 1.0
    inside = rng.uniform(lo / 2, hi / 2, 200) if math.isfinite(hi - lo) else rng.uniform(-1e300, 1e300, 200)
    pts = sum((doubles_around(v, 300) for v in ends), []) + list(inside) + [lo * 3, hi * 3, 0.0, -0.0, math.inf, -math.inf,
                                                              math.nan]
    # no subnormal values: a library built with -ffast-math (tests/test_c_hostile.py) sets the
    # process's flush-to-zero and denormals-are-zero modes, under which they compare as 0
    return np.array([p for p in pts if not 0 < abs(p) < sys.float_info.min], dtype=float)


def _exactly_inside(p: float, a, b) -> bool:
    """a < p < b in exact rational arithmetic (the conditions' meaning: x + k rounds to a double of
    the sign of the exact sum), whatever the process's floating-point modes."""
    if math.isnan(p):
        return False
    if math.isinf(p):
        return (a is None or p > 0) and (b is None or p < 0)
    return (a is None or Fraction(a) < Fraction(p)) and (b is None or Fraction(p) < Fraction(b))


def _no_subnormal_difference(p: float, a, b) -> bool:
    """p - a and b - p are 0, not finite, or normal doubles: where the conditions as printed
    before do not depend on the flush-to-zero mode either."""
    if not math.isfinite(p):
        return True
    return all(d == 0 or abs(d) >= Fraction(sys.float_info.min) for d in
               [Fraction(p) - Fraction(v) for v in (a, b) if v is not None])


@pytest.fixture(scope="module")
def c_tests(tmp_path_factory):
    """Each interval's printed C test compiled as int t<i>(double x)."""
    tmp = tmp_path_factory.mktemp("intervals")
    printer = CPrinter()
    body = [f"int t{i}(double x) {{ return {printer.guard_text(_conditions(a, b))}; }}"
            for i, (a, b) in enumerate(INTERVALS)]
    source = tmp / "intervals.c"
    source.write_text("#include <math.h>\n" + "\n".join(f"int t{i}(double x);" for i in range(len(INTERVALS)))
                      + "\n" + "\n".join(body) + "\n")
    lib = ctypes.CDLL(str(compile_shared(source, tmp)))
    out = []
    for i in range(len(INTERVALS)):
        f = getattr(lib, f"t{i}")
        f.restype, f.argtypes = ctypes.c_int, [ctypes.c_double]
        out.append(f)
    return out


@pytest.mark.parametrize("i", range(len(INTERVALS)), ids=[f"({a}, {b})" for a, b in INTERVALS])
def test_bounds_printed_as_comparisons_accept_the_same_doubles_as_the_conditions(i, c_tests, rng):
    a, b = INTERVALS[i]
    conditions = _conditions(a, b)
    assert interval_tests(conditions) == [(x, a, b)]            # one test, the looser bounds left out
    py_text, np_text = PythonPrinter().guard_text(conditions), BatchPrinter().guard_text(conditions)
    assert "- x" not in py_text and "x -" not in py_text and "x +" not in py_text, py_text
    before = _as_printed_before(conditions)
    points = _points(a, b, rng)
    want = np.array([_exactly_inside(float(p), a, b) for p in points])
    py = np.array([bool(eval(py_text, {"x": float(p)})) for p in points])
    batch = eval(np_text, {"numpy": np, "x": points})
    c = np.array([bool(c_tests[i](float(p))) for p in points])
    assert np.array_equal(py, want), (py_text, points[py != want][:4], py[py != want][:4])
    assert np.array_equal(batch, want) and np.array_equal(c, want)
    same = np.array([_no_subnormal_difference(float(p), a, b) for p in points])
    assert same.sum() > 100
    old = np.array([bool(eval(before, {"x": float(p)})) for p in points[same]])
    assert np.array_equal(old, want[same]), (before, points[same][old != want[same]][:4])
    if a is not None and b is not None and a < b:
        assert want.any() and not want[np.isnan(points)].any()      # the check holds something


def test_a_bound_another_implies_is_left_out_and_other_conditions_print_as_they_are():
    v = sp.Symbol("v", real=True)
    conditions = [x, x + sp.Float(-20.0), sp.Float(528.0) - x, sp.Float(508.0) - x, w - 1, x * w, 2 * w - 1,
                  v + sp.Float(1.5), sp.Float(1.5) - v]
    assert interval_tests(conditions) == [(x, 20.0, 508.0), (w, 1.0, None), x * w, 2 * w - 1, (v, -1.5, 1.5)]
    assert CPrinter().guard_text(conditions) == ("x > 20.0 && x < 508.0 && w > 1.0 && w*x > 0.0 && 2.0*w - 1.0 > 0.0"
                                                 " && fabs(v) < 1.5")
    assert PythonPrinter().guard_text(conditions[:4]) == "20.0 < x < 508.0"


def test_bound_reads_only_exact_bounds_of_a_symbol():
    assert bound(x) == (x, True, 0.0) and bound(-x) == (x, False, 0.0)
    assert bound(sp.Float(1.5) - x) == (x, False, 1.5) and bound(-x - sp.Float(0.2)) == (x, False, -0.2)
    assert bound(x + 2) == (x, True, -2.0)
    for c in (2 * x - 1, x * w, x + w, sp.sin(x) - 1, x ** 2 - 1, x + sp.oo):
        assert bound(c) is None, c
