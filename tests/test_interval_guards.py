"""A guard's two bounds on one symbol print as one comparison |x - m| < h (`printing.intervals`):
checked against the two conditions themselves, a < x < b in exact double comparisons, on the
doubles next to both ends, far outside, inside and non-finite, in Python, numpy and compiled C."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
import sympy as sp

from nfgen.harness import compile_shared
from nfgen.printing import CPrinter, PythonPrinter
from nfgen.printing.batch import BatchPrinter
from nfgen.printing.intervals import bound, interval_tests

x, w = sp.symbols("x w", real=True)

#: (a, b): the committed specs' joint limits, image edges and collars, and harder ones
INTERVALS = [(-1.2, 1.2), (-2.0, -0.2), (0.0, 528.0), (20.0, 508.0), (-4.0, -2.3), (0.2, 1.6),
             (-0.6841368083416923, 0.6841368083416923), (1e-300, 1e300), (-1e-10, 5.0), (3.0, 3.0 + 4e-15),
             (-7.25, 1e-3), (0.1, 0.30000000000000004), (-1e308, 1e308), (2.0 ** -1000, 2.0 ** -990)]


def _conditions(a: float, b: float) -> list:
    """x > a and x < b as the kernel writes them (x - a > 0, b - x > 0)."""
    return [x + sp.Float(-a) if a else x, sp.Float(b) - x]


def _near(v: float, steps: int = 300) -> list[float]:
    out, up, down = [v], v, v
    for _ in range(steps):
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        out += [up, down]
    return out


def _points(a: float, b: float, rng) -> np.ndarray:
    inside = rng.uniform(a, b, 200) if math.isfinite(b - a) else rng.uniform(a / 2, b / 2, 200)
    pts = _near(a) + _near(b) + list(inside) + [a / 2 + b / 2, -abs(a) * 3 - 1, abs(b) * 3 + 1, 0.0, -0.0,
                                                 math.inf, -math.inf, math.nan, 5e-324, -5e-324]
    return np.array(pts, dtype=float)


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


@pytest.mark.parametrize("i", range(len(INTERVALS)), ids=[f"({a:g}, {b:g})" for a, b in INTERVALS])
def test_one_comparison_accepts_no_double_outside_the_bounds_and_refuses_only_at_their_ends(i, c_tests, rng):
    a, b = INTERVALS[i]
    conditions = _conditions(a, b)
    tests = interval_tests(conditions)
    assert len(tests) == 1 and not isinstance(tests[0], sp.Expr), tests      # one comparison
    py_text, np_text = PythonPrinter().guard_text(conditions), BatchPrinter().guard_text(conditions)
    assert " and " not in py_text and "abs(" in py_text
    points = _points(a, b, rng)
    want = np.array([a < p < b for p in points])                # the two conditions, exact
    py = np.array([bool(eval(py_text, {"x": float(p)})) for p in points])
    batch = eval(np_text, {"numpy": np, "x": points})
    c = np.array([bool(c_tests[i](float(p))) for p in points])
    assert np.array_equal(py, batch) and np.array_equal(py, c)   # the three targets alike
    assert not np.any(py & ~want), points[py & ~want]           # never accepts outside (a, b)
    lost = points[want & ~py]
    _, m, h = tests[0]
    ulp = math.ulp(max(abs(m), h))
    assert np.all(np.minimum(lost - a, b - lost) <= 2 * ulp), lost   # refuses only within ulps of an end
    assert py[np.abs(points - m) <= h / 2].all()                 # and the middle of the interval


def test_a_bound_another_implies_is_left_out_and_one_sided_conditions_print_as_they_are():
    conditions = [x, x + sp.Float(-20.0), sp.Float(528.0) - x, sp.Float(508.0) - x, w - 1, x * w, 2 * w - 1]
    tests = interval_tests(conditions)
    assert tests[0][0] == x and tests[0][1:] == (264.0, 244.0)        # the collar, not the image edges
    assert tests[1:] == [w - 1, x * w, 2 * w - 1]                     # one-sided, a product, a scaled symbol
    text = "fabs(x - 264.0) < 244.0 && w - 1.0 > 0.0 && w*x > 0.0 && 2.0*w - 1.0 > 0.0"
    assert CPrinter().guard_text(conditions) == text
    assert interval_tests([x - 2, 1 - x]) == [x - 2, 1 - x]           # an empty interval stays as written


def test_bound_reads_only_exact_bounds_of_a_symbol():
    assert bound(x) == (x, True, 0.0) and bound(-x) == (x, False, 0.0)
    assert bound(sp.Float(1.5) - x) == (x, False, 1.5) and bound(-x - sp.Float(0.2)) == (x, False, -0.2)
    assert bound(x + 2) == (x, True, -2.0)
    for c in (2 * x - 1, x * w, x + w, sp.sin(x) - 1, x ** 2 - 1, x + sp.oo):
        assert bound(c) is None, c
