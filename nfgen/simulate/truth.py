"""The truth model of a simulation: the spec's robot, camera and features, read from its YAML
and computed here in numpy, independently of nfgen's parser, derivation and generated code.

It answers what the world would: where each feature projects (the camera map c of (5), by the
pinhole (10) or the 1-D camera (16)), whether every feature is in the field of view and the
body faces the camera (the visible set V of Sections 4.1-4.3), and by how much.  The monitor of
`nfgen simulate` judges every trial with it, so an NF that were wrong about its own domain D
would be caught, not trusted.  Every function takes a batch of configurations q of shape
(B, n) and returns arrays with the batch first.

The kinematic helpers (`rotation`, `elementary`, `spec_value`, `transform_entries`,
`chain_world_pose`, `camera_from_world`) are also the tests' independent references.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nfgen.geometry.features import smallest_enclosing_circle
from nfgen.simulate.frames import elementary, rotation  # noqa: F401 (re-exported: the tests' references)
from nfgen.simulate.truth_urdf import chain_joints, urdf_chain, urdf_limited  # noqa: F401 (re-exported)
from nfgen.simulate.truth_camera import distort, read_calibrated, tag_points
from nfgen.simulate.truth_pose import world_from_camera

# -- elementary kinematics, from the YAML as docs/spec.md defines it ------------------------------


#: A DH row is Rz(theta) Tz(d) Tx(a) Rx(alpha) (docs/spec.md).
DH = (("rot_z", "theta"), ("trans_z", "d"), ("trans_x", "a"), ("rot_x", "alpha"))


def spec_value(v, params: dict):
    """(joint name or None, sign, constant) of a spec value: a number, a parameter or joint name,
    or '[-]name +- number'."""
    if isinstance(v, (int, float)):
        return None, 1.0, float(v)
    v = v.replace(" ", "")
    sign = -1.0 if v.startswith("-") else 1.0
    v = v.lstrip("-")
    name, offset = v, 0.0
    for op in ("+", "-"):
        if op in v:
            name, number = v.split(op, 1)
            offset = float(number) * (1 if op == "+" else -1)
            break
    if name in params:
        return None, 1.0, sign * params[name] + offset
    return name, sign, offset


def transform_entries(spec: dict, transforms=None) -> list[list[tuple]]:
    """A chain spec's transform entries (a DH row is one entry of four), each a list of
    (kind, joint or None, sign, constant); a `urdf` spec's from its URDF (`urdf_chain`)."""
    if transforms is None and spec["configuration"]["kind"] == "urdf":
        tool = spec["configuration"].get("tool")
        return urdf_chain(spec["configuration"])[1] + (transform_entries(spec, tool) if tool else [])
    params = spec.get("parameters", {})
    out = []
    for t in spec["configuration"]["transforms"] if transforms is None else transforms:
        (kind, v), = t.items()
        rows = [(k, v[key]) for k, key in DH] if kind == "dh" else [(kind, v)]
        out.append([(k, *spec_value(x, params)) for k, x in rows])
    return out


def chain_world_pose(spec: dict, q) -> np.ndarray:
    """^wH_b(q) of a `chain` spec: (4, 4) for one q, (B, 4, 4) for a batch (B, n)."""
    q = np.asarray(q, dtype=float)
    batch = q.reshape(-1, q.shape[-1])
    index = {j: k for k, j in enumerate(chain_joints(spec))}
    H = np.broadcast_to(np.eye(4), (len(batch), 4, 4)).copy()
    for entry in transform_entries(spec):
        for kind, joint, sign, c in entry:
            if joint is None:
                H = H @ elementary(kind, c)
            else:
                H = H @ elementary(kind, sign * batch[:, index[joint]] + c)
    return H if q.ndim > 1 else H[0]


def camera_from_world(look_at: dict) -> np.ndarray:
    """^cH_w of a spec's `look_at: {eye, target, up}`: the camera z-axis from eye to target,
    image rows growing against `up`."""
    eye, target, up = (np.array(look_at[k], dtype=float) for k in ("eye", "target", "up"))
    zc = (target - eye) / np.linalg.norm(target - eye)
    yc = -(up - up @ zc * zc)
    yc /= np.linalg.norm(yc)
    H = np.eye(4)
    H[:3, :3] = np.array([np.cross(yc, zc), yc, zc])
    H[:3, 3] = -H[:3, :3] @ eye
    return H


