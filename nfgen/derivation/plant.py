"""The plant's functions (Section 3.2, eqs. (11), (14), (15)): M(q), g(q), C(q, qdot) qdot, the
energy eta = Kp phi + 1/2 qdot^T M(q) qdot and the safe set E = {(q, qdot) : q in D, eta < Kp}.

Proposition 2: under u = -Kp D_q phi^T - K_d qdot (+ g(q)), eta does not increase, so a start
in E never reaches the boundary of D.  `speed_limit` is the largest s with (q, s qdot) in E,
s = sqrt(Kp (1 - phi) / (1/2 qdot^T M qdot)): a controller may scale a commanded velocity by
min(1, s) instead of refusing to engage.
"""

from __future__ import annotations

from nfgen.derivation.composites import Composite
from nfgen.derivation.chart import checks_by_stage, fn
from nfgen.derivation.ir import Arg
from nfgen.dynamics import Plant


def dynamics_functions(spec, plant: Plant, arg_q: Arg, arg_qd: Arg):
    """The kernels and composites of the plant (energy, in_safe_set and speed_limit all read the one
    composite energy_parts, over the kernels nf and mass_matrix, so eta and the test eta < Kp
    round alike)."""
    nq = len(plant.qd)
    chart = checks_by_stage(plant.conditions, "NOT_VISIBLE")
    M = plant.mass_matrix
    mass = plant.layers + plant.mass_layers
    motor = "; the motors' reflected inertia G^2 J_m on the diagonal" if any(plant.reflected) else ""
    defs = [
        fn("mass_matrix", f"Mass matrix M(q) of the plant (11), shape (NQ, NQ), symmetric positive definite{motor}.",
           [arg_q], mass, chart, [(Arg("M", (nq, nq)), tuple(M[i, j] for i in range(nq) for j in range(nq)))]),
        fn("gravity_torque", "Gravity torque g(q) of (11): the generalised force that holds q against gravity"
           + ("." if spec.dynamics.has_gravity else " (zero: the spec's plant has no gravity)."),
           [arg_q], plant.layers + plant.gravity_layers, chart, [(Arg("tau", (nq,)), plant.gravity)]),
        fn("coriolis", "Coriolis and centrifugal forces C(q, qdot) qdot of (11) (a vector, no friction).",
           [arg_q, arg_qd], plant.layers + plant.velocity_layers, chart, [(Arg("c", (nq,)), plant.coriolis)]),
    ]
    composites = (
        # phi by nf and M by mass_matrix: the kernel of both lowered together held the chain's
        # frames twice and M's quadratic form expanded (34 KB of the PUMA's C)
        Composite("energy_parts", "phi(q) and the kinetic energy 1/2 qdot^T M(q) qdot, for eta of (14).",
                  (arg_q, arg_qd), (Arg("parts", (2,)),), kernels=("nf", "mass_matrix"),
                  runtime=("finite", "fill_nan"), public=False, extra_ops=2 * nq * nq + 1),
        Composite("in_safe_set", "True iff q lies in D and eta = Kp phi + 1/2 qdot^T M qdot < Kp: (q, qdot) in the "
                  "safe set E of (15), eta as energy computes it.", (arg_q, arg_qd), (), composites=("energy_parts",),
                  extra_ops=3, returns_bool=True),
        Composite("energy", "Energy eta = Kp phi(q) + 1/2 qdot^T M(q) qdot of (14), on D.", (arg_q, arg_qd),
                  (Arg("eta", (1,)),), composites=("energy_parts",), runtime=("finite", "fill_nan"), extra_ops=2),
        Composite("speed_limit", "Largest s such that (q, s qdot) lies in the safe set E of (15): sqrt(Kp (1 - "
                  "phi) / (1/2 qdot^T M qdot)), +infinity for qdot = 0.", (arg_q, arg_qd), (Arg("s", (1,)),),
                  composites=("energy_parts",), runtime=("finite", "fill_nan"), extra_ops=4),
    )
    return defs, composites


def plant_manifest(spec, plant: Plant) -> dict:
    """The manifest's `dynamics` block: what the plant needs beyond the generated functions."""
    dyn = spec.dynamics
    return {"gravity": list(dyn.gravity) if dyn.gravity is not None else None,
            "reflected_inertia": list(plant.reflected), "viscous_friction": list(plant.viscous),
            "Kp": spec.controller.Kp, "gravity_compensation": spec.controller.gravity_compensation,
            "safe_set": "E = {(q, qdot): q in D, Kp phi(q) + 1/2 qdot^T M(q) qdot < Kp} (15)"}
