"""The lens of a calibrated camera in the generated code (issue 34): the record render prints
and the composite `undistort_points` (raw pixels -> the ideal image of (10)), which every
function of the image calls first, so that pose_from_image, control_from_image, image_to_model
and position_step take the raw pixels a detector finds; camera_map stays the ideal image."""

from __future__ import annotations

from dataclasses import dataclass

from nfgen.derivation.composites import Composite
from nfgen.derivation.ir import Arg
from nfgen.lens.models import rational8
from nfgen.runtime.settings import LENS, LensSettings
from nfgen.spec.model import Spec


@dataclass(frozen=True)
class LensRecord:
    """``routine`` the runtime's undistortion (`undistort_rational` or `undistort_equidistant`),
    ``camera`` (fx, fy, cx, cy), ``coefficients`` as that routine takes them (the rational
    model's eight, or the equidistant's four), ``bound`` where the model was checked one-to-one
    (`nfgen.lens.ideal_box`), ``settings`` the iteration's (`runtime.settings.LENS`)."""

    model: str
    routine: str
    camera: tuple[float, float, float, float]
    coefficients: tuple[float, ...]
    bound: float
    points: int
    settings: LensSettings


def lens_record(spec: Spec, ny: int) -> LensRecord | None:
    lens = getattr(spec.camera, "lens", None)
    if lens is None:
        return None
    A = spec.camera.A
    equidistant = lens.model == "equidistant"
    return LensRecord(model=lens.model, routine="undistort_equidistant" if equidistant else "undistort_rational",
                      camera=(A[0][0], A[1][1], A[0][2], A[1][2]),
                      coefficients=tuple(lens.coefficients) if equidistant else rational8(lens.model, lens.coefficients),
                      bound=lens.bound, points=ny // 2, settings=LENS)


def lens_composites(record: LensRecord, ny: int) -> tuple[Composite, ...]:
    return (Composite("undistort_points", f"The ideal image (10) of raw pixels y_raw (u_1, v_1, ...): OpenCV's "
                      f"{record.model} model inverted by at most {record.settings.newton} Newton steps per point; "
                      "ERR_UNDISTORT where a point does not converge or lies beyond where the model is one-to-one.",
                      (Arg("y_raw", (ny,)),), (Arg("y", (ny,)),), runtime=(record.routine, "finite", "fill_nan"),
                      extra_ops=record.points * lens_ops(record)),)


def lens_ops(record: LensRecord) -> int:
    """A bound on the floating-point operations of one point's undistortion (+ - * / sqrt tan),
    read off the runtime's loop at its limit."""
    per_step = 60 if record.routine == "undistort_rational" else 30
    return 6 + record.settings.newton * per_step + 40
