"""A detector in the loop (issue 34): `nfgen simulate SPEC --render` renders the spec's tag at
every step into a synthetic image of the camera (its intrinsics, lens, resolution, blur and
sensor noise), detects it with OpenCV's ArucoDetector (subpixel corner refinement) and hands the
detected corners to the controller in place of the truth model's image.

The image: every raw pixel (centres at integers) is undistorted once per camera
(cv2.undistortPoints, or cv2.fisheye's), then, at each step, sent through the inverse of the
plate's homography A [r1 r2 t] to the tag's plate, a white square 1.25 times the marker's side
holding cv2.aruco.generateImageMarker's bitmap, and sampled there (cv2.remap, bilinear, on a
bitmap of 16 texels per marker cell); a mid-grey background, a Gaussian blur of ``blur`` px and
Gaussian noise of ``noise`` grey levels follow.  OpenCV (the `vision` extra) is needed here only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Texels per cell of the marker's bitmap, and the plate's side over the marker's.
TEXELS, PLATE = 16, 1.25


@dataclass
class Detection:
    """What the detector saw in one frame: ``corners`` (4, 2) raw pixels in ArucoDetector's
    order, or None where it found no marker of the spec's id."""

    corners: np.ndarray | None
    image: np.ndarray = field(repr=False)


class RenderedCamera:
    """The spec's camera looking at its tag, through OpenCV."""

    def __init__(self, truth, tag: dict, blur: float = 0.7, noise: float = 2.0):
        import cv2

        from nfgen.spec.validate.tags import DICTIONARIES

        if truth.lens is None and not hasattr(truth, "A"):
            raise ValueError("rendering needs a perspective camera")
        self.cv2, self.truth, self.blur, self.noise = cv2, truth, blur, noise
        self.size = float(tag["size"])
        self.id = int(tag["id"])
        self.dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, DICTIONARIES[tag["dictionary"]][0]))
        cells = self.dictionary.markerSize + 2
        side = cells * TEXELS
        marker = cv2.aruco.generateImageMarker(self.dictionary, self.id, side, borderBits=1)
        margin = int(round((PLATE - 1) / 2 * side))
        self.texture = np.full((side + 2 * margin, side + 2 * margin), 255, np.uint8)
        self.texture[margin:margin + side, margin:margin + side] = marker
        self.texels_per_metre = side / self.size
        self.offset = margin - 0.5 + side / 2          # the texel coordinate of the marker's centre
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self.detector = cv2.aruco.ArucoDetector(self.dictionary, params)
        width, height = (int(v) + 1 for v in truth.y_max)   # the sensor's pixel centres 0 .. W - 1
        self.shape = (height, width)
        u, v = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
        pixels = np.stack([u.ravel(), v.ravel()], 1).reshape(-1, 1, 2)
        A = truth.A
        if truth.lens is None:
            ideal = pixels
        elif truth.lens[0] == "equidistant":
            ideal = cv2.fisheye.undistortPoints(pixels, A, np.array(truth.lens[1]), R=np.eye(3), P=A)
        else:
            ideal = cv2.undistortPoints(pixels, A, np.array(truth.lens[1]), R=None, P=A)
        ideal = ideal.reshape(-1, 2)
        self.rays = np.stack([ideal[:, 0], ideal[:, 1], np.ones(len(ideal))], 1)   # homogeneous ideal pixels

    def render(self, q, rng: np.random.Generator) -> np.ndarray:
        """The raw 8-bit image at configuration q."""
        cv2 = self.cv2
        R, T = self.truth.pose(np.atleast_2d(q))
        R, T = R[0], T[0]
        # the plate z = 0 of the feature frame: ideal pixel ~ A [r1 r2 t] (x, y, 1)
        Hp = self.truth.A @ np.stack([R[:, 0], R[:, 1], T], 1)
        plane = self.rays @ np.linalg.inv(Hp).T
        w = plane[:, 2]
        front = w > 0
        x = np.where(front, plane[:, 0] / np.where(front, w, 1.0), -1e9)
        y = np.where(front, plane[:, 1] / np.where(front, w, 1.0), -1e9)
        # feature frame (x, y) -> the bitmap's texels: the marker upright with its y down the image
        mx = (x * self.texels_per_metre + self.offset).reshape(self.shape).astype(np.float32)
        my = (y * self.texels_per_metre + self.offset).reshape(self.shape).astype(np.float32)
        image = cv2.remap(self.texture, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=128)
        image = image.astype(float)
        if self.blur > 0:
            image = cv2.GaussianBlur(image, (0, 0), self.blur)
        if self.noise > 0:
            image = image + self.noise * rng.standard_normal(image.shape)
        return np.clip(np.rint(image), 0, 255).astype(np.uint8)

    def detect(self, image: np.ndarray) -> np.ndarray | None:
        corners, ids, _ = self.detector.detectMarkers(image)
        if ids is None:
            return None
        for c, i in zip(corners, ids.ravel()):
            if int(i) == self.id:
                return np.asarray(c, dtype=float).reshape(4, 2)
        return None

    def measure(self, q, rng: np.random.Generator) -> Detection:
        image = self.render(q, rng)
        return Detection(self.detect(image), image)