def _extrinsics(spec: dict) -> np.ndarray:
    if "pose" in spec["camera"]:                 # the camera's pose in the world: ^cH_w is its inverse
        return np.linalg.inv(world_from_camera(spec["camera"]["pose"], spec.get("_directory", ".")))
    ext = spec["camera"].get("extrinsics")
    if ext is None:
        return np.eye(4)
    if isinstance(ext, dict):
        return camera_from_world(ext["look_at"])
    H = np.eye(4)
    for entry in transform_entries(spec, ext):
        for kind, _, _, c in entry:
            H = H @ elementary(kind, c)
    return H


def _intrinsics(intr: dict) -> np.ndarray:
    """A of (8), in the paper's five parameters (negative diagonal) or as fx, fy, cx, cy, skew."""
    if "lambda" in intr:
        lam, ax, ay, sx, sy = (float(intr[k]) for k in ("lambda", "alpha_x", "alpha_y", "s_x", "s_y"))
        th = float(intr.get("theta", math.pi / 2))
        skew = 0.0 if th == math.pi / 2 else lam * ax / math.tan(th)
        return np.array([[-lam * ax, skew, sx], [0.0, -lam * ay / math.sin(th), sy], [0.0, 0.0, 1.0]])
    return np.array([[intr["fx"], intr.get("skew", 0.0), intr["cx"]], [0.0, intr["fy"], intr["cy"]], [0.0, 0.0, 1.0]],
                    dtype=float)


