"""From a `Located` YAML tree to a `Spec`, refusing every mistake with file:line:column.

The schema is documented in docs/spec.md; each rule below has its message there.
"""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np

from nfgen.errors import SpecError
from nfgen.spec.model import SE2, CollinearPoints, Controller, OrderedInterval, Pinhole1D, Spec
from nfgen.spec.reader import SPEC_NAME, Invalid, Reader
from nfgen.spec.source import Located, load_file, load_text, plain

TOP_REQUIRED = ("name", "configuration", "camera", "features", "model_space", "goal", "controller")
TOP_OPTIONAL = ("description",)

#: Largest exponent k of (21) accepted: beyond it s^k under/overflows a double near the goal.
MAX_K = 50


def load_spec(path) -> Spec:
    tree, file = load_file(path)
    return validate(tree, file)


def load_spec_text(text: str, file: str = "<spec>") -> Spec:
    return validate(load_text(text, file), file)


def validate(tree: Located, file: str) -> Spec:
    r = Reader(file)
    try:
        top = r.mapping(tree, "", TOP_REQUIRED, TOP_OPTIONAL)
    except Invalid:
        raise SpecError(r.diagnostics) from None

    name = r.section(lambda: r.identifier(top["name"], "name", pattern=SPEC_NAME, what="a lower-case C identifier"))
    description = r.section(lambda: r.string(top["description"], "description")) if "description" in top else ""
    configuration = r.section(lambda: _configuration(r, top["configuration"]))
    camera = r.section(lambda: _camera(r, top["camera"]))
    features = r.section(lambda: _features(r, top["features"]))
    model_space = r.section(lambda: _model_space(r, top["model_space"], features))
    nq = configuration.dimension if configuration else None
    goal = r.section(lambda: _goal(r, top["goal"], nq))
    controller = r.section(lambda: _controller(r, top["controller"], nq))
    if r.diagnostics:
        raise SpecError(r.diagnostics)

    canonical = json.dumps(plain(tree), sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return Spec(
        name=name, description=description or "", configuration=configuration, camera=camera,
        features=features, model_space=model_space, goal_q=goal, controller=controller, file=file,
        sha256=hashlib.sha256(canonical.encode()).hexdigest(), canonical=canonical, marks=dict(r.marks),
    )


# -- sections --------------------------------------------------------------------------------


def _configuration(r: Reader, node: Located) -> SE2:
    r.kind(node, "configuration", ["se2"])
    m = r.mapping(node, "configuration", ["kind"], ["coordinates"])
    coords = ("T_x", "T_y", "theta")
    if "coordinates" in m:
        coords = tuple(r.list_of(m["coordinates"], "configuration.coordinates", r.identifier, length=3,
                                 what="coordinate names"))
        if len(set(coords)) != len(coords):
            r.fail(m["coordinates"].mark, "configuration.coordinates", f"coordinate names must differ, got {list(coords)}",
                   "give each coordinate its own name, e.g. [T_x, T_y, theta]")
    return SE2(coordinates=coords)


def _camera(r: Reader, node: Located) -> Pinhole1D:
    r.kind(node, "camera", ["pinhole_1d"])
    m = r.mapping(node, "camera", ["kind", "fov"])
    fov = r.mapping(m["fov"], "camera.fov", ["alpha_min", "alpha_max"])
    half = math.pi / 2
    what = "an angle in radians strictly inside (-pi/2, pi/2)"
    fix = "FOV angles are measured from the optical axis; use values such as -0.6 and 0.6"
    lo = r.number(fov["alpha_min"], "camera.fov.alpha_min", gt=-half, lt=half, what=what, fix=fix)
    hi = r.number(fov["alpha_max"], "camera.fov.alpha_max", gt=-half, lt=half, what=what, fix=fix)
    if not lo < hi:
        r.fail(fov["alpha_max"].mark, "camera.fov.alpha_max", f"expected alpha_max > alpha_min = {lo:g}, got {hi:g}",
               "swap the two angles or widen the field of view")
    return Pinhole1D(alpha_min=lo, alpha_max=hi)


def _features(r: Reader, node: Located) -> CollinearPoints:
    r.kind(node, "features", ["collinear_points"])
    m = r.mapping(node, "features", ["kind", "l"])
    l = r.numbers(m["l"], "features.l", length=3)
    for i in range(1, len(l)):
        if not l[i] > l[i - 1]:
            r.fail(m["l"].value[i].mark, f"features.l[{i}]",
                   f"offsets must increase strictly (l_1 < l_2 < l_3), but l[{i}] = {l[i]:g} <= l[{i - 1}] = {l[i - 1]:g}",
                   "list the feature offsets along the body x-axis in increasing order")
    return CollinearPoints(l=tuple(float(v) for v in l))


def _model_space(r: Reader, node: Located, features: CollinearPoints | None) -> OrderedInterval:
    r.kind(node, "model_space", ["ordered_interval"])
    m = r.mapping(node, "model_space", ["kind", "collars", "k"])
    n = len(features.l) if features else 3
    collars = r.numbers(m["collars"], "model_space.collars", length=n + 1, gt=0.0)
    bound = (2 * n + 3) / 2
    k = r.number(m["k"], "model_space.k", gt=bound, le=MAX_K,
                 what=f"the NF exponent k, > (2n+3)/2 = {bound:g} for n = {n} features (Proposition 3)",
                 fix=f"choose k > {bound:g}, for example k: {math.floor(bound) + 1}")
    k = int(k) if float(k).is_integer() else float(k)
    return OrderedInterval(collars=tuple(float(c) for c in collars), k=k)


def _goal(r: Reader, node: Located, nq: int | None) -> tuple[float, ...]:
    m = r.mapping(node, "goal", ["q"])
    q = r.numbers(m["q"], "goal.q", length=nq)
    return tuple(float(v) for v in q)


def _controller(r: Reader, node: Located, nq: int | None) -> Controller:
    m = r.mapping(node, "controller", ["Kd"], ["metric"])
    kd = _gain(r, m["Kd"], "controller.Kd", nq)
    metric = _gain(r, m["metric"], "controller.metric", nq) if "metric" in m else None
    if kd is None or nq is None:
        raise Invalid("controller")
    eye = tuple(tuple(1.0 if i == j else 0.0 for j in range(nq)) for i in range(nq))
    return Controller(Kd=kd, metric=metric or eye)


def _gain(r: Reader, node: Located, path: str, nq: int | None):
    """A positive scalar, a positive vector (diagonal) or a symmetric positive definite matrix."""
    if nq is None:
        return None
    if not isinstance(node.value, list):
        g = r.number(node, path, gt=0.0, what="a positive gain")
        return tuple(tuple(float(g) if i == j else 0.0 for j in range(nq)) for i in range(nq))
    if node.value and isinstance(node.value[0].value, list):
        rows = r.matrix(node, path, nq, nq)
        mat = np.array(rows, dtype=float)
        if not np.allclose(mat, mat.T, rtol=0, atol=1e-12 * max(1.0, np.abs(mat).max())):
            r.fail(node.mark, path, "expected a symmetric matrix", "make the matrix equal to its transpose")
        if np.linalg.eigvalsh(mat).min() <= 0:
            r.fail(node.mark, path, f"expected a positive definite matrix, smallest eigenvalue {np.linalg.eigvalsh(mat).min():.3g}",
                   "use positive diagonal gains or a matrix with positive eigenvalues")
        return tuple(tuple(float(v) for v in row) for row in rows)
    diag = r.numbers(node, path, length=nq, gt=0.0)
    return tuple(tuple(float(diag[i]) if i == j else 0.0 for j in range(nq)) for i in range(nq))
