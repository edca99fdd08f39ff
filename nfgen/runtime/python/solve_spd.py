# requires:
"""Cholesky solves of 3, 6 and 8 unknowns, unrolled (the C runtime's solve_spd).

Pasted verbatim into generated Python modules after the line below that says so (nfgen.runtime);
above it, the names a generated module defines, so that this file imports and lints on its own."""

import math

# -- pasted into generated modules from here --

def _solve_spd3(m, b, tolerance):
    """x with m x = b for the 3 x 3 symmetric positive definite m (a flat row-major list) by
    Cholesky: the C runtime's nfr_solve_spd unrolled in floats, since numpy's per-call cost is most
    of a small solve.  None when a pivot is not above ``tolerance`` times its diagonal entry."""
    (
        m0_0, _, _,
        m1_0, m1_1, _,
        m2_0, m2_1, m2_2,
    ) = m
    d = m0_0
    if not (d > tolerance * m0_0 and d > 0.0):
        return None
    l0_0 = math.sqrt(d)
    l1_0 = m1_0 / l0_0
    l2_0 = m2_0 / l0_0
    d = m1_1 - l1_0 * l1_0
    if not (d > tolerance * m1_1 and d > 0.0):
        return None
    l1_1 = math.sqrt(d)
    l2_1 = (m2_1 - l2_0 * l1_0) / l1_1
    d = m2_2 - l2_0 * l2_0 - l2_1 * l2_1
    if not (d > tolerance * m2_2 and d > 0.0):
        return None
    l2_2 = math.sqrt(d)
    b0, b1, b2 = b
    x0 = b0 / l0_0
    x1 = (b1 - l1_0 * x0) / l1_1
    x2 = (b2 - l2_0 * x0 - l2_1 * x1) / l2_2
    x2 = x2 / l2_2
    x1 = (x1 - l2_1 * x2) / l1_1
    x0 = (x0 - l1_0 * x1 - l2_0 * x2) / l0_0
    return [x0, x1, x2]


def _solve_spd6(m, b, tolerance):
    """x with m x = b for the 6 x 6 symmetric positive definite m (a flat row-major list) by
    Cholesky: the C runtime's nfr_solve_spd unrolled in floats, since numpy's per-call cost is most
    of a small solve.  None when a pivot is not above ``tolerance`` times its diagonal entry."""
    (
        m0_0, _, _, _, _, _,
        m1_0, m1_1, _, _, _, _,
        m2_0, m2_1, m2_2, _, _, _,
        m3_0, m3_1, m3_2, m3_3, _, _,
        m4_0, m4_1, m4_2, m4_3, m4_4, _,
        m5_0, m5_1, m5_2, m5_3, m5_4, m5_5,
    ) = m
    d = m0_0
    if not (d > tolerance * m0_0 and d > 0.0):
        return None
    l0_0 = math.sqrt(d)
    l1_0 = m1_0 / l0_0
    l2_0 = m2_0 / l0_0
    l3_0 = m3_0 / l0_0
    l4_0 = m4_0 / l0_0
    l5_0 = m5_0 / l0_0
    d = m1_1 - l1_0 * l1_0
    if not (d > tolerance * m1_1 and d > 0.0):
        return None
    l1_1 = math.sqrt(d)
    l2_1 = (m2_1 - l2_0 * l1_0) / l1_1
    l3_1 = (m3_1 - l3_0 * l1_0) / l1_1
    l4_1 = (m4_1 - l4_0 * l1_0) / l1_1
    l5_1 = (m5_1 - l5_0 * l1_0) / l1_1
    d = m2_2 - l2_0 * l2_0 - l2_1 * l2_1
    if not (d > tolerance * m2_2 and d > 0.0):
        return None
    l2_2 = math.sqrt(d)
    l3_2 = (m3_2 - l3_0 * l2_0 - l3_1 * l2_1) / l2_2
    l4_2 = (m4_2 - l4_0 * l2_0 - l4_1 * l2_1) / l2_2
    l5_2 = (m5_2 - l5_0 * l2_0 - l5_1 * l2_1) / l2_2
    d = m3_3 - l3_0 * l3_0 - l3_1 * l3_1 - l3_2 * l3_2
    if not (d > tolerance * m3_3 and d > 0.0):
        return None
    l3_3 = math.sqrt(d)
    l4_3 = (m4_3 - l4_0 * l3_0 - l4_1 * l3_1 - l4_2 * l3_2) / l3_3
    l5_3 = (m5_3 - l5_0 * l3_0 - l5_1 * l3_1 - l5_2 * l3_2) / l3_3
    d = m4_4 - l4_0 * l4_0 - l4_1 * l4_1 - l4_2 * l4_2 - l4_3 * l4_3
    if not (d > tolerance * m4_4 and d > 0.0):
        return None
    l4_4 = math.sqrt(d)
    l5_4 = (m5_4 - l5_0 * l4_0 - l5_1 * l4_1 - l5_2 * l4_2 - l5_3 * l4_3) / l4_4
    d = m5_5 - l5_0 * l5_0 - l5_1 * l5_1 - l5_2 * l5_2 - l5_3 * l5_3 - l5_4 * l5_4
    if not (d > tolerance * m5_5 and d > 0.0):
        return None
    l5_5 = math.sqrt(d)
    b0, b1, b2, b3, b4, b5 = b
    x0 = b0 / l0_0
    x1 = (b1 - l1_0 * x0) / l1_1
    x2 = (b2 - l2_0 * x0 - l2_1 * x1) / l2_2
    x3 = (b3 - l3_0 * x0 - l3_1 * x1 - l3_2 * x2) / l3_3
    x4 = (b4 - l4_0 * x0 - l4_1 * x1 - l4_2 * x2 - l4_3 * x3) / l4_4
    x5 = (b5 - l5_0 * x0 - l5_1 * x1 - l5_2 * x2 - l5_3 * x3 - l5_4 * x4) / l5_5
    x5 = x5 / l5_5
    x4 = (x4 - l5_4 * x5) / l4_4
    x3 = (x3 - l4_3 * x4 - l5_3 * x5) / l3_3
    x2 = (x2 - l3_2 * x3 - l4_2 * x4 - l5_2 * x5) / l2_2
    x1 = (x1 - l2_1 * x2 - l3_1 * x3 - l4_1 * x4 - l5_1 * x5) / l1_1
    x0 = (x0 - l1_0 * x1 - l2_0 * x2 - l3_0 * x3 - l4_0 * x4 - l5_0 * x5) / l0_0
    return [x0, x1, x2, x3, x4, x5]


