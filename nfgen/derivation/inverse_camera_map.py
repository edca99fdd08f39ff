"""The record of the inverse camera map c^-1 (Section 4.3.2) that the derivation hands render:
every constant the generated `pose_from_image` and `position_step` print, computed here once, so
that render only lays them out (docs/extending.md, "Render prints, it does not compute")."""

from __future__ import annotations

from dataclasses import dataclass

from nfgen.derivation.composites import pose_from_points_ops
from nfgen.derivation.position_command import POSITION_COMMAND, position_step_size
from nfgen.model_space import ModelSpace
from nfgen.runtime.settings import POSE, PoseSettings
from nfgen.spec.model import Spec


@dataclass(frozen=True)
class InverseCameraMap:
    """c^-1 of a spec whose g holds it: ``body`` the feature points (centred at p_c, N x 2),
    ``A`` the intrinsics (8) and ``A_inv`` their inverse (exact, rounded once: `exact`), the
    runtime's ``settings`` (`runtime.settings.POSE`), the position command's ``step`` alpha,
    line-search ``halvings``, ``margin`` and ``recovery_band`` (`position_command`), and ``ops``,
    the bound on the floating-point operations of one pose from N points (`pose_from_points_ops`)."""

    body: tuple[tuple[float, float], ...]
    A: tuple[tuple[float, ...], ...]
    A_inv: tuple[tuple[float, ...], ...]
    settings: PoseSettings
    step: float
    halvings: int
    margin: tuple[float, ...]
    recovery_band: tuple[float, ...]
    ops: int


def inverse_camera_map(spec: Spec, model: ModelSpace) -> InverseCameraMap | None:
    """The record of ``model``'s c^-1, or None where g does not hold one (Examples 1 and 2)."""
    chart = model.pose_chart
    if chart is None:
        return None
    return InverseCameraMap(body=tuple(chart.body), A=chart.A, A_inv=chart.A_inv, settings=POSE,
                            step=position_step_size(spec), halvings=POSITION_COMMAND.halvings,
                            margin=POSITION_COMMAND.margin, recovery_band=POSITION_COMMAND.recovery_band,
                            ops=pose_from_points_ops(len(chart.body), POSE))
