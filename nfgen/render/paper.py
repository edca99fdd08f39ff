"""The manifest's `paper` block: the paper's quantities of a spec, built at render time from the
typed spec and model space (no stage before the render keeps a dictionary of them).

The keys follow the paper's notation: the field of view alpha (or its edges y_min, y_max), the
intrinsics A, the features (l of Example 1, the body points of Example 3 centred at p_c with the
radius rho of their enclosing circle), the collars rho, the NF's k or K and kappa, the workspace
W_(delta,rho) and f_1's constants of Section 4.3.3, the goal in q, y and z, K_d, the spectrum of
Hess phi(q*), the position command's rule, and the joint limits with their barrier terms.
"""

from __future__ import annotations

from nfgen import exact
from nfgen.derivation.functions import Derivation
from nfgen.derivation.position_command import paper_entries
from nfgen.model_space import ModelSpace
from nfgen.spec.model import Spec


def _camera(spec: Spec, with_points: tuple | None, rho: float | None) -> dict:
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


def _limits(spec: Spec, model: ModelSpace) -> dict:
    if model.limits is None:
        return {}
    return {"limits": [list(lim) if lim is not None else None for lim in spec.configuration.limits],
            "limit_gain": spec.model_space.limit_gain, "limit_bands": list(model.limits.bands)}


def paper_block(spec: Spec, derivation: Derivation, model: ModelSpace) -> dict:
    ms = spec.model_space
    if model.kind == "ordered_interval":
        return {**_camera(spec, None, None), "rho": list(ms.collars), "k": ms.k, "q_goal": list(spec.goal_q),
                "y_goal": list(model.y_goal)}
    n = model.nz - model.torus
    K = [list(row) for row in ms.K]
    common_goal = {"z_goal": list(model.z_goal[:n]), "zeta_goal": list(model.z_goal[n:]), "q_goal": list(spec.goal_q)}
    Kd = [list(row) for row in spec.controller.Kd]
    if model.pose_chart is not None:
        ws, w = ms.workspace, model.pose_chart.workspace
        paper = {
            **_camera(spec, model.pose_chart.body, model.pose_chart.rho),
            "delta_min": ws.delta_min, "delta_max": ws.delta_max, "theta_max": ws.theta_max,
            "b": list(w.b), "v": list(w.v), "m1": w.m1, "m2": w.m2, "d1": w.d1, "d2": w.d2,
            "n": n, "m": model.torus, "K": K, "kappa": list(ms.kappa), **common_goal, "Kd": Kd,
            **paper_entries(spec),
            "goal_hessian_eigenvalues": list(model.goal_curvature),
        }
        return {**paper, **_limits(spec, model)}
    paper = {**_camera(spec, None, None), "n": n, "m": model.torus, "K": K, "kappa": list(ms.kappa),
             "rho": list(ms.collars), **common_goal, "y_goal": list(model.y_goal), "Kd": Kd}
    if model.goal_curvature:
        paper["goal_hessian_eigenvalues"] = list(model.goal_curvature)
    return {**paper, **_limits(spec, model)}