def _solve_spd8(m, b, tolerance):
    """x with m x = b for the 8 x 8 symmetric positive definite m (a flat row-major list) by
    Cholesky: the C runtime's nfr_solve_spd unrolled in floats, since numpy's per-call cost is most
    of a small solve.  None when a pivot is not above ``tolerance`` times its diagonal entry."""
    (
        m0_0, _, _, _, _, _, _, _,
        m1_0, m1_1, _, _, _, _, _, _,
        m2_0, m2_1, m2_2, _, _, _, _, _,
        m3_0, m3_1, m3_2, m3_3, _, _, _, _,
        m4_0, m4_1, m4_2, m4_3, m4_4, _, _, _,
        m5_0, m5_1, m5_2, m5_3, m5_4, m5_5, _, _,
        m6_0, m6_1, m6_2, m6_3, m6_4, m6_5, m6_6, _,
        m7_0, m7_1, m7_2, m7_3, m7_4, m7_5, m7_6, m7_7,
    ) = m
    d = m0_0
    if not (d > tolerance * m0_0 and d > 0.0):
        return None
    l0_0 = math.sqrt(d)
    l1_0 = m1_0 / l0_0
    l2_0 = m2_0 / l0_0
    l3_0 = m3_0 / l0_0
    l4_0 = m4_0 / l0_0
    l5_0 = m5_0 / l0_0
    l6_0 = m6_0 / l0_0
    l7_0 = m7_0 / l0_0
    d = m1_1 - l1_0 * l1_0
    if not (d > tolerance * m1_1 and d > 0.0):
        return None
    l1_1 = math.sqrt(d)
    l2_1 = (m2_1 - l2_0 * l1_0) / l1_1
    l3_1 = (m3_1 - l3_0 * l1_0) / l1_1
    l4_1 = (m4_1 - l4_0 * l1_0) / l1_1
    l5_1 = (m5_1 - l5_0 * l1_0) / l1_1
    l6_1 = (m6_1 - l6_0 * l1_0) / l1_1
    l7_1 = (m7_1 - l7_0 * l1_0) / l1_1
    d = m2_2 - l2_0 * l2_0 - l2_1 * l2_1
    if not (d > tolerance * m2_2 and d > 0.0):
        return None
    l2_2 = math.sqrt(d)
    l3_2 = (m3_2 - l3_0 * l2_0 - l3_1 * l2_1) / l2_2
    l4_2 = (m4_2 - l4_0 * l2_0 - l4_1 * l2_1) / l2_2
    l5_2 = (m5_2 - l5_0 * l2_0 - l5_1 * l2_1) / l2_2
    l6_2 = (m6_2 - l6_0 * l2_0 - l6_1 * l2_1) / l2_2
    l7_2 = (m7_2 - l7_0 * l2_0 - l7_1 * l2_1) / l2_2
    d = m3_3 - l3_0 * l3_0 - l3_1 * l3_1 - l3_2 * l3_2
    if not (d > tolerance * m3_3 and d > 0.0):
        return None
    l3_3 = math.sqrt(d)
    l4_3 = (m4_3 - l4_0 * l3_0 - l4_1 * l3_1 - l4_2 * l3_2) / l3_3
    l5_3 = (m5_3 - l5_0 * l3_0 - l5_1 * l3_1 - l5_2 * l3_2) / l3_3
    l6_3 = (m6_3 - l6_0 * l3_0 - l6_1 * l3_1 - l6_2 * l3_2) / l3_3
    l7_3 = (m7_3 - l7_0 * l3_0 - l7_1 * l3_1 - l7_2 * l3_2) / l3_3
    d = m4_4 - l4_0 * l4_0 - l4_1 * l4_1 - l4_2 * l4_2 - l4_3 * l4_3
    if not (d > tolerance * m4_4 and d > 0.0):
        return None
    l4_4 = math.sqrt(d)
    l5_4 = (m5_4 - l5_0 * l4_0 - l5_1 * l4_1 - l5_2 * l4_2 - l5_3 * l4_3) / l4_4
    l6_4 = (m6_4 - l6_0 * l4_0 - l6_1 * l4_1 - l6_2 * l4_2 - l6_3 * l4_3) / l4_4
    l7_4 = (m7_4 - l7_0 * l4_0 - l7_1 * l4_1 - l7_2 * l4_2 - l7_3 * l4_3) / l4_4
    d = m5_5 - l5_0 * l5_0 - l5_1 * l5_1 - l5_2 * l5_2 - l5_3 * l5_3 - l5_4 * l5_4
    if not (d > tolerance * m5_5 and d > 0.0):
        return None
    l5_5 = math.sqrt(d)
    l6_5 = (m6_5 - l6_0 * l5_0 - l6_1 * l5_1 - l6_2 * l5_2 - l6_3 * l5_3 - l6_4 * l5_4) / l5_5
    l7_5 = (m7_5 - l7_0 * l5_0 - l7_1 * l5_1 - l7_2 * l5_2 - l7_3 * l5_3 - l7_4 * l5_4) / l5_5
    d = m6_6 - l6_0 * l6_0 - l6_1 * l6_1 - l6_2 * l6_2 - l6_3 * l6_3 - l6_4 * l6_4 - l6_5 * l6_5
    if not (d > tolerance * m6_6 and d > 0.0):
        return None
    l6_6 = math.sqrt(d)
    l7_6 = (m7_6 - l7_0 * l6_0 - l7_1 * l6_1 - l7_2 * l6_2 - l7_3 * l6_3 - l7_4 * l6_4 - l7_5 * l6_5) / l6_6
    d = m7_7 - l7_0 * l7_0 - l7_1 * l7_1 - l7_2 * l7_2 - l7_3 * l7_3 - l7_4 * l7_4 - l7_5 * l7_5 - l7_6 * l7_6
    if not (d > tolerance * m7_7 and d > 0.0):
        return None
    l7_7 = math.sqrt(d)
    b0, b1, b2, b3, b4, b5, b6, b7 = b
    x0 = b0 / l0_0
    x1 = (b1 - l1_0 * x0) / l1_1
    x2 = (b2 - l2_0 * x0 - l2_1 * x1) / l2_2
    x3 = (b3 - l3_0 * x0 - l3_1 * x1 - l3_2 * x2) / l3_3
    x4 = (b4 - l4_0 * x0 - l4_1 * x1 - l4_2 * x2 - l4_3 * x3) / l4_4
    x5 = (b5 - l5_0 * x0 - l5_1 * x1 - l5_2 * x2 - l5_3 * x3 - l5_4 * x4) / l5_5
    x6 = (b6 - l6_0 * x0 - l6_1 * x1 - l6_2 * x2 - l6_3 * x3 - l6_4 * x4 - l6_5 * x5) / l6_6
    x7 = (b7 - l7_0 * x0 - l7_1 * x1 - l7_2 * x2 - l7_3 * x3 - l7_4 * x4 - l7_5 * x5 - l7_6 * x6) / l7_7
    x7 = x7 / l7_7
    x6 = (x6 - l7_6 * x7) / l6_6
    x5 = (x5 - l6_5 * x6 - l7_5 * x7) / l5_5
    x4 = (x4 - l5_4 * x5 - l6_4 * x6 - l7_4 * x7) / l4_4
    x3 = (x3 - l4_3 * x4 - l5_3 * x5 - l6_3 * x6 - l7_3 * x7) / l3_3
    x2 = (x2 - l3_2 * x3 - l4_2 * x4 - l5_2 * x5 - l6_2 * x6 - l7_2 * x7) / l2_2
    x1 = (x1 - l2_1 * x2 - l3_1 * x3 - l4_1 * x4 - l5_1 * x5 - l6_1 * x6 - l7_1 * x7) / l1_1
    x0 = (x0 - l1_0 * x1 - l2_0 * x2 - l3_0 * x3 - l4_0 * x4 - l5_0 * x5 - l6_0 * x6 - l7_0 * x7) / l0_0
    return [x0, x1, x2, x3, x4, x5, x6, x7]
