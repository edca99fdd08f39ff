"""c^-1 on the corners a detector finds (issue 34, item 5): the generated pose_from_image against
cv2.solvePnP with SOLVEPNP_IPPE_SQUARE, IPPE, ITERATIVE and SQPNP, on the same frames of a tag
spec rendered through its lens and detected by ArucoDetector (`simulate.rendering`), against
the truth model's pose.

Each peer is given its best form: the raw corners with the lens's coefficients (solvePnP
undistorts them itself; an equidistant lens's corners are undistorted by cv2.fisheye first),
and IPPE_SQUARE the marker's corners in its own frame and order (x right, y up: the feature
frame turned half a turn about x); OpenCV is timed from Python (its binding adds about a
microsecond per call), nfgen's C from a C program.  Reported per method: the rotation error (degrees) and the
translation error (mm) -- median, 95th percentile, worst -- the frames it refused, its flips
and its time per call.  A flip is the planar ambiguity's wrong branch: the estimated face
normal closer to the true normal's mirror image about the line of sight than to the true
normal (counted where the two are more than 2 degrees apart, elsewhere the branches coincide).
"""

from __future__ import annotations

import timeit
from pathlib import Path

import numpy as np

#: The branches of the planar ambiguity are told apart where their normals differ by more than this.
AMBIGUITY_DEG = 2.0


def rendered_frames(spec_path: Path, py, n: int, rng: np.random.Generator):
    """(q, detected corners, R, T) of n frames at configurations of D: the tag rendered through the
    spec's lens and detected (frames without a detection are drawn again)."""
    from nfgen.harness import sample_domain
    from nfgen.simulate.problem import truth_spec
    from nfgen.simulate.rendering import RenderedCamera
    from nfgen.simulate.truth import Truth

    spec = truth_spec(Path(spec_path).read_text(), spec_path)
    truth = Truth(spec)
    camera = RenderedCamera(truth, spec["features"])
    qs, corners = [], []
    while len(qs) < n:
        for q in sample_domain(py, n, rng, 0.15):
            found = camera.measure(q, rng).corners
            if found is not None and len(qs) < n:
                qs.append(q)
                corners.append(found.ravel())
    q = np.array(qs)
    R, T = truth.pose(q)
    return q, np.array(corners), R, T, truth


def _opencv_methods(truth, size: float):
    import cv2

    A = truth.A
    model, k = truth.lens if truth.lens is not None else (None, None)
    D = None if model in (None, "equidistant") else np.array(k)
    objects = np.ascontiguousarray(truth.body_points, dtype=float)
    h = size / 2
    square = np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
    flip_x = np.diag([1.0, -1.0, -1.0])

    def prepare(y):
        points = y.reshape(-1, 1, 2)
        if model == "equidistant":
            points = cv2.fisheye.undistortPoints(points, A, np.array(k), R=np.eye(3), P=A)
        return np.ascontiguousarray(points, dtype=float)

    def method(flag, obj, to_body):
        def pose(points):
            ok, rvec, tvec = cv2.solvePnP(obj, points, A, D, flags=flag)
            if not ok:
                return None
            return cv2.Rodrigues(rvec)[0] @ to_body, tvec.ravel()
        return pose

    return prepare, {
        "opencv-ippe-square-python": method(cv2.SOLVEPNP_IPPE_SQUARE, square, flip_x),
        "opencv-ippe-python": method(cv2.SOLVEPNP_IPPE, objects, np.eye(3)),
        "opencv-iterative-python": method(cv2.SOLVEPNP_ITERATIVE, objects, np.eye(3)),
        "opencv-sqpnp-python": method(cv2.SOLVEPNP_SQPNP, objects, np.eye(3)),
    }


def errors(R_est, t_est, R, T) -> tuple[float, float, bool | None]:
    """(rotation error in degrees, translation error in mm, flipped: None where no ambiguity)."""
    c = (np.trace(R_est.T @ R) - 1) / 2
    rot = float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
    trans = float(np.linalg.norm(t_est - T) * 1000)
    n, v = R[:, 2], T / np.linalg.norm(T)
    mirror = 2 * (n @ v) * v - n
    angle = lambda a, b: float(np.degrees(np.arccos(np.clip(a @ b, -1.0, 1.0))))  # noqa: E731
    if angle(n, mirror) <= AMBIGUITY_DEG:
        return rot, trans, None
    return rot, trans, angle(R_est[:, 2], mirror) < angle(R_est[:, 2], n)


