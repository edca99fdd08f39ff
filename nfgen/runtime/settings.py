"""Every tuning constant of the numeric inverse camera map c^-1 (Section 4.3.2), in one place.

The C runtime files (`nfgen/runtime/c/*.c`) name them as tokens NFR_<NAME> that the C target
replaces by these values; the Python target, the manifest (`inverse_camera_map`) and the table
in docs/spec.md ("The inverse camera map") read the same object, and a test checks the table.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class PoseSettings:
    """The constants of c^-1: the pose from the image of N >= 4 coplanar points.

    ``coincident``: the image's mean distance from its centroid below this share of its scale
    (1 + |centroid|) is one point, no pose.  ``collinear``: the smaller eigenvalue of the
    normalised image scatter below this share of the larger is a line.  ``second_null``: a second
    eigenvalue of the DLT system A^T A below this share of the largest means the points fix no
    homography.  ``jacobi_sweeps`` and ``jacobi_tolerance``: the cyclic Jacobi eigensolver stops
    when the off-diagonal mass falls below the tolerance times the total, or after that many
    sweeps.  ``iterations``: Levenberg-Marquardt trials on the reprojection error, from the
    damping ``damping`` (x10 on a rejected trial, x0.1 on an accepted one) until it passes
    ``damping_limit``.  ``polish``: undamped Newton steps after it, each taken only while its
    largest entry is below ``polish_step``.  ``reprojection``: the pose is refused when its
    reprojection misses a point by more than this share of the image's size (the mean distance
    of the points from their centroid).  ``small_angle``: exp([w]x) by its series where
    |w|^2 < this.
    """

    coincident: float = 1e-12
    collinear: float = 1e-8
    second_null: float = 1e-10
    jacobi_sweeps: int = 64
    jacobi_tolerance: float = 1e-32
    iterations: int = 50
    damping: float = 1e-3
    damping_limit: float = 1e12
    polish: int = 3
    polish_step: float = 1e-6
    reprojection: float = 0.1
    small_angle: float = 1e-16

    def as_dict(self) -> dict:
        return asdict(self)

    def tokens(self) -> dict[str, str]:
        """NFR_<NAME> -> the C literal of each setting."""
        return {f"NFR_{k.upper()}": (str(v) if isinstance(v, int) else c_literal(v)) for k, v in asdict(self).items()}


def c_literal(value: float) -> str:
    """A double literal that reads back to ``value`` exactly (repr keeps a '.' or an exponent)."""
    text = repr(float(value))
    return text if ("." in text or "e" in text or "inf" in text or "nan" in text) else text + ".0"


POSE = PoseSettings()
