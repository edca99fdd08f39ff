"""The `camera` section: the 1-D pinhole of Example 1, or the perspective camera (8) with its
intrinsics, extrinsics and field of view (docs/spec.md, "`camera`")."""

from __future__ import annotations

import math

from nfgen import exact
from nfgen.geometry.elementary_numbers import exact_elementary
from nfgen.spec.model import Chain, Pinhole, Pinhole1D
from nfgen.spec.reader import Reader
from nfgen.spec.source import Located
from nfgen.spec.validate.camera_lens import ideal_box, read_sensor_and_lens, sensor_box
from nfgen.spec.validate.camera_pose import read_camera_pose
from nfgen.spec.validate.parameters import identity_matrix, read_transforms

#: The narrowest field of view accepted, in radians along each image axis (0.06 degrees).
MIN_FOV = 1e-3


def read_camera(r: Reader, node: Located, want: str, params: dict[str, float]):
    kind = r.kind(node, "camera", [want])
    half = math.pi / 2
    what = "an angle in radians strictly inside (-pi/2, pi/2)"
    if kind == "pinhole_1d":
        m = r.mapping(node, "camera", ["kind", "fov"])
        fov = r.mapping(m["fov"], "camera.fov", ["alpha_min", "alpha_max"])
        fix = "FOV angles are measured from the optical axis; use values such as -0.6 and 0.6"
        lo = r.number(fov["alpha_min"], "camera.fov.alpha_min", gt=-half, lt=half, what=what, fix=fix)
        hi = r.number(fov["alpha_max"], "camera.fov.alpha_max", gt=-half, lt=half, what=what, fix=fix)
        if not lo < hi:
            r.fail(fov["alpha_max"].mark, "camera.fov.alpha_max", f"expected alpha_max > alpha_min = {lo:g}, got {hi:g}",
                   "swap the two angles or widen the field of view")
        return Pinhole1D(alpha_min=lo, alpha_max=hi)

    m = r.mapping(node, "camera", ["kind"], ["intrinsics", "fov", "calibration", "sensor", "distortion", "extrinsics",
                                              "pose", "mounted_on"])
    A, sensor, lens, calibration = read_sensor_and_lens(r, m, lambda n: _intrinsics(r, n))
    mount = None
    mounted_on = r.string(m["mounted_on"], "camera.mounted_on") if "mounted_on" in m else None
    if mounted_on is not None and "pose" not in m:
        r.fail(m["mounted_on"].mark, "camera.mounted_on", "a camera on a link needs its `pose` on that link",
               "add `pose:` (the camera frame in the link's frame, as a hand-eye calibration gives it)")
    if "extrinsics" in m and "pose" in m:
        r.fail(m["pose"].mark, "camera.pose", "give either `extrinsics` (^cH_w) or `pose` (^wH_c), not both",
               "keep the one your calibration gives: a hand-eye calibration gives the camera's pose, `pose`")
    if "extrinsics" in m:
        extrinsics = _extrinsics(r, m["extrinsics"], params)
    elif "pose" in m:           # the camera's pose in the world (or on its link), as a hand-eye calibration gives it
        mount = read_camera_pose(r, m["pose"])
        extrinsics = exact.rigid_inverse(mount)     # ^cH_w, or ^cH_tip for a camera on the tip
    else:  # the world frame is the camera frame
        extrinsics = identity_matrix(4)
    box = sensor_box(r, m, sensor)
    if lens is not None or "fov" not in m:
        if box is None:
            r.fail(m["fov"].mark if "fov" in m else node.mark, "camera.fov",
                   "expected the field of view as `y_min`/`y_max` in raw pixels" if "fov" in m else
                   "missing required key `fov` (the camera's sensor size is not known)",
                   "give `fov: {y_min: [0, 0], y_max: [639, 479]}` or the sensor's size")
        y_min, y_max, lens_record = ideal_box(r, m.get("calibration", node), A, lens, box) if lens is not None \
            else ((box[0], box[1]), (box[2], box[3]), None)
        return Pinhole(A=A, extrinsics=extrinsics, alpha=_angles(A, y_min, y_max), y_min=tuple(map(float, y_min)),
                       y_max=tuple(map(float, y_max)), mount=mount, mounted_on=mounted_on, sensor=sensor,
                       lens=lens_record, calibration=calibration)
    fov = r.mapping(m["fov"], "camera.fov", [], ["alpha", "y_min", "y_max"])
    fx, skew, cx = A[0]
    fy, cy = A[1][1], A[1][2]
    if skew != 0:
        r.fail(m["intrinsics"].mark, "camera.intrinsics", "the FOV angles and the image box only agree without skew",
               "set skew: 0 (or theta: pi/2 = 1.5707963267948966)")
    if "alpha" in fov:
        if "y_min" in fov or "y_max" in fov:
            r.fail(fov["alpha"].mark, "camera.fov", "give either `alpha` or `y_min`/`y_max`, not both",
                   "keep one description of the field of view; nfgen derives the other")
        alpha = r.numbers(fov["alpha"], "camera.fov.alpha", length=4, gt=-half, lt=half)
        if not (alpha[0] < alpha[1] and alpha[2] < alpha[3]):
            r.fail(fov["alpha"].mark, "camera.fov.alpha", "expected alpha_11 < alpha_12 and alpha_21 < alpha_22",
                   "order the angles [alpha_11, alpha_12, alpha_21, alpha_22] as (left, right, bottom, top)")
        u = sorted(fx * exact.tan(a) + cx for a in alpha[:2])
        v = sorted(fy * exact.tan(a) + cy for a in alpha[2:])
        y_min, y_max = (u[0], v[0]), (u[1], v[1])
    else:
        if "y_min" not in fov or "y_max" not in fov:
            r.fail(m["fov"].mark, "camera.fov", "expected `alpha: [a11, a12, a21, a22]` or both `y_min` and `y_max`",
                   "give the FOV angles or the two image corners")
        y_min = tuple(r.numbers(fov["y_min"], "camera.fov.y_min", length=2))
        y_max = tuple(r.numbers(fov["y_max"], "camera.fov.y_max", length=2))
        if not (y_min[0] < y_max[0] and y_min[1] < y_max[1]):
            r.fail(fov["y_max"].mark, "camera.fov.y_max", "expected y_max > y_min in both coordinates",
                   "y_min is the lower-left corner of the image, y_max the upper-right")
        alpha = list(_angles(A, y_min, y_max))
    for i, axis in enumerate("xy"):
        if not alpha[2 * i + 1] - alpha[2 * i] >= MIN_FOV:
            r.fail(m["fov"].mark, "camera.fov", f"the field of view spans {alpha[2 * i + 1] - alpha[2 * i]:.3g} rad "
                   f"along {axis}, less than {MIN_FOV:g} rad: no feature set fits in it",
                   "give the image corners in pixels (e.g. y_min: [0, 0], y_max: [640, 480]) or wider FOV angles")
    return Pinhole(A=A, extrinsics=extrinsics, alpha=tuple(float(a) for a in alpha),
                   y_min=tuple(map(float, y_min)), y_max=tuple(map(float, y_max)), mount=mount, mounted_on=mounted_on,
                   sensor=sensor, calibration=calibration)