def compare(py, corners, R, T, truth, size: float, rounds: int = 3, c_module=None, c_ns=None) -> dict:
    """method -> {rotation_deg: {median, p95, max}, translation_mm: {...}, refused, flips,
    ambiguous, ns_per_call} for nfgen-python (and nfgen-c, given its `CModule` and its time per
    call from `c_ns_per_call`) and the four solvePnP methods, on the same frames."""
    prepare, methods = _opencv_methods(truth, size)

    def nfgen(y):
        H = py.pose_from_image(y)
        return None if not np.all(np.isfinite(H)) else (H[:3, :3], H[:3, 3])

    def nfgen_c(y):
        rc, H = c_module.call("pose_from_image", y)
        return None if rc != 0 else (H[:3, :3], H[:3, 3])

    impls = {"nfgen-python": (nfgen, lambda y: y)}
    if c_module is not None:
        impls["nfgen-c"] = (nfgen_c, lambda y: y)
    impls.update({name: (fn, prepare) for name, fn in methods.items()})
    out = {}
    for name, (fn, prep) in impls.items():
        rot, trans, flips, ambiguous, refused = [], [], 0, 0, 0
        inputs = [prep(y) for y in corners]
        for x, Ri, Ti in zip(inputs, R, T):
            got = fn(x)
            if got is None:
                refused += 1
                continue
            r, t, flipped = errors(got[0], got[1], Ri, Ti)
            rot.append(r)
            trans.append(t)
            if flipped is not None:
                ambiguous += 1
                flips += bool(flipped)
        few = inputs[: min(len(inputs), 50)]
        seconds = c_ns * 1e-9 if name == "nfgen-c" else \
            min(timeit.repeat(lambda: [fn(x) for x in few], number=1, repeat=rounds)) / len(few)
        stats = lambda v: {"median": float(np.median(v)), "p95": float(np.percentile(v, 95)),  # noqa: E731
                           "max": float(np.max(v))} if v else None
        out[name] = {"rotation_deg": stats(rot), "translation_mm": stats(trans), "refused": refused, "flips": flips,
                     "ambiguous": ambiguous, "frames": len(corners), "ns_per_call": seconds * 1e9}
    return out


def pose_peer_rows(spec_path: Path, py, name: str, directory: Path, frames: int, rounds: int, rng) -> list[dict]:
    """`nfgen bench`'s rows of the comparison (function `pose_from_detected_tag`); ``directory``
    holds the generated NAME.c and NAME.json."""
    import yaml

    from nfgen.harness import CModule, compile_shared, manifest_of

    size = float(yaml.safe_load(Path(spec_path).read_text())["features"]["size"])
    _, corners, R, T, truth = rendered_frames(spec_path, py, frames, rng)
    c_module = CModule(compile_shared(Path(directory) / f"{name}.c", Path(directory)), manifest_of(Path(directory)))
    table = compare(py, corners, R, T, truth, size, rounds, c_module, c_ns_per_call(directory, name, corners, rounds))
    return [{"spec": name, "function": "pose_from_detected_tag", "impl": impl, "ns_per_call": v["ns_per_call"],
             "ns_min": v["ns_per_call"], "ns_max": v["ns_per_call"], "ops": None,
             **{k: v[k] for k in ("rotation_deg", "translation_mm", "refused", "flips", "ambiguous", "frames")}}
            for impl, v in table.items()]


_C_MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{name}.h"

static const double Y[{m}][{ny}] = {{ {images} }};

int main(void)
{{
    double H[16], sink = 0.0, best = 1e30;
    int r, k;
    for (r = 0; r < {rounds}; ++r) {{
        struct timespec t0, t1;
        double t;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < {m}; ++k) {{
            {name}_pose_from_image(Y[k], H);
            sink += H[11];
        }}
        clock_gettime(CLOCK_MONOTONIC, &t1);
        t = ((double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec)) / {m};
        best = t < best ? t : best;
    }}
    printf("%.6e\n", best);
    fprintf(stderr, "%g\n", sink);
    return 0;
}}
"""


def c_ns_per_call(directory: Path, name: str, corners: np.ndarray, rounds: int, flags=("-O2",)) -> float:
    """ns per call of the generated C pose_from_image over the frames (the best of the rounds),
    from a program built beside NAME.c in ``directory``."""
    import tempfile

    from nfgen import processes

    images = ", ".join("{" + ", ".join(repr(float(v)) for v in y) + "}" for y in corners)
    with tempfile.TemporaryDirectory(prefix="nfgen-pose-") as tmp:
        main = Path(tmp) / "main.c"
        main.write_text(_C_MAIN.format(name=name, m=len(corners), ny=corners.shape[1], images=images,
                                       rounds=max(3, rounds)))
        exe = Path(tmp) / "pose"
        processes.run(["gcc", *flags, "-std=c99", f"-I{directory}", str(main), str(Path(directory) / f"{name}.c"),
                       "-o", str(exe), "-lm"], check=True, capture_output=True, text=True)
        run = processes.run([str(exe)], check=True, capture_output=True, text=True)
    return float(run.stdout.split()[0])
