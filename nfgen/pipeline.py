"""The whole pipeline, one call per stage:

spec (YAML) -> validated Spec -> Geometry (camera map, visible set) -> ModelSpace (g, NF)
-> Derivation (kernels) -> render context -> files.
"""

from __future__ import annotations

import gc
import math
from contextlib import contextmanager
from dataclasses import dataclass

from nfgen.derivation import derive
from nfgen.errors import DerivationError, Diagnostic, SpecError
from nfgen.geometry import Geometry, build_geometry
from nfgen.model_space import ModelSpace, build_model_space
from nfgen.model_space.domain import safe_set
from nfgen.render import render_files
from nfgen.render.targets import DEFAULT_TARGETS
from nfgen.spec import Spec, load_spec
from nfgen.symbolic import evaluate


#: Hess phi(q*) with a larger condition number than this draws a warning (a goal near a
#: kinematic singularity): the slowest mode of the flow is that many times slower than the fastest.
CONDITION_WARNING = 1e3


@dataclass(frozen=True)
class Problem:
    """A validated spec with its geometry and model space (everything before the derivation),
    and the warnings about it (``Diagnostic``s that do not stop generation)."""

    spec: Spec
    geometry: Geometry
    model: ModelSpace
    warnings: tuple[Diagnostic, ...] = ()
    #: the loop's predicted settling at q* (`dynamics.settling`): {"first_order": ..., "second_order": ...}
    settling: dict | None = None


@contextmanager
def symbolic_work():
    """Python's cycle collector paused while SymPy builds expressions: the derivation allocates
    hundreds of thousands of objects that live as long as it does (in SymPy's caches and the
    kernels' layers), and each full collection walks all of them again; the four committed specs
    generate in about a tenth less CPU so, for some 10 MB more at the peak.  Nested uses pause it
    once; it runs again afterwards as before (collecting whatever cycles were left)."""
    paused = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if paused:
            gc.enable()


def build_problem(spec: Spec) -> Problem:
    with symbolic_work():
        geometry = build_geometry(spec)
        model = build_model_space(spec, geometry)
        check_goal(spec, geometry, model)
        at_goal = goal_plant(spec, geometry, model)
        if spec.controller.damping_ratio is not None:
            spec = tuned_gains(spec, model, at_goal)
        settling = predicted_settling(spec, model, at_goal)
        return Problem(spec, geometry, model, goal_warnings(spec, model) + settling_warnings(spec, settling), settling)


def goal_plant(spec: Spec, geometry: Geometry, model: ModelSpace):
    """(M(q*) at `exact.DIGITS` digits, the joints' viscous friction) of a spec with dynamics and an
    exact Hess phi(q*), else None: what the gain rule and the settling prediction need."""
    if spec.dynamics is None or not model.goal_hessian:
        return None
    from nfgen.dynamics import build_plant
    from nfgen.dynamics.critical_damping import goal_mass_matrix

    plant = build_plant(spec, geometry)
    return goal_mass_matrix(plant, geometry, spec.goal_q), tuple(plant.viscous) or (0.0,) * geometry.nq


def predicted_settling(spec: Spec, model: ModelSpace, at_goal) -> dict | None:
    """The slowest local rate at q* and the 5 % settling time it predicts, of the first-order flow
    (12) and, with dynamics, of the damped loop (13) on the plant (`dynamics.settling`)."""
    if not model.goal_hessian:
        return None
    from nfgen.dynamics.settling import first_order, second_order

    out = {"first_order": first_order(spec.controller.metric, model.goal_hessian)}
    if at_goal is not None:
        M, viscous = at_goal
        out["second_order"] = second_order(M, model.goal_hessian, spec.controller.Kp, spec.controller.Kd, viscous)
    if spec.controller.horizon is not None:
        out["horizon"] = spec.controller.horizon
    return out


#: Without `controller.horizon`, a predicted 5 % settling time beyond this many seconds draws a warning.
SETTLING_WARNING = 60.0


def settling_warnings(spec: Spec, settling: dict | None) -> tuple[Diagnostic, ...]:
    """A loop predicted to settle later than the spec's horizon (or SETTLING_WARNING s): a goal near
    a singularity, or gains out of scale, found before anything runs (issue 35)."""
    if not settling:
        return ()
    loop = settling.get("second_order") or settling["first_order"]
    limit = spec.controller.horizon if spec.controller.horizon is not None else SETTLING_WARNING
    t5 = loop["settling_time_5pct"]
    if t5 <= limit:
        return ()
    which = "the damped loop (13) on the plant" if "second_order" in settling else "the flow (12)"
    return (spec.diagnostic(
        "goal.q", f"{which}, linearised at q*, settles to 5 % in {t5:.4g} s (slowest rate {loop['slowest_rate']:.3g}/s), "
        f"beyond {'the horizon' if spec.controller.horizon is not None else 'the threshold'} of {limit:g} s",
        "move the goal away from a kinematic singularity (a small eigenvalue of Hess phi(q*)), raise Kp or K (model "
        "space), tune K_d (`Kd: critical`), or state a longer `controller.horizon`"),)


