"""Joint limits as obstacles of the navigation function.

For a chain, D is c^-1(I_rho) *within the joint limits*, so part of dD is made of limit faces.
The NF of the model space only rises to 1 on the faces of the visible set (footnote 13 of the
paper leaves the limits out), and the gradient flow can leave D through a limit.  nfgen adds to
phi-bar of (36) a barrier beta(q) that is zero over the middle of every limited joint's range
and infinite at its ends, and takes phi = sigma(phi-bar + beta), sigma(x) = x / (1 + x) as in (37).

With s_j = (2 q_j - lo_j - hi_j) / (hi_j - lo_j) in (-1, 1) and the band 1 - c_j < |s_j| < 1
next to each limit (c_j = the spec's `limit_band`, narrowed to 1 - |s_j*| when the goal lies in
it), u_j = max(0, (|s_j| - 1 + c_j) / c_j) in [0, 1) and

    beta(q) = lambda sum_j u_j^3 / (1 - u_j).

Why this is an NF on D (Definition 1):
- beta >= 0, and beta = 0 wherever every joint is out of its bands, the goal included; phi = 0
  only at q*, since phi-bar o g o c vanishes only there (g o c is one-to-one on D).
- u^3 / (1 - u) has value, first and second derivative 0 at u = 0, so phi is C^2, and Hess phi(q*)
  is that of the paper's phi~ o g o c (the goal is never inside a band): the step-size rule and
  the rates near q* are unchanged.
- beta -> infinity at each limit face, so phi -> 1 uniformly on every face of dD (Appendix A's
  argument, with the limits as faces), and the flow cannot reach dD (Proposition 1).
- Away from the bands phi is exactly the paper's NF, with its critical points (the goal and, for
  a box-torus space, the 2^m - 1 saddles of Proposition 4).  Inside a band the barrier pushes
  along -e_j only, outward-increasing: a critical point there needs the model NF's gradient to
  point through the limit (d phi-bar / dq_j < 0 towards the face) and vanish along the face.
  That cannot be ruled out in general (a limit face that cuts a sublevel set whose downhill side
  lies beyond it, in Koditschek-Rimon's terms); the tests look for such points by gradient flows
  from hundreds of starts on every committed spec with limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.symbolic import Bindings, constant

#: Default width of the band next to each limit where beta acts, as a share of the half-range.
DEFAULT_BAND = 0.25


@dataclass(frozen=True)
class LimitBarrier:
    """beta(q) and its gradient through named intermediates (``bindings``, in q only).

    ``beta`` is the symbol of beta(q), ``gradient`` the column d beta / dq (NQ) and ``bands``
    the band width c_j of each limited joint (None for a free joint).
    """

    bindings: Bindings
    beta: sp.Symbol
    gradient: sp.Matrix
    bands: tuple[float | None, ...]


def _positive_part(x):
    """max(0, x) as (x + |x|) / 2: no branch in the generated code."""
    return (x + sp.Abs(x)) / 2


def limit_barrier(q, limits, goal_q, gain: float, band: float = DEFAULT_BAND) -> LimitBarrier | None:
    """The joint-limit terms for the joints with ``limits`` (None for a free joint)."""
    limited = [(j, lim) for j, lim in enumerate(limits) if lim is not None]
    if not limited:
        return None
    beta = sp.Symbol("beta_limits", real=True)
    bindings, terms, bands = [], [], [None] * len(q)
    gradient = sp.zeros(len(q), 1)
    lam = constant(gain)
    for j, (lo, hi) in limited:
        width = hi - lo
        s_goal = (2 * goal_q[j] - lo - hi) / width
        c = min(band, 1.0 - abs(s_goal))          # the goal stays where beta = 0 to second order
        bands[j] = c
        # 1 - s and 1 + s from the differences hi - q and q - lo that D's test uses, so they are
        # positive exactly where the limit conditions hold.  The differences are named before they
        # are scaled: SymPy would expand 0.8 (2.8 - q) into 2.24 - 0.8 q, which rounds to 0 at the
        # double just below 2.8, where D's test still holds (the UR5's wrist_2: phi was NaN there)
        room_hi, room_lo, below, above, u_hi, u_lo, inv_below, inv_above = (
            sp.Symbol(f"{name}{j}", real=True)
            for name in ("room_below_limit", "room_above_limit", "below_limit", "above_limit", "band_hi", "band_lo",
                         "inv_below_limit", "inv_above_limit"))
        C = sp.Float(c)
        scale = constant(2 / width)
        bindings += [(room_hi, sp.Float(hi) - q[j]), (room_lo, q[j] - sp.Float(lo)),
                     (below, room_hi * scale if scale != 1 else room_hi),
                     (above, room_lo * scale if scale != 1 else room_lo),
                     (u_hi, _positive_part(C - below) / C), (u_lo, _positive_part(C - above) / C),
                     # 1 / d named: beta and its gradient read it three times (one division, not three)
                     (inv_below, 1 / below), (inv_above, 1 / above)]
        # u / (1 - u) with 1 - u = (1 - |s|) / c where u > 0; u^3 c / (1 -+ s) (0 where u = 0)
        terms += [u_hi ** 3 * C * inv_below, u_lo ** 3 * C * inv_above]
        # d/dq_j of u^3 c / d, d = 1 -+ s, du/dq = +-(2 / width) / c: +-(2 / width) u^2 (3 / d + c u / d^2)
        k = constant(2 / width)
        gradient[j] = lam * k * (u_hi ** 2 * inv_below * (3 + C * u_hi * inv_below)
                                 - u_lo ** 2 * inv_above * (3 + C * u_lo * inv_above))
    bindings.append((beta, lam * sp.Add(*terms)))
    return LimitBarrier(tuple(bindings), beta, gradient, tuple(bands))
