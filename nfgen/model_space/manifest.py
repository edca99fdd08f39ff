"""What the model spaces' entries of the manifest's `paper` block share: the camera's quantities
in the paper's notation and the joint limits with their barrier terms.  Each model space writes
its own block (its `paper_entries`, in `model_space.MODEL_SPACES`), in the paper's notation."""

from __future__ import annotations

from nfgen import exact
from nfgen.model_space.base import ModelSpace
from nfgen.spec.model import Spec


def camera_entries(spec: Spec, with_points: tuple | None = None, rho: float | None = None) -> dict:
    """The field of view alpha (or its edges y_min, y_max), the intrinsics A and, for the pose
    chart, the feature points centred at p_c with their enclosing radius rho."""
    cam = spec.camera
    if spec.features is not None and spec.features.kind == "collinear_points":
        return {"l": list(spec.features.l), "alpha": [cam.alpha_min, cam.alpha_max],
                "y_min": exact.tan(cam.alpha_min), "y_max": exact.tan(cam.alpha_max)}
    if cam is None:                     # joints measured directly
        return {}
    if with_points is not None:
        return {"alpha": list(cam.alpha), "A": [list(row) for row in cam.A], "features": [list(b) for b in with_points],
                "y_min": list(cam.y_min), "y_max": list(cam.y_max), "rho": rho}
    return {"y_min": list(cam.y_min), "y_max": list(cam.y_max), "A": [list(row) for row in cam.A],
            "alpha": list(cam.alpha)}


def limit_entries(spec: Spec, model: ModelSpace) -> dict:
    """A chain's joint limits, the barrier gain and bands (`joint_limits`), or nothing."""
    if model.limits is None:
        return {}
    return {"limits": [list(lim) if lim is not None else None for lim in spec.configuration.limits],
            "limit_gain": spec.model_space.limit_gain, "limit_bands": list(model.limits.bands)}


def box_torus_entries(spec: Spec, model: ModelSpace) -> tuple[dict, dict]:
    """(n, m, K, kappa; the goal in z, zeta and q) of a box-torus NF (36)-(37)."""
    ms = spec.model_space
    n = model.nz - model.torus
    gains = {"n": n, "m": model.torus, "K": [list(row) for row in ms.K], "kappa": list(ms.kappa)}
    goal = {"z_goal": list(model.z_goal[:n]), "zeta_goal": list(model.z_goal[n:]), "q_goal": list(spec.goal_q)}
    return gains, goal