def _image_box(spec: dict, A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    fov = spec["camera"]["fov"]
    if "alpha" in fov:
        a = [float(x) for x in fov["alpha"]]
        u = sorted(A[0, 0] * math.tan(x) + A[0, 2] for x in a[:2])
        v = sorted(A[1, 1] * math.tan(x) + A[1, 2] for x in a[2:])
        return np.array([u[0], v[0]]), np.array([u[1], v[1]])
    return np.array(fov["y_min"], dtype=float), np.array(fov["y_max"], dtype=float)


def chart_pose(q) -> tuple[np.ndarray, np.ndarray]:
    """(R, T) of the free body's chart H = h1(T) h2(phi, psi, theta) of (31), for a batch (B, 6)."""
    q = np.asarray(q, dtype=float)
    tx, ty, tz = q[:, 0], q[:, 1], q[:, 2]
    rxz, n = np.sqrt(tx * tx + tz * tz), np.sqrt(tx * tx + ty * ty + tz * tz)
    R1 = np.stack([np.stack([tz / rxz, -tx * ty / (n * rxz), tx / n], -1),
                   np.stack([0 * tx, rxz / n, ty / n], -1),
                   np.stack([-tx / rxz, -ty * tz / (n * rxz), tz / n], -1)], -2)
    R2 = elementary("rot_x", q[:, 3])[:, :3, :3] @ elementary("rot_y", q[:, 4])[:, :3, :3] \
        @ elementary("rot_z", q[:, 5])[:, :3, :3]
    return R1 @ R2, q[:, :3].copy()


def chart_coordinates(R: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The inverse of `chart_pose`: q = (T, phi, psi, theta) with R2 = h1(T)^T R = Rx Ry Rz."""
    B = len(T)
    R1, _ = chart_pose(np.concatenate([T, np.zeros((B, 3))], 1))
    R2 = np.swapaxes(R1, 1, 2) @ R
    psi = np.arcsin(np.clip(R2[:, 0, 2], -1.0, 1.0))
    phi = np.arctan2(-R2[:, 1, 2], R2[:, 2, 2])
    theta = np.arctan2(-R2[:, 0, 1], R2[:, 0, 0])
    return np.concatenate([T, np.stack([phi, psi, theta], 1)], 1)


def central_steps(q: np.ndarray, h: float) -> np.ndarray:
    """q + h e_k, then q - h e_k, for every k and every row of q (B, n), stacked (2 n B, n),
    k-major: one batched call evaluates a function at all the points of a central difference."""
    B, n = q.shape
    d = h * np.eye(n)
    return np.concatenate([(q[None] + d[:, None]).reshape(-1, n), (q[None] - d[:, None]).reshape(-1, n)])


def central_difference(f, q, h: float) -> np.ndarray:
    """(B, m, n): column k is (f(q + h e_k) - f(q - h e_k)) / 2h, for a batched f of (B, n) rows."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    B, n = q.shape
    y = np.asarray(f(central_steps(q, h))).reshape(2, n, B, -1)
    return np.moveaxis((y[0] - y[1]) / (2 * h), 0, -1)


# -- the truth model ---------------------------------------------------------------------------


@dataclass
class Margins:
    """How far a batch of configurations is from losing a feature: ``fov`` the smallest distance
    of a feature's image to the edge of the image box (pixels; image units for the 1-D camera;
    negative outside), ``facing`` the cosine between the body's outward normal and the line of
    sight (negative: the features face away, a self-occlusion), ``depth`` the smallest depth of a
    feature in front of the camera, ``collar`` the fov margin less the spec's collar (None where
    D is a workspace (29) rather than image collars)."""

    fov: np.ndarray
    facing: np.ndarray
    depth: np.ndarray
    collar: np.ndarray | None

    @property
    def visible(self) -> np.ndarray:
        return (self.fov > 0) & (self.facing > 0) & (self.depth > 0)


class Truth:
    """The spec's world, from its YAML (a dict): poses, images and visibility of a batch of q."""

    def __init__(self, spec: dict):
        self.spec = spec
        self.kind = spec["configuration"]["kind"]
        if self.kind == "urdf":           # a chain, read from its URDF here (`urdf_chain`)
            self.kind = "chain"
        if self.kind not in ("se2", "se3", "chain"):
            raise ValueError(f"a `{self.kind}` configuration has no camera to simulate")
        feats = spec["features"]
        self.feature_kind = feats["kind"]
        self.lens = None
        if self.kind == "se2":
            fov = spec["camera"]["fov"]
            self.y_min = np.array([math.tan(fov["alpha_min"])])
            self.y_max = np.array([math.tan(fov["alpha_max"])])
            self.body_points = np.array([[l, 0.0] for l in feats["l"]])
        else:
            A, self.lens, sensor = read_calibrated(spec["camera"], spec.get("_directory", "."))
            self.A = A if A is not None else _intrinsics(spec["camera"]["intrinsics"])
            if "fov" in spec["camera"] and (self.lens is not None or "alpha" not in spec["camera"]["fov"]):
                fov = spec["camera"]["fov"]
                self.y_min, self.y_max = np.array(fov["y_min"], dtype=float), np.array(fov["y_max"], dtype=float)
            elif sensor is not None:      # the sensor's pixel centres (issue 34)
                self.y_min, self.y_max = np.zeros(2), np.array(sensor, dtype=float) - 1.0
            else:
                self.y_min, self.y_max = _image_box(spec, self.A)
            self.cHw = _extrinsics(spec)
        self.target = None         # eye-in-hand: ^wH_f of the features fixed in the world
        if self.kind == "chain" and spec["camera"].get("mounted_on") is not None:
            xyz, rpy = spec["features"]["pose"]["xyz"], spec["features"]["pose"]["rpy"]
            self.target = world_from_camera({"xyz": xyz, "rpy": rpy}, ".")     # (any pose: the same reading)
            self.left, self.cHw = self.cHw, np.eye(4)      # ^cH_tip; the chain from the world to the tip
        if self.kind == "chain":
            self._segments = self._fuse(transform_entries(spec), chain_joints(spec))
        self._last = (None, None)
        if self.feature_kind == "tag":
            self.feature_kind = "coplanar_points"
            feats = {**feats, "points": tag_points(feats)}
        if self.feature_kind == "coplanar_points":
            pts = np.array(feats["points"], dtype=float)
            self.centre = np.array(smallest_enclosing_circle(pts)[0])   # footnote 9, as nfgen places F_b
            self.length = 2 * float(np.max(np.linalg.norm(pts - self.centre, axis=1)))
            off = self.centre if self.kind == "se3" else np.zeros(2)   # se3: q is the pose of F_b at p_c
            self.body_points = np.concatenate([pts - off, np.zeros((len(pts), 1))], 1)
            self.normal = np.array([0.0, 0.0, 1.0])                   # into the body (Section 4.3.1)
        elif self.feature_kind == "pointer":
            self.body_points = np.array([feats["position"]], dtype=float)
            self.direction = np.array(feats["direction"], dtype=float)
            self.normal = np.array(feats["normal"], dtype=float)
            self.length = 0.0
        else:
            self.length = float(self.body_points[-1, 0] - self.body_points[0, 0])
        ms = spec["model_space"]
        self.collars = ms.get("collars")

    def _fuse(self, entries, joints) -> list:
        """The chain as (constant transform, moving transform or None) pairs, the constants
        between joints multiplied out once: ^cH_b = C_0 E_1(q) C_1 E_2(q) ... with C_0 from ^cH_w."""
        index = {j: k for k, j in enumerate(joints)}
        segments, C = [], self.cHw.copy()
        for entry in entries:
            for kind, joint, sign, c in entry:
                if joint is None:
                    C = C @ elementary(kind, c)
                else:
                    segments.append((C, (kind, index[joint], sign, c)))
                    C = np.eye(4)
        segments.append((C, None))
        return segments

    def _chain_pose(self, q) -> np.ndarray:
        H = None
        for C, move in self._segments:
            H = np.broadcast_to(C, (len(q), 4, 4)) if H is None else H @ C
            if move is not None:
                kind, k, sign, c = move
                H = H @ elementary(kind, sign * q[:, k] + c)
        return H

    @classmethod
    def from_file(cls, path) -> "Truth":
        import yaml
        return cls(yaml.safe_load(Path(path).read_text()))

    # -- poses -----------------------------------------------------------------------------

    def pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(R, T): the body frame in the camera frame, (B, 3, 3) and (B, 3) ((B, 2, 2), (B, 2) for se2)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        key = (q.shape, q.tobytes())
        if self._last[0] == key:           # the monitor asks for one state's pose several times
            return self._last[1]
        if self.kind == "se2":
            c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
            out = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2), q[:, :2].copy()
        elif self.kind == "se3":
            out = chart_pose(q)
        else:
            H = self._chain_pose(q)
            if self.target is not None:                  # ^cH_f = ^cH_tip (^wH_tip(q))^-1 ^wH_f
                H = self.left @ np.linalg.inv(H) @ self.target
            out = H[:, :3, :3], H[:, :3, 3]
        self._last = (key, out)
        return out

    def points(self, q) -> np.ndarray:
        """The features in the camera frame, (B, N, 3) ((B, N, 2) for se2)."""
        R, T = self.pose(q)
        return np.einsum("bij,nj->bni", R, self.body_points) + T[:, None, :]

    def origin(self, q) -> np.ndarray:
        """The features' centre in the camera frame, (B, 3): the point whose path and retreat are reported."""
        return self.points(q).mean(axis=1)

    # -- the camera map ----------------------------------------------------------------------

    def image(self, q) -> np.ndarray:
        """What the camera measures: c(q) of `ideal_image`, through the lens's distortion for a
        calibrated camera (raw pixels, what a detector finds)."""
        y = self.ideal_image(q)
        if self.lens is None:
            return y
        return distort(self.lens, self.A, y.reshape(len(y), -1, 2)).reshape(len(y), -1)

    def ideal_image(self, q) -> np.ndarray:
        """c(q), (B, m): (y_1, y_2, y_3) for the 1-D camera (16); (u_1, v_1, ...) for points;
        (u, v, theta) for a pointer, theta the angle of its direction's image (24)."""
        p = self.points(q)
        if self.kind == "se2":
            return p[..., 0] / p[..., 1]
        h = np.einsum("ij,bnj->bni", self.A, p)
        uv = h[..., :2] / h[..., 2:3]
        if self.feature_kind == "pointer":
            R, _ = self.pose(q)
            v = R @ self.direction
            a, b = h[:, 0, :], self.A @ v.T
            d = p[:, 0, 2:3] * b.T[:, :2] - a[:, :2] * v[:, 2:3]
            return np.concatenate([uv[:, 0, :], np.arctan2(d[:, 1], d[:, 0])[:, None]], 1)
        return uv.reshape(len(p), -1)

    def image_error(self, y, y_goal) -> np.ndarray:
        """y - y*, with a pointer's angle wrapped into (-pi, pi]."""
        e = np.asarray(y, dtype=float) - y_goal
        if self.feature_kind == "pointer":
            e[..., 2] = np.arctan2(np.sin(e[..., 2]), np.cos(e[..., 2]))
        return e

    def pixel_error(self, y, y_goal) -> np.ndarray:
        """The RMS image distance of the features to their goal (Section 5.3's measure): pixels,
        image units for the 1-D camera; a pointer's position only (its angle is judged apart)."""
        e = self.image_error(y, y_goal)
        if self.kind == "se2":
            return np.sqrt(np.mean(e ** 2, axis=-1))
        if self.feature_kind == "pointer":
            return np.linalg.norm(e[..., :2], axis=-1)
        e = e.reshape(*e.shape[:-1], -1, 2)
        return np.sqrt((e ** 2).sum((-1, -2)) / e.shape[-2])

    def margins(self, q) -> Margins:
        """The visibility margins of a batch (see `Margins`)."""
        p = self.points(q)
        R, T = self.pose(q)
        if self.kind == "se2":
            depth = p[..., 1].min(-1)
            y = p[..., 0] / np.where(p[..., 1] > 0, p[..., 1], np.nan)
            fov = np.minimum(y - self.y_min[0], self.y_max[0] - y).min(-1)
            normal = R[:, :, 1]                                   # v(H) = body y-axis . T (Section 4.1)
            facing = np.einsum("bi,bi->b", normal, T) / np.linalg.norm(T, axis=1)
            collar = None
            if self.collars is not None:
                z = np.sort(y, axis=-1)
                edges = np.concatenate([np.full((len(z), 1), self.y_min[0]), z, np.full((len(z), 1), self.y_max[0])], 1)
                collar = (np.diff(edges, axis=1) - np.array(self.collars)).min(-1)
            return Margins(np.nan_to_num(fov, nan=-np.inf), facing, depth, collar)
        depth = p[..., 2].min(-1)
        h = np.einsum("ij,bnj->bni", self.A, p)
        uv = h[..., :2] / np.where(h[..., 2:3] > 0, h[..., 2:3], np.nan)
        if self.lens is not None:          # in view on the sensor: the raw pixels
            uv = distort(self.lens, self.A, uv)
        lo, hi = uv - self.y_min, self.y_max - uv
        fov = np.nan_to_num(np.minimum(lo, hi).min(-1).min(-1), nan=-np.inf)
        n = R @ self.normal
        sight = p[:, 0, :] if self.feature_kind == "pointer" else T
        facing = np.einsum("bi,bi->b", n, sight) / np.linalg.norm(sight, axis=1)
        collar = None
        if self.collars is not None and self.feature_kind == "pointer":
            rho = np.array(self.collars, dtype=float)
            collar = np.nan_to_num(np.minimum(lo - rho, hi - rho).min(-1).min(-1), nan=-np.inf)
        return Margins(fov, facing, depth, collar)

    def jacobian(self, q, h: float = 1e-6) -> np.ndarray:
        """D c(q) by central differences of `ideal_image` (one batched call), (B, m, n)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        B, n = q.shape
        y = self.ideal_image(central_steps(q, h))
        plus, minus = y[: n * B].reshape(n, B, -1), y[n * B:].reshape(n, B, -1)
        return np.moveaxis(self.image_error(plus, minus) / (2 * h), 0, -1)

    def twist_jacobian(self, q, h: float = 1e-6) -> np.ndarray:
        """J_s(q): qdot -> the body's twist (v, w) in the camera frame, with a point's velocity
        v + w x p (B, 6, n), by central differences of the pose (one batched call)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        B, n = q.shape
        R, T = self.pose(q)
        Rs, Ts = self.pose(central_steps(q, h))
        dR = (Rs[: n * B] - Rs[n * B:]).reshape(n, B, 3, 3) / (2 * h)
        dT = (Ts[: n * B] - Ts[n * B:]).reshape(n, B, 3) / (2 * h)
        W = dR @ np.swapaxes(R, 1, 2)[None]
        w = np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0], W[..., 1, 0] - W[..., 0, 1]], -1) / 2
        cols = np.concatenate([dT - np.cross(w, T[None]), w], -1)         # (n, B, 6)
        return np.moveaxis(cols, 0, -1)

    def cartesian_step(self, q0, q1) -> np.ndarray:
        """Section 5.3's distance between poses: the translation of the features' centre plus the
        rotation angle scaled by the body's length."""
        (R0, _), (R1, _) = self.pose(q0), self.pose(q1)
        d = np.linalg.norm(self.origin(q1) - self.origin(q0), axis=1)
        if self.kind == "se2":
            ang = np.abs(np.arctan2(np.sin(q1[:, 2] - q0[:, 2]), np.cos(q1[:, 2] - q0[:, 2])))
        else:
            tr = np.einsum("bij,bij->b", R0, R1)
            ang = np.arccos(np.clip((tr - 1) / 2, -1.0, 1.0))
        return d + self.length * ang
