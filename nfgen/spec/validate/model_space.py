"""The `model_space` section: the ordered interval (20) or the box torus (35) with its collars,
gains, workspace and joint-limit terms (docs/spec.md, "`model_space`")."""

from __future__ import annotations

import math

from nfgen.spec.kinds import FEATURE_KINDS
from nfgen.spec.model import BoxTorus, Chain, CoplanarPoints, JointSpace, OrderedInterval, Workspace
from nfgen.spec.reader import Reader, format_number
from nfgen.spec.source import Located
from nfgen.spec.validate.controller import read_gain

#: Largest exponent k of (21) accepted: beyond it s^k under/overflows a double near the goal.
MAX_K = 50


def read_model_space(r: Reader, node: Located, want: str, kind: str, configuration, features, camera=None):
    got = r.kind(node, "model_space", ["ordered_interval", "box_torus"])
    if got != want:
        r.fail(node.value["kind"].mark, "model_space.kind", f"a `{kind}` configuration uses the `{want}` model space",
               f"write `kind: {want}`")
    if got == "ordered_interval":
        m = r.mapping(node, "model_space", ["kind", "collars", "k"])
        n = len(features.l) if features else 3
        collars = r.numbers(m["collars"], "model_space.collars", length=n + 1, gt=0.0)
        bound = (2 * n + 3) / 2
        k = r.number(m["k"], "model_space.k", what="the NF exponent k")
        if not k > bound:
            r.fail(m["k"].mark, "model_space.k",
                   f"the NF exponent k must exceed (2n+3)/2 = {bound:g} for n = {n} features, got {format_number(k)}: below "
                   "that bound (21) is not a navigation function (Proposition 3)",
                   f"choose k > {bound:g}, for example k: {math.floor(bound) + 1}")
        if not k <= MAX_K:
            r.fail(m["k"].mark, "model_space.k",
                   f"the NF exponent k must be at most {MAX_K}, got {format_number(k)}: this cap is nfgen's, not the paper's "
                   f"(beyond it s^k under- or overflows a double near the goal and the collars)",
                   f"choose k between {math.floor(bound) + 1} and {MAX_K}; a k just above {bound:g} is the usual choice")
        k = int(k) if float(k).is_integer() else float(k)
        return OrderedInterval(collars=tuple(float(c) for c in collars), k=k)

    if isinstance(features, CoplanarPoints) or (features is None and kind == "se3"):
        # Section 4.3: Z = [-1, 1]^5 x S^1 through f of (33); no collars, a workspace instead
        m = r.mapping(node, "model_space", ["kind", "workspace", "K", "kappa"], ["limit_gain", "limit_band"])
        w = r.mapping(m["workspace"], "model_space.workspace", ["delta_min", "delta_max", "theta_max"])
        lo = r.number(w["delta_min"], "model_space.workspace.delta_min", gt=0.0, what="a depth")
        hi = r.number(w["delta_max"], "model_space.workspace.delta_max", gt=0.0, what="a depth")
        if not lo < hi:
            r.fail(w["delta_max"].mark, "model_space.workspace.delta_max",
                   f"expected delta_max > delta_min = {lo:g}, got {hi:g}", "the far plane must lie beyond the near one")
        th = r.number(w["theta_max"], "model_space.workspace.theta_max", gt=0.0, lt=math.pi / 2,
                      what="the facing bound theta_max of (32), in radians, below pi/2:",
                      fix="choose theta_max below pi/2 = 1.5708, e.g. 1.0")
        K = read_gain(r, m["K"], "model_space.K", 5)
        kappa = r.numbers(m["kappa"], "model_space.kappa", length=1, gt=0.0)
        return BoxTorus(collars=(), K=K, kappa=tuple(map(float, kappa)), workspace=Workspace(float(lo), float(hi), float(th)),
                        **_limit_terms(r, m, configuration))
    if isinstance(configuration, JointSpace):
        n = sum(b is not None for b in configuration.bounds)
        m_ = len(configuration.bounds) - n
        widths = [hi - lo for b in configuration.bounds if b is not None for lo, hi in [b]]
    else:
        # a feature's image box (each coordinate against the image's width or height) and circles
        # (features that failed to load: read the collars as a pointer's, the chain's other kind)
        fk = FEATURE_KINDS[features.kind if features is not None else "pointer"]
        n, m_ = fk.box, fk.angles
        widths = [hi - lo for lo, hi in zip(camera.y_min, camera.y_max)] if camera is not None else None
    m = r.mapping(node, "model_space", ["kind", "collars", "K", "kappa"], ["limit_gain", "limit_band"])
    collars = r.numbers(m["collars"], "model_space.collars", length=n, gt=0.0)
    for i, (c, w) in enumerate(zip(collars, widths or [])):
        if 2 * c >= w:
            r.fail(m["collars"].value[i].mark, f"model_space.collars[{i}]",
                   f"the collar {c:g} leaves nothing of a box {w:g} wide (I_rho needs 2 rho_{i + 1} < {w:g})",
                   f"choose a collar below {w / 2:g}")
    K = read_gain(r, m["K"], "model_space.K", n)
    kappa = r.numbers(m["kappa"], "model_space.kappa", length=m_, min_length=0, gt=0.0)
    return BoxTorus(collars=tuple(map(float, collars)), K=K, kappa=tuple(map(float, kappa)),
                    **_limit_terms(r, m, configuration))


def _limit_terms(r: Reader, m: dict, configuration) -> dict:
    """lambda and the band of the joint-limit terms of phi-bar; only a chain with limits has them."""
    out = {}
    for key, what, bounds, fix in (
            ("limit_gain", "a positive gain", {"gt": 0.0}, "choose a positive weight such as 1.0 (the scale of K)"),
            ("limit_band", "the share of each half-range next to a limit where the limit terms act",
             {"gt": 0.0, "le": 1.0}, "choose a share in (0, 1], such as 0.25")):
        if key not in m:
            continue
        if not (isinstance(configuration, Chain) and any(lim is not None for lim in configuration.limits)):
            r.fail(m[key].mark, f"model_space.{key}", "only a chain with `limits` has joint-limit terms in its NF",
                   f"remove `{key}`, or give the chain `limits:`")
        out[key] = float(r.number(m[key], f"model_space.{key}", what=what, fix=fix, **bounds))
    return out