def tuned_gains(spec: Spec, model: ModelSpace, at_goal) -> Spec:
    """The spec with `Kd: critical` computed at the goal (`dynamics.critical_damping`)."""
    from dataclasses import replace

    from nfgen.dynamics.critical_damping import CriticalDampingError, critical_damping

    if not model.goal_hessian:
        spec.refuse("controller.Kd", f"`Kd: critical` needs Hess phi(q*), which nfgen computes for a box-torus model "
                    f"space, not for the {model.kind}", "give K_d as numbers")
    ctl = spec.controller
    M, viscous = at_goal
    try:
        Kd = critical_damping(M, model.goal_hessian, ctl.Kp, ctl.damping_ratio, viscous)
    except CriticalDampingError as exc:
        spec.refuse("controller.Kd", f"`Kd: critical` cannot be met at the goal: {exc}",
                    "move the goal away from a singularity, or give K_d as numbers")
    return replace(spec, controller=replace(ctl, Kd=Kd))


def goal_warnings(spec: Spec, model: ModelSpace) -> tuple[Diagnostic, ...]:
    """An ill-conditioned Hess phi(q*): near q* the flow (12) with metric M decays as exp(-lambda t)
    along each eigenvector of M^-1 Hess, so the slowest direction needs ~1/(alpha lambda_min) steps
    per e-fold where the fastest allows alpha < 2/lambda_max."""
    eig = model.goal_curvature
    if not eig or not all(math.isfinite(v) for v in eig) or eig[0] <= 0:
        return ()
    condition = eig[-1] / eig[0]
    if condition <= CONDITION_WARNING:
        return ()
    return (spec.diagnostic(
        "goal.q",
        f"Hess phi(q*) is ill-conditioned: eigenvalues {eig[0]:.3g} ... {eig[-1]:.3g}, condition number "
        f"{condition:.3g} (the goal is near a kinematic singularity, or a gain of K is out of scale): near q* the "
        f"first-order flow (12) and the damped controller (13) settle {condition:.3g} times slower along the slowest "
        f"direction than along the fastest, and a discrete step below 2 / lambda_max = {2 / eig[-1]:.3g} needs at "
        f"least {condition / 2:.3g} steps per e-fold of the error along it",
        "move the goal away from the singularity (for an arm, away from q5 = 0, a stretched elbow or the shoulder "
        "axis), or scale K; the position command (metric Hess phi(q*)) compensates near q* only"),)


def check_goal(spec: Spec, geometry: Geometry, model: ModelSpace) -> None:
    """The goal q* must lie in the interior of D = c^-1(I_rho) (Section 4: G in the interior of D)."""
    at_goal = dict(zip(geometry.q, spec.goal_q))
    layers, groups = safe_set(geometry, model)
    conditions = [c for group, _ in groups for c in group]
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


def generate(spec: Spec, targets=DEFAULT_TARGETS, warnings: list | None = None) -> dict[str, str]:
    """File name -> text of everything generated for ``spec``; its warnings go to ``warnings``."""
    problem = build_problem(spec)
    if warnings is not None:
        warnings.extend(problem.warnings)
    return generate_problem(problem, targets)


def generate_problem(problem: Problem, targets=DEFAULT_TARGETS) -> dict[str, str]:
    """File name -> text of everything generated for a built problem (the derivation and render
    stages), for callers that keep the problem (`nfgen bench` builds its peers from it)."""
    spec = problem.spec
    with symbolic_work():
        try:
            derivation = derive(spec, problem.geometry, problem.model, problem.settling)
        except DerivationError as exc:
            spec.refuse("", f"the spec is valid, but {exc}",
                        "check that the camera, the features and the collars leave a non-empty safe set D")
        return render_files(spec.header, derivation, targets)


def generate_file(path, targets=DEFAULT_TARGETS, warnings: list | None = None) -> tuple[Spec, dict[str, str]]:
    spec = load_spec(path)
    return spec, generate(spec, targets, warnings)


__all__ = ["Problem", "SpecError", "build_problem", "generate", "generate_file", "generate_problem"]
