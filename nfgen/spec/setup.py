"""What nfgen understood of a spec and the files it names (issue 33, "say what was read"): the
camera matrix, the sensor, where the camera is mounted, the features in their frame and order,
the chain.  Written into every manifest as `setup` and printed by `nfgen validate --explain`,
so that a user can check nfgen's reading of their rig before trusting a controller with it.

Every number is the spec's own or computed exactly (the camera's pose in the world is the
inverse of ^cH_w, `exact.rigid_inverse`, unless the spec gave that pose itself).
"""

from __future__ import annotations

from nfgen import exact
from nfgen.spec.model import Chain, CollinearPoints, CoplanarPoints, Pinhole, Pinhole1D, Pointer, Spec


def setup_of(spec: Spec) -> dict:
    """The `setup` block of the manifest (docs/generated-api.md)."""
    return {
        **_camera(spec),
        "features": _features(spec),
        **({"chain": _chain(spec)} if isinstance(spec.configuration, Chain) else {}),
    }


def _camera(spec: Spec) -> dict:
    camera = spec.camera
    if isinstance(camera, Pinhole):
        width, height = camera.sensor if camera.sensor else (camera.y_max[k] - camera.y_min[k] for k in range(2))
        out = {"camera_matrix": [list(row) for row in camera.A], "sensor": [width, height],
               "image_box": {"min": list(camera.y_min), "max": list(camera.y_max)},
               "camera_mount": {"link": camera.mounted_on or "world",
                                "pose": [list(row) for row in camera.mount] if camera.mount
                                else [list(row) for row in exact.rigid_inverse(camera.extrinsics)]}}
        if camera.calibration is not None:
            out["calibration"] = camera.calibration.as_dict()
        if camera.lens is not None:      # issue 34: the ideal image box and the raw rectangle it maps into
            out["distortion"] = {"model": camera.lens.model, "coefficients": list(camera.lens.coefficients)}
            out["ideal_image_box"] = [camera.y_min[0], camera.y_min[1], camera.y_max[0], camera.y_max[1]]
            out["raw_field_of_view"] = list(camera.lens.sensor_box)
        return out
    if isinstance(camera, Pinhole1D):
        return {"camera_matrix": None, "sensor": None,
                "field_of_view": [camera.alpha_min, camera.alpha_max],
                "camera_mount": {"link": "world", "pose": _identity()}}
    return {"camera_matrix": None, "sensor": None, "camera_mount": None}


def _features(spec: Spec) -> dict | None:
    features = spec.features
    frame = _feature_frame(spec)
    tag = {"tag": {"dictionary": features.tag.dictionary, "id": features.tag.id, "size": features.tag.size,
                   "corners": "top-left, top-right, bottom-right, bottom-left (OpenCV ArucoDetector)"}} \
        if isinstance(features, CoplanarPoints) and features.tag is not None else {}
    if isinstance(features, CoplanarPoints) and features.world_pose is not None:
        return {"frame": "world", "points": _in_world(features), **tag}
    if isinstance(features, CoplanarPoints):
        return {"frame": frame, "points": [[x, y, 0.0] for x, y in features.points], **tag}
    if isinstance(features, Pointer):
        return {"frame": frame, "points": [list(features.position)], "direction": list(features.direction),
                "normal": list(features.normal)}
    if isinstance(features, CollinearPoints):
        return {"frame": frame, "points": [[l, 0.0, 0.0] for l in features.l]}
    return None


def _feature_frame(spec: Spec) -> str:
    if isinstance(spec.configuration, Chain):
        source = next(iter(spec.sources), None)
        return source.tip if source is not None else "tip"        # the frame at the end of the chain
    return "body"


def _chain(spec: Spec) -> dict:
    chain = spec.configuration
    transforms = []
    for t in chain.transforms:
        v = t.value
        if v.joint is None:
            transforms.append({"kind": t.kind, "value": v.constant})
        else:
            transforms.append({"kind": t.kind, "joint": v.joint, "sign": v.sign, "offset": v.constant})
    joints = []
    for name, limit in zip(chain.joints, chain.limits):
        moving = next(t for t in chain.transforms if t.value.joint == name)
        joints.append({"name": name, "type": "revolute" if moving.kind.startswith("rot") else "prismatic",
                       "axis": moving.kind[-1], "limits": list(limit) if limit is not None else None})
    out = {"joints": joints, "transforms": transforms}
    for source in spec.sources:
        out.update({"urdf": source.file, "base": source.base, "tip": source.tip,
                    "snaps": [s.as_dict() for s in source.snaps]})
    return out


def _in_world(features) -> list[list[float]]:
    """The target's points in the world, ^wH_f (x, y, 0): its rotation at 50 digits, rounded once."""
    import mpmath

    xyz, rpy = features.world_pose
    R = exact.rotation_rpy(rpy)
    with mpmath.workdps(exact.DIGITS):
        return [[float(R[i][0] * mpmath.mpf(x) + R[i][1] * mpmath.mpf(y) + mpmath.mpf(xyz[i])) for i in range(3)]
                for x, y in features.points]


def _identity() -> list[list[float]]:
    return [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