def _angles(A, y_min, y_max) -> tuple[float, float, float, float]:
    """The FOV angles (alpha_11, alpha_12, alpha_21, alpha_22) of an image box, each rounded once."""
    ax = sorted(exact.atan((u - A[0][2]) / A[0][0]) for u in (y_min[0], y_max[0]))
    ay = sorted(exact.atan((v - A[1][2]) / A[1][1]) for v in (y_min[1], y_max[1]))
    return ax[0], ax[1], ay[0], ay[1]


def _intrinsics(r: Reader, node: Located):
    """A of (8): the paper's (lambda, alpha_x, alpha_y, s_x, s_y, theta) or (fx, fy, cx, cy, skew)."""
    paper = ("lambda", "alpha_x", "alpha_y", "s_x", "s_y", "theta")
    r.remember(node, "camera.intrinsics")
    keys = set(node.value) if isinstance(node.value, dict) else set()
    if keys & set(paper):
        m = r.mapping(node, "camera.intrinsics", paper[:5], ["theta"])
        lam = r.number(m["lambda"], "camera.intrinsics.lambda", gt=0)
        ax = r.number(m["alpha_x"], "camera.intrinsics.alpha_x", gt=0)
        ay = r.number(m["alpha_y"], "camera.intrinsics.alpha_y", gt=0)
        sx = r.number(m["s_x"], "camera.intrinsics.s_x")
        sy = r.number(m["s_y"], "camera.intrinsics.s_y")
        th = r.number(m["theta"], "camera.intrinsics.theta", gt=0, lt=math.pi) if "theta" in m else math.pi / 2
        # (8), with cot(theta) in the skew entry (the printed cos(theta) agrees at theta = pi/2)
        skew = 0.0 if th == math.pi / 2 else lam * ax / exact.tan(th)
        return ((-lam * ax, skew, sx), (0.0, -lam * ay / exact.sin(th), sy), (0.0, 0.0, 1.0))
    m = r.mapping(node, "camera.intrinsics", ["fx", "fy", "cx", "cy"], ["skew"])  # the usual form
    fx = r.number(m["fx"], "camera.intrinsics.fx")
    fy = r.number(m["fy"], "camera.intrinsics.fy")
    for key, value in (("fx", fx), ("fy", fy)):
        if abs(value) < 1e-9:
            r.fail(m[key].mark, f"camera.intrinsics.{key}", "a focal length must not be zero",
                   "give the focal length in pixels (negative flips the image axis, as in (8))")
    cx = r.number(m["cx"], "camera.intrinsics.cx")
    cy = r.number(m["cy"], "camera.intrinsics.cy")
    skew = r.number(m["skew"], "camera.intrinsics.skew") if "skew" in m else 0.0
    return ((float(fx), float(skew), float(cx)), (0.0, float(fy), float(cy)), (0.0, 0.0, 1.0))


