"""The whole pipeline, one call per stage:

spec (YAML) -> validated Spec -> Geometry (camera map, visible set) -> ModelSpace (g, NF)
-> Derivation (kernels) -> render context -> files.
"""

from __future__ import annotations

from dataclasses import dataclass

from nfgen.derivation import derive
from nfgen.derivation.functions import domain_of_q
from nfgen.errors import SpecError
from nfgen.geometry import Geometry, build_geometry
from nfgen.model_space import ModelSpace, build_model_space
from nfgen.render import render_files
from nfgen.render.emit import TARGETS
from nfgen.spec import Spec, load_spec
from nfgen.symbolic import evaluate


@dataclass(frozen=True)
class Problem:
    """A validated spec with its geometry and model space (everything before the derivation)."""

    spec: Spec
    geometry: Geometry
    model: ModelSpace


def build_problem(spec: Spec) -> Problem:
    geometry = build_geometry(spec)
    model = build_model_space(spec, geometry)
    check_goal(spec, geometry, model)
    return Problem(spec, geometry, model)


def check_goal(spec: Spec, geometry: Geometry, model: ModelSpace) -> None:
    """The goal q* must lie in the interior of D = c^-1(I_rho) (Section 4: G in the interior of D)."""
    at_goal = dict(zip(geometry.q, spec.goal_q))
    layers, _, conditions = domain_of_q(geometry, model)
    bindings = tuple(b for layer in layers for b in layer)
    values = evaluate([c.expr for c in conditions], bindings, at_goal)
    problems = []
    for cond, margin in zip(conditions, values):
        value = complex(margin)
        if not (value.imag == 0 and value.real > 0):
            problems.append(f"{cond.what} fails (margin {value.real:.4g})")
            break  # later conditions assume the earlier ones (a depth > 0 before a projection)
    if problems:
        spec.refuse("goal.q", f"the goal q* = {list(spec.goal_q)} is not inside the safe set D: " + "; ".join(problems),
                    "choose a goal within the joint limits where every feature is in view, in front of the camera, "
                    "facing it and clear of the collars (e.g. with the features near the image centre)")


def generate(spec: Spec, targets=TARGETS) -> dict[str, str]:
    """File name -> text of everything generated for ``spec``."""
    problem = build_problem(spec)
    derivation = derive(spec, problem.geometry, problem.model)
    return render_files(spec, derivation, problem.model, targets)


def generate_file(path, targets=TARGETS) -> tuple[Spec, dict[str, str]]:
    spec = load_spec(path)
    return spec, generate(spec, targets)


__all__ = ["Problem", "SpecError", "build_problem", "generate", "generate_file"]
