"""The numeric kinematics the validator uses (nfgen/geometry/elementary_numbers.py,
nfgen/geometry/axis_alignment.py), against SymPy's symbolic transforms and closed-form alignments."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import sympy as sp

from nfgen.geometry.axis_alignment import aligned_angles, snap_angle
from nfgen.geometry.elementary_numbers import exact_elementary, numeric_elementary
from nfgen.geometry.kinematics import elementary
from nfgen.spec.model import Elementary, Value

KINDS = ("rot_x", "rot_y", "rot_z", "trans_x", "trans_y", "trans_z")


@pytest.mark.parametrize("kind", KINDS)
def test_numeric_transforms_are_the_symbolic_ones(kind, rng):
    xs = rng.uniform(-3, 3, 7)
    stacked = numeric_elementary(kind, xs)
    assert stacked.shape == (7, 4, 4)
    for x, H in zip(xs, stacked):
        symbolic = np.array(elementary(kind, sp.Float(x)).evalf(30), dtype=float)
        assert np.allclose(H, symbolic, rtol=0, atol=1e-15)
        assert np.array_equal(numeric_elementary(kind, x), H)       # a scalar is one matrix


@pytest.mark.parametrize("kind", KINDS)
def test_exact_transforms_round_cos_and_sin_once(kind, rng):
    for x in rng.uniform(-3, 3, 20):
        H = exact_elementary(kind, float(x))
        assert all(isinstance(v, (Fraction, float)) for row in H for v in row)
        assert np.allclose(np.array(H, dtype=float), numeric_elementary(kind, x), rtol=0, atol=2e-16)
        if kind.startswith("rot"):
            i = {"rot_x": 1, "rot_y": 2, "rot_z": 0}[kind]
            with mpmath.workdps(60):
                assert float(H[i][i]) == float(mpmath.cos(mpmath.mpf(float(x))))


def _wrist(middle_offset: float = 0.0):
    """rot_z(q4) rot_y(q5 + offset) rot_z(q6): the axes of q4 and q6 line up at q5 = -offset, pi - offset."""
    return (Elementary("rot_z", Value(0.0, "q4")), Elementary("rot_y", Value(middle_offset, "q5")),
            Elementary("rot_z", Value(0.0, "q6")))


@pytest.mark.parametrize("offset", [0.0, 0.3, -1.2])
def test_a_spherical_wrist_aligns_where_its_middle_joint_is_straight(offset):
    found = aligned_angles(_wrist(offset), 0, 2, 1)
    assert len(found) == 2
    for want in (-offset, math.pi - offset):      # on the circle: pi and -pi are one angle
        assert min(abs(math.remainder(a - want, 2 * math.pi)) for a in found) < 1e-7, (found, want)


def test_axes_apart_never_align_and_shared_axes_always_do():
    offset_wrist = (Elementary("rot_z", Value(0.0, "q4")), Elementary("trans_x", Value(0.1)),
                    Elementary("rot_y", Value(0.0, "q5")), Elementary("rot_z", Value(0.0, "q6")))
    assert aligned_angles(offset_wrist, 0, 3, 2) == []          # an offset keeps the lines apart
    neighbours = (Elementary("rot_z", Value(0.0, "q1")), Elementary("trans_z", Value(0.2)),
                  Elementary("rot_z", Value(0.0, "q2")))
    assert all(math.isnan(a) for a in aligned_angles(neighbours, 0, 2, None))   # one line, always


def test_snap_removes_scan_rounding_near_zero_and_pi():
    assert snap_angle(3e-10) == 0.0 and snap_angle(math.pi - 1e-10) == math.pi and snap_angle(-math.pi + 5e-10) == -math.pi
    assert snap_angle(0.1) == 0.1 and snap_angle(2e-9) == 2e-9