def _extrinsics(r: Reader, node: Located, params: dict[str, float]):
    """^cH_w (4x4) from a list of elementary transforms, or from `look_at: {eye, target, up}`.

    Entries below 1e-14 (times the scale of the translation) are rounding left by cos(pi/2) and
    the like, and are set to exactly 0 so that they do not litter the generated code.
    """
    if isinstance(node.value, dict) and "look_at" in node.value:
        m = r.mapping(node, "camera.extrinsics", ["look_at"])
        la = r.mapping(m["look_at"], "camera.extrinsics.look_at", ["eye", "target", "up"])
        eye = r.numbers(la["eye"], "camera.extrinsics.look_at.eye", length=3)
        target = r.numbers(la["target"], "camera.extrinsics.look_at.target", length=3)
        up = r.numbers(la["up"], "camera.extrinsics.look_at.up", length=3)
        z = [exact.rational(t) - exact.rational(e) for t, e in zip(target, eye)]
        if exact.norm(z) < 1e-9:
            r.fail(la["target"].mark, "camera.extrinsics.look_at.target", "the target is at the eye",
                   "put the target in front of the camera")
        z = exact.unit(z)
        along = exact.dot(up, z)
        y = [-(exact.rational(u) - along * exact.rational(w)) for u, w in zip(up, z)]  # image y grows downwards, as pixel rows do
        if exact.norm(y) < 1e-9:
            r.fail(la["up"].mark, "camera.extrinsics.look_at.up", "`up` is parallel to the viewing direction",
                   "choose an up vector that is not along target - eye")
        y = exact.unit(y)
        x = exact.cross(y, z)
        R = [list(x), list(y), list(z)]  # rows: camera axes in world coordinates, so R = ^cR_w
        t = exact.matmul(R, [[-v] for v in eye])
        H = [R[i] + [t[i][0]] for i in range(3)] + [[0, 0, 0, 1]]
    else:
        H = [[int(i == j) for j in range(4)] for i in range(4)]
        for t in read_transforms(r, node, "camera.extrinsics", (), params, allow_joint=False):
            H = exact.matmul(H, exact_elementary(t.kind, t.value.constant))
    H = [list(row) for row in exact.to_floats(H)]
    tiny = 1e-14 * max(1.0, max(abs(H[i][3]) for i in range(3)))
    return tuple(tuple(0.0 if abs(v) < tiny else v for v in row) for row in H)


def check_mount(r: Reader, top: dict, configuration, camera, features, sources) -> None:
    """A camera on a link (eye-in-hand) sits on the chain's tip and sees features in the world;
    features in the world need a camera on the arm (issue 33)."""
    mounted = getattr(camera, "mounted_on", None)
    in_world = getattr(features, "world_pose", None) is not None
    cam_node = top["camera"].value
    if mounted is not None:
        if not isinstance(configuration, Chain):
            r.fail(cam_node["mounted_on"].mark, "camera.mounted_on", "a camera on a link needs a chain to carry it",
                   "use a `chain` or `urdf` configuration, or give the camera's pose in the world without mounted_on")
        tip = sources[0].tip if sources else "tip"
        if mounted != tip:
            r.fail(cam_node["mounted_on"].mark, "camera.mounted_on",
                   f"the camera is on {mounted!r}, but nfgen carries it on the chain's tip {tip!r} only",
                   f"write `mounted_on: {tip}` and give `pose` in that link's frame (or end the chain at the camera's link)")
        if not in_world:
            r.fail(cam_node["mounted_on"].mark, "features.frame", "a camera on the arm looks at features in the world",
                   "write the features with `frame: world` and the target's `pose`")
    elif in_world:
        r.fail(top["features"].value["frame"].mark, "features.frame",
               "features in the world need a camera on the arm (`camera.mounted_on`)",
               "mount the camera on the chain's tip, or put the features on the body (leave `frame` out)")
