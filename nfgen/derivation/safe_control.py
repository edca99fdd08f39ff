"""A defined command everywhere (issue 35, item 3): `safe_control(q, qdot)`, for a spec with
dynamics, returns a finite torque for every finite input, with a status that says which law gave
it (docs/generated-api.md, "safe_control"):

- OK: (q, qdot) in E (15): the NF law (13), `control`; Proposition 2's guarantee holds.
- SAFE_OUTSIDE_E: q in D, eta >= Kp: the NF law still (it is defined on D and damps), but the
  guarantee does not hold: a robot driver may slow down (`speed_limit`).
- SAFE_RECOVERY: q outside D with the camera map defined (every feature in front of the camera),
  an image model space: u = -Kp D_q(g o c)^T Dphi~(z_c)^T - K_d qdot (+ g(q)), the NF's gradient
  continued inward from the collar: z = g(c(q)) with its box coordinates clamped to
  +-RECOVERY_CLAMP, the gradient of phi~ there pulled back through D(g o c) at q (joint-limit
  terms left out: outside a limit they are undefined).
- SAFE_HOLD: elsewhere (a feature behind the camera; the pose chart's and the ordered interval's
  model spaces, whose coordinates do not continue past D in a box): u = -K_d qdot (+ g(q)),
  damping and gravity compensation, so the arm never goes limp.
- SAFE_DAMPING: where even g(q) is undefined (a free body's chart): u = -K_d qdot.
"""

from __future__ import annotations

import sympy as sp

from nfgen.derivation.chart import as_column, checks_by_stage, fn
from nfgen.derivation.composites import Composite
from nfgen.derivation.ir import Arg
from nfgen.symbolic import constant, constant_matrix, symbols

#: The box coordinates of z are clamped to +-this before the NF's gradient is taken outside D (the
#: position command's inner margin of x_1..x_3): the push there is the NF's own, 5 % inside the face.
RECOVERY_CLAMP = 0.95

#: safe_control's statuses (not errors: its command is finite and meant to be applied).
STATUSES = {"SAFE_OUTSIDE_E": (9, "q in D but eta >= Kp: the NF law (13), without Proposition 2's guarantee"),
            "SAFE_RECOVERY": (10, "q outside D: the NF gradient continued inward from the collar, damping and "
                                  "gravity compensation"),
            "SAFE_HOLD": (11, "q outside D where no push is defined (a feature behind the camera, a pose-chart or "
                              "ordered-interval model space): damping and gravity compensation"),
            "SAFE_DAMPING": (12, "the plant's gravity undefined at q: damping alone")}


def safe_control_functions(spec, geometry, model, chart, plant, arg_q: Arg, arg_qd: Arg):
    """(kernels, composites) of safe_control, for a spec with dynamics."""
    nq = geometry.nq
    kp = constant(spec.controller.Kp)
    Kd = constant_matrix(spec.controller.Kd)
    damping = -(Kd * sp.Matrix(arg_qd.symbols))
    compensated = spec.controller.gravity_compensation
    gravity = sp.Matrix(plant.gravity) if compensated else sp.zeros(nq, 1)
    gravity_layers = (tuple(plant.layers) + tuple(plant.gravity_layers)) if compensated else ()
    plant_checks = checks_by_stage(plant.conditions, "NOT_VISIBLE") if compensated else []
    defs = [
        fn("damping_command", "u = -K_d qdot: safe_control where nothing else is defined.", [arg_qd], (), [],
           [(Arg("u", (nq,)), as_column(damping))], public=False),
        fn("hold_command", "u = -K_d qdot" + (" + g(q)" if compensated else "") + ": safe_control outside D where "
           "no push is defined (damping and gravity compensation).", [arg_q, arg_qd], gravity_layers,
           plant_checks, [(Arg("u", (nq,)), as_column(damping + gravity))], public=False),
    ]
    kernels = ["in_domain", "control", "hold_command", "damping_command"]
    recovering = model.pose_chart is None and model.kind == "box_torus"    # an image box torus (Example 2)
    if recovering:
        defs.append(recovery_command(geometry, model, chart, arg_q, arg_qd, kp, damping + gravity,
                                     gravity_layers, plant_checks))
        kernels.insert(2, "recovery_command")
    composite = Composite(
        "safe_control", "A finite command for every finite (q, qdot), with a status: the NF law (13) in E (OK), the "
        "NF law outside E (SAFE_OUTSIDE_E), outside D " + ("the NF gradient continued inward from the collar "
        "(SAFE_RECOVERY) or " if recovering else "") + "damping and gravity compensation (SAFE_HOLD), "
        "damping alone (SAFE_DAMPING).", (arg_q, arg_qd), (Arg("u", (nq,)),), kernels=tuple(kernels),
        composites=("in_safe_set",), runtime=("finite", "fill_nan"))
    return defs, (composite,)


def recovery_command(geometry, model, chart, arg_q, arg_qd, kp, rest, gravity_layers, plant_checks):
    """-Kp D_q(g o c)^T Dphi~(z_c)^T + rest, z_c = g(c(q)) clamped into the box (an image chart)."""
    n_box = len(model.z) - model.torus
    zc = symbols("zrc", len(model.z))
    clamp = tuple((zc[i], sp.Min(sp.Max(model.z[i], -sp.Float(RECOVERY_CLAMP)), sp.Float(RECOVERY_CLAMP))
                  if i < n_box else model.z[i]) for i in range(len(model.z)))
    # the model's intermediates again, at z_c, under names of their own (a kernel lowered with the
    # others must not bind one name twice)
    rename = {b: sp.Symbol(f"{b.name}_rc", real=True) for b, _ in model.model_bindings}
    at_zc = {**dict(zip(model.z, zc)), **rename}
    model_at_zc = tuple((rename[b], e.xreplace(at_zc)) for b, e in model.model_bindings)
    gradient = model.nf_gradient.xreplace(at_zc)
    layers = (geometry.q_bindings, model.image_bindings, tuple(zip(model.z, model.image_to_model)), clamp, model_at_zc)
    push = chart.pull(sp.Matrix(gradient))
    u = -kp * sp.Matrix(push) + rest
    in_front = checks_by_stage(tuple(c for c in geometry.visible if c.stage == 0), "NOT_VISIBLE")
    return fn("recovery_command", "-Kp D_q(g o c)^T Dphi~(z_c)^T - K_d qdot (+ g(q)), z_c = g(c(q)) clamped to "
              f"+-{RECOVERY_CLAMP:g}: safe_control outside D, the NF gradient continued inward from the collar.",
              [arg_q, arg_qd], layers + gravity_layers, in_front + plant_checks, [(Arg("u", (len(geometry.q),)),
                                                                                 as_column(u))], public=False)
