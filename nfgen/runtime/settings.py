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
    (1 + |centroid|) is one point, no pose.  ``collinear``: the smaller eigenvalue of the image
    scatter below this share of the larger is a line.  ``singular``: a Cholesky pivot of the
    homography's 8 x 8 normal equations below this share of its diagonal entry means the points
    fix no homography.  ``gauss_newton``: at most this many trials of Gauss-Newton, with the
    structured secant term of NL2SOL, on the reprojection error from each of the two plane poses
    (IPPE): a bound on the work of every image.  ``converged``: after a kept step, a pose stops
    once the step left to take is below this (its largest entry, in radians and the body's length
    unit; far above rounding, so the count does not depend on compiler flags).  ``abandon``: the
    pose with the smaller starting error is refined first, and the other is abandoned once a kept
    step leaves its error above this many times the first's, or once it comes within ``same`` of
    the first (rotation entries, and the translation relative to the first's largest entry): one
    minimum.  ``reprojection``: the pose is refused when its reprojection misses a point by more
    than this share of the image's size (the mean distance of the points from their centroid).
    ``small_angle``: exp([w]x) by its series where |w|^2 < this.
    """

    coincident: float = 1e-12
    collinear: float = 1e-8
    singular: float = 1e-12
    gauss_newton: int = 8
    converged: float = 1e-6
    abandon: float = 2.0
    same: float = 1e-3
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


@dataclass(frozen=True)
class LensSettings:
    """The constants of the undistortion of raw pixels (issue 34, `nfgen.lens`).

    ``newton``: at most this many Newton steps from the distorted point itself (each solves the
    2 x 2 Jacobian of the rational model, or the 1-D equation theta_d(theta) of the equidistant
    one); ``step``: the iteration stops once a step is below this (normalised units, far above
    rounding).  ``tolerance``: the undistorted point is accepted only when its distortion lands
    within this many pixels of the raw one (in both coordinates), and lies within the radius
    where nfgen checked the model one-to-one; else the status ERR_UNDISTORT and NaN.
    """

    newton: int = 20
    step: float = 1e-15
    tolerance: float = 1e-9

    def as_dict(self) -> dict:
        return asdict(self)


LENS = LensSettings()
