"""What every model space provides to the derivation."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.geometry import Condition
from nfgen.model_space.joint_limits import LimitBarrier
from nfgen.symbolic import Bindings


@dataclass(frozen=True)
class PoseChartMaps:
    """The maps of Example 3, where g = f o c^-1 holds the inverse camera map (Section 4.3).

    ``front`` are conditions on the pose symbols that make f defined (T_z > 0); ``from_pose``
    are intermediates in the pose symbols that end in the model coordinates z = f(H) (33);
    ``to_pose`` is f^-1(z) as a 4x4 matrix; ``from_q`` are the layers of intermediates from q
    to z = f(h(q)) (Section 5.3: D_q(f o h) = Df Dh); ``q_front`` are conditions on q before
    them.  ``body`` are the feature points centred at p_c, ``A`` the intrinsics and ``A_inv`` its
    inverse (exact, each entry rounded once), for c^-1;
    ``workspace`` f_1's constants (`pose_chart.WorkspaceFrame`) and ``rho`` the features' enclosing radius;
    ``model_metric`` Hess
    phi~(z*) (the command's metric is D(f o h)^T Hess phi~(z*) D(f o h) at the measured pose), and
    ``jacobian`` D_q(f o h) through ``from_q``.
    """

    front: tuple[Condition, ...]
    from_pose: Bindings
    to_pose: sp.Matrix
    from_q: tuple[Bindings, ...]
    q_front: tuple[Condition, ...]
    body: tuple[tuple[float, float], ...]
    A: tuple[tuple[float, ...], ...]
    A_inv: tuple[tuple[float, ...], ...]
    jacobian: sp.Matrix
    model_metric: tuple[tuple[float, ...], ...] = ()
    workspace: object = None
    rho: float = 0.0


@dataclass(frozen=True)
class ModelSpace:
    """Image space I_rho, model space Z, g: I_rho -> Z and the NF phi~: Z -> [0, 1].

    ``y`` and ``z`` are the symbols of image and model coordinates.  ``image_bindings`` are
    named intermediates in y (for example the gaps of Section 4.1.2) and ``image_space`` the
    conditions of the interior of I_rho, in y and those intermediates; ``model_bindings`` and
    ``interior`` are the same for Z in z.  ``image_to_model`` is g(y); ``nf`` is phi~ and
    ``nf_gradient`` the column Dphi~^T, both in z and the model intermediates (the gradient may
    come from another, equal form of phi~ that is smoother to differentiate).  A box-torus NF is
    phi~ = sigma(phi_bar) (37): ``phi_bar`` is the symbol of (36) and ``phi_bar_gradient`` its
    gradient in z, which the joint-limit terms ``limits`` of a chain (in q) are added to.
    ``goal_curvature`` are the eigenvalues of Hess phi(q*), ascending (empty where not computed),
    ``goal_hessian`` the matrix itself (exact, for `Kd: critical`);
    ``torus`` is m, the number of model coordinates on a circle (the last m of z).
    ``chart_bindings``, where given, are ``model_bindings`` as the functions of q read them (a
    circle's terms from the point whose atan2 the chart's angle is, `box_torus.circle_terms`);
    `of_q_bindings` is whichever applies.  ``roots`` are (sum of squares, the root of it the
    functions of q name), for their gradients to read each power of the sum as one of the root
    (`symbolic.read_roots`): the derivative of an angle atan2(S, C) divides by C^2 + S^2, which is
    r^2 for each circle the chart reads from a point (C, S) of length r (`box_torus.circle_terms`),
    and Example 3 adds its pose's (a unit column of a rotation, at a pose the chain computes); the
    gradient, whose layers name r and 1/r, then reads 1/r^2 as (1/r)^2 instead of dividing again.
    """

    kind: str
    y: tuple[sp.Symbol, ...]
    z: tuple[sp.Symbol, ...]
    image_bindings: Bindings
    image_space: tuple[Condition, ...]
    model_bindings: Bindings
    interior: tuple[Condition, ...]
    image_to_model: sp.Matrix
    nf: sp.Expr
    nf_gradient: sp.Matrix
    y_goal: tuple[float, ...]
    z_goal: tuple[float, ...]
    pose_chart: "PoseChartMaps | None" = None
    phi_bar: sp.Symbol | None = None
    phi_bar_gradient: sp.Matrix | None = None
    limits: "LimitBarrier | None" = None
    goal_curvature: tuple[float, ...] = ()
    #: Hess phi(q*) itself, rows of mpf at `exact.DIGITS` digits (box-torus model spaces; empty elsewhere)
    goal_hessian: tuple = ()
    torus: int = 0
    chart_bindings: Bindings | None = None
    roots: tuple[tuple[sp.Expr, sp.Expr], ...] = ()

    @property
    def of_q_bindings(self) -> Bindings:
        return self.model_bindings if self.chart_bindings is None else self.chart_bindings

    @property
    def nz(self) -> int:
        return len(self.z)