def annotate(image: np.ndarray, detected, truth_corners) -> np.ndarray:
    """An RGB copy of a frame with the truth's corners (green rings) and the detected ones (red
    crosses, numbered in ArucoDetector's order)."""
    import cv2

    rgb = cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)
    for k, (u, v) in enumerate(np.asarray(truth_corners).reshape(-1, 2)):
        cv2.circle(rgb, (int(round(u)), int(round(v))), 6, (0, 200, 0), 1, cv2.LINE_AA)
    if detected is not None:
        for k, (u, v) in enumerate(detected):
            cv2.drawMarker(rgb, (int(round(u)), int(round(v))), (230, 0, 0), cv2.MARKER_CROSS, 10, 1, cv2.LINE_AA)
            cv2.putText(rgb, str(k), (int(round(u)) + 5, int(round(v)) - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                        (230, 0, 0), 1, cv2.LINE_AA)
    return rgb


class DetectorLog:
    """One trial's detections: frames rendered, frames without the marker, and the detected
    corners' distance from the truth model's raw image (px); with ``keep_frames`` (a trial whose
    trace is kept) the first, the fifth and the last frame, for the plots."""

    def __init__(self, keep_frames: bool = False):
        self.frames, self.failures, self.errors, self.kept = 0, 0, [], {}
        self.keep_frames = keep_frames     # the trials whose traces the plots show, only

    def add(self, found: Detection, truth_y: np.ndarray, step: int) -> bool:
        self.frames += 1
        if self.keep_frames:               # the first frame, the fifth and the latest
            self.kept = {**{k: v for k, v in self.kept.items() if k in (1, 5)},
                         step: (found.image, found.corners, truth_y.copy())}
        if found.corners is None:
            self.failures += 1
            return False
        self.errors.append(np.linalg.norm(found.corners - truth_y.reshape(-1, 2), axis=1))
        return True

    def record(self) -> dict:
        e = np.concatenate(self.errors) if self.errors else np.zeros(0)
        return {"frames": self.frames, "detection_failures": self.failures,
                "corner_error_rms": float(np.sqrt(np.mean(e * e))) if len(e) else None,
                "corner_error_max": float(e.max()) if len(e) else None}


def detector_summary(report: dict) -> str:
    """The detector's line per controller: frames, failures, corner error against the truth model,
    and the smallest distance of a corner to the sensor's edge over every frame (raw pixels)."""
    lines = []
    for law, block in report["controllers"].items():
        recs = block["per_trial"]
        frames = sum(r["detector"]["frames"] for r in recs)
        failures = sum(r["detector"]["detection_failures"] for r in recs)
        rms = [r["detector"]["corner_error_rms"] for r in recs if r["detector"]["corner_error_rms"] is not None]
        worst = [r["detector"]["corner_error_max"] for r in recs if r["detector"]["corner_error_max"] is not None]
        margin = min(r["min_fov_margin"] for r in recs)
        lines.append(f"{law}: {frames} frames rendered and detected, {failures} without the marker; corner error "
                     f"vs the truth model: RMS {np.sqrt(np.mean(np.square(rms))) if rms else float('nan'):.3f} px, "
                     f"max {max(worst) if worst else float('nan'):.3f} px; every corner on the sensor, "
                     f"closest {margin:.1f} px from its edge" if margin > 0 else
                     f"{law}: a corner left the sensor (margin {margin:.1f} px)")
    return "\n".join(lines)


def frames_figure(traces) -> bytes:
    """The first, a middle and the last kept frame of the first trial, with the truth's corners
    (green rings) and the detected ones (red crosses, numbered in ArucoDetector's order)."""
    from nfgen.simulate import plots

    frames = traces[0]["frames"]
    steps = sorted(frames)
    picked = [steps[0], steps[len(steps) // 2], steps[-1]] if len(steps) >= 3 else steps
    fig, axes = plots._figure(1, len(picked), figsize=(4.2 * len(picked), 3.4))
    for ax, k in zip(np.atleast_1d(axes), picked):
        image, detected, truth_y = frames[k]
        ax.imshow(annotate(image, detected, truth_y))
        ax.set_title(f"step {k}" + (" (no marker found)" if detected is None else ""), fontsize=9)
        ax.set_axis_off()
    fig.suptitle("nfgen simulate --render: rendered frames, detected corners (red) and truth (green)", fontsize=9)
    fig.tight_layout()
    return plots._png(fig)
