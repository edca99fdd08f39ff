"""The generated functions of the contract, as symbolic expressions (Section 4).

Each function is written through the paper's named intermediates: y = c(q), z = g(y), and the
model space's own (the collar gaps), which `lowering.lower` keeps as atoms.  Derivatives follow
the structure the paper gives, each factor from its own small expression:
D_q phi^T = Dc^T Dg^T Dphi~^T (Section 4), with Dc the Jacobian of the camera map alone and
Dphi~ the gradient of the model NF alone; the composition is a matrix product.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from nfgen import exact
from nfgen.derivation.chart import Chart, as_column, as_entries, checks_by_stage, domain_of_q, fn, nf_of_q
from nfgen.derivation import pose_chart
from nfgen.derivation.composites import Composite
from nfgen.derivation.family import Family, lower_family
from nfgen.derivation.ir import Arg, FunctionDef, Kernel
from nfgen.derivation.inverse_camera_map import InverseCameraMap, inverse_camera_map
from nfgen.derivation.lens import LensRecord, lens_composites, lens_record
from nfgen.derivation.lowering import clear_layer_cache, lower
from nfgen.derivation.plant import dynamics_functions, plant_manifest
from nfgen.derivation.safe_control import safe_control_functions
from nfgen.dynamics import build_plant
from nfgen.geometry import Geometry
from nfgen.derivation.position_command import paper_entries
from nfgen.model_space import MODEL_SPACES, ModelSpace, kind_of
from nfgen.runtime import closure
from nfgen.spec.model import Spec
from nfgen.symbolic import constant, constant_matrix, matmul, read_roots, symbols


#: How the docstring of nf names the joint-limit terms.
LIMITS_DOC = ", with the joint limits as obstacles: phi = sigma(phi-bar + beta(q)) (37)."


@dataclass(frozen=True)
class Derivation:
    """Everything the render stage prints: the kernels, the composite functions built on them
    (`composites`), the dimensions, the record of c^-1 where g holds it (`inverse_camera_map`),
    the manifest's `paper` block (written by the model space: `model_space.MODEL_SPACES`) and
    `dynamics` block, and the few numbers the modules state (q*, z*, Kp).  Every name a
    composite calls must exist: a kernel of this derivation, a composite before it, or a runtime
    routine (checked here, at generation)."""

    kernels: tuple[Kernel, ...]
    nq: int
    ny: int
    nz: int
    composites: tuple[Composite, ...] = ()
    chain: bool = False
    plant: dict | None = None       # the manifest's `dynamics` block (`plant.plant_manifest`)
    families: tuple[Family, ...] = ()   # kernels the C target computes in one function each
    model_space: str = ""           # the manifest's `model_space` (ModelSpace.kind)
    inverse_camera_map: InverseCameraMap | None = None
    paper: dict = field(default_factory=dict)
    q_goal: tuple[float, ...] = ()
    z_goal: tuple[float, ...] = ()
    kp: float = 1.0                 # the potential gain of eta (14), which the composites read
    lens: LensRecord | None = None  # a calibrated camera's lens: undistort_points (`derivation.lens`)

    @property
    def pose_chart(self) -> bool:
        """Whether g holds the inverse camera map (Section 4.3): pose_from_image and its kin."""
        return self.inverse_camera_map is not None

    def __post_init__(self):
        kernels = {k.name for k in self.kernels}
        before: set[str] = set()
        for c in self.composites:
            missing = [k for k in c.kernels if k not in kernels] + [k for k in c.composites if k not in before]
            if missing:
                raise ValueError(f"composite {c.name} calls {', '.join(missing)}, which the derivation does not define")
            closure(c.runtime)              # KeyError naming an unknown runtime routine
            before.add(c.name)

    def kernel(self, name: str) -> Kernel:
        return next(k for k in self.kernels if k.name == name)


def controller_gains(spec: Spec) -> tuple[list[list[float]], list[list[float]]]:
    """-M^-1 of the first-order field (12) and K_d of the damped control (13), as numbers (the
    constants nfgen has always printed: M^-1 exact, each entry rounded once, so symmetric where M
    is and the same on every machine); the potential gain Kp is `spec.controller.Kp`."""
    minv = constant_matrix(exact.to_floats(exact.inverse(spec.controller.metric)))
    kd = constant_matrix(spec.controller.Kd)
    return [[float(-v) for v in minv.row(i)] for i in range(minv.rows)], \
        [[float(v) for v in kd.row(i)] for i in range(kd.rows)]


def _combination(row, xs) -> sp.Expr:
    """sum_j row_j x_j over the row's non-zero constants."""
    return sum((constant(c) * x for c, x in zip(row, xs) if c != 0.0), sp.Integer(0))


def controller_functions(spec: Spec, arg_q: Arg, arg_qd: Arg, of_q, in_d, grad_q, plant=None) -> list[FunctionDef]:
    """(12) and (13) as kernels on D_q phi^T: gradient_step = -M^-1 D_q phi^T and control = -Kp
    D_q phi^T - K_d qdot (+ g(q) with the ``plant``'s gravity, its layers lowered with the NF's so
    they share the sines and cosines of q).  Lowered with the other functions of q (`lowered`),
    each shares the gradient's steps in C and adds only its own products with the gains."""
    nq = len(grad_q)
    minus_minv, kd = controller_gains(spec)
    grad = as_column(grad_q)
    step = tuple(_combination(row, grad) for row in minus_minv)
    layers, checks, tau = of_q, list(in_d), (sp.Integer(0),) * nq
    if plant is not None:
        layers = of_q + tuple(plant.layers) + tuple(plant.gravity_layers)
        checks += checks_by_stage(plant.conditions, "NOT_VISIBLE")
        tau = tuple(plant.gravity)
    kp = constant(spec.controller.Kp)
    u = tuple(-kp * g - _combination(row, arg_qd.symbols) + t for row, g, t in zip(kd, grad, tau))
    gravity = plant is not None
    return [
        fn("gradient_step", "First-order field qdot = -M^-1 D_q phi^T, eq. (12).", [arg_q], of_q, in_d,
           [(Arg("qdot", (nq,)), step)]),
        fn("control", "Control u = -Kp D_q phi^T - K_d qdot" + (" + g(q)" if gravity else "") + ", eq. (13)"
           + (", with gravity compensation." if gravity else "."), [arg_q, arg_qd], layers, checks,
           [(Arg("u", (nq,)), u)]),
    ]


IMAGE_DOCS = {
    "camera_map": "Camera map y = c(q), eqs. (5), (17).",
    "model_map": "Model coordinates z = g(c(q)).",
    "model_map_jacobian": "D(g o c)(q) = Dg Dc, shape (NZ, NQ).",
    "model_nf": "Model navigation function phi~(z), eq. (21) (ordered interval) or (37) (box-torus).",
    "model_nf_gradient": "Gradient Dphi~(z)^T of the model navigation function.",
    "nf": "Navigation function phi(q) = phi~(g(c(q))) on D",
    "nf_gradient": "D_q phi^T = Dc^T Dg^T Dphi~^T",
    "in_domain": "True iff q lies in the interior of the safe set D = c^-1(I_rho), eq. (19).",
}


def image_chart(geometry: Geometry, model: ModelSpace) -> Chart:
    """Examples 1 and 2: z = g(y) is symbolic in the image, and D_q phi^T = Dc^T Dg^T Dphi~^T."""
    y = sp.Matrix(model.y)
    Dc = geometry.camera_jacobian                            # Dc(q), in q and c's intermediates
    g = model.image_to_model                                 # g(y)
    Dg = g.jacobian(y)                                       # Dg(y), in y
    layers, checks, conditions = domain_of_q(geometry, model)  # D = c^-1(I_rho) in V and R, z = g(y) in Z
    in_image = checks_by_stage(model.image_space, "OUTSIDE_DOMAIN")
    nz = model.nz
    image_to_model = fn("image_to_model", "Change of coordinates z = g(y) from the image space I_rho to the model "
                        "space Z.", [Arg("y", (geometry.ny,), model.y)],
                        (model.image_bindings, tuple(zip(model.z, g)), model.model_bindings),
                        in_image + checks_by_stage(model.interior, "OUTSIDE_DOMAIN"), [(Arg("z", (nz,)), as_column(g))])
    return Chart(layers, tuple(checks), conditions, as_column(g), matmul(Dg, Dc),
                 lambda col: matmul(Dc.T, matmul(Dg.T, col)), image_to_model, IMAGE_DOCS)


def derive(spec: Spec, geometry: Geometry, model: ModelSpace, settling: dict | None = None) -> Derivation:
    """The contract's functions (Section 4) lowered (`lowered`), with the composites built on them."""
    lens = lens_record(spec, geometry.ny)
    defs, composites, plant = definitions(spec, geometry, model, lens)
    clear_layer_cache()          # the kernels share their layers' lowering (lowering.lowered_layers)
    try:
        kernels, families = lowered(defs)
    finally:
        clear_layer_cache()
    c_inverse = inverse_camera_map(spec, model)
    paper = MODEL_SPACES[kind_of(spec)].paper(spec, model, paper_entries(spec) if c_inverse is not None else {})
    if settling:            # the loop's predicted settling at q* (`dynamics.settling`, issue 35)
        paper = {**paper, "settling": settling}
    return Derivation(kernels=kernels, nq=geometry.nq, ny=geometry.ny, nz=model.nz, composites=composites,
                      chain=geometry.is_chain, plant=plant, families=families, model_space=model.kind,
                      inverse_camera_map=c_inverse, paper=paper, q_goal=tuple(float(v) for v in spec.goal_q),
                      z_goal=tuple(float(v) for v in model.z_goal), kp=float(spec.controller.Kp),
                      lens=lens)


def definitions(spec: Spec, geometry: Geometry, model: ModelSpace, lens: LensRecord | None = None):
    """(the kernels' `FunctionDef`s, the composites, the manifest's dynamics block or None): the
    contract's functions once for every model space, from its `Chart`; a model space whose g holds
    c^-1 adds its functions of the pose and of the image (`pose_chart`)."""

    chart = pose_chart.pose_chart(spec, geometry, model) if model.pose_chart is not None else image_chart(geometry, model)
    q = geometry.q
    nq, ny, nz = geometry.nq, geometry.ny, model.nz
    qd = symbols("qd", nq)
    arg_q = Arg("q", (nq,), q)
    arg_qd = Arg("qdot", (nq,), qd)
    arg_z = Arg("z", (nz,), model.z)
    docs = chart.docs

    limit_layers, nf_q, grad_q = nf_of_q(model, chart.pull)   # D_q phi^T = pull(Dphi~^T) (+ limits)
    grad_q = read_roots(grad_q, dict(model.roots))            # (its layers hold the chart's circles)
    camera = (geometry.q_bindings,)
    pose_derivatives, factored_dc = geometry.factored_camera_jacobian()     # dH/dq named, then Dc in it
    of_q = tuple(chart.layers) + limit_layers
    visible = checks_by_stage(geometry.visible, "NOT_VISIBLE")
    in_z = checks_by_stage(model.interior, "OUTSIDE_MODEL")
    in_d = chart.checks

    defs = [
        fn("camera_map", docs["camera_map"], [arg_q], camera, visible, [(Arg("y", (ny,)), as_column(geometry.y))]),
        fn("camera_jacobian", "Camera Jacobian Dc(q), shape (NY, NQ).", [arg_q], camera + (pose_derivatives,), visible,
           [(Arg("J", (ny, nq)), as_entries(factored_dc))]),
        *([chart.image_to_model] if chart.image_to_model is not None else []),
        fn("model_map", docs["model_map"], [arg_q], chart.layers, in_d, [(Arg("z", (nz,)), chart.model_map)]),
        fn("model_map_jacobian", docs["model_map_jacobian"], [arg_q],
           tuple(chart.layers) + chart.extras.get("jacobian_layers", ()), in_d,
           [(Arg("J", (nz, nq)), as_entries(chart.jacobian))]),
        fn("model_nf", docs["model_nf"], [arg_z], (model.model_bindings,), in_z, [(Arg("phi", (1,)), (model.nf,))]),
        fn("model_nf_gradient", docs["model_nf_gradient"], [arg_z], (model.model_bindings,), in_z,
           [(Arg("grad", (nz,)), as_column(model.nf_gradient))]),
        fn("nf", docs["nf"] + (LIMITS_DOC if model.limits else "."), [arg_q], of_q, in_d,
           [(Arg("phi", (1,)), (nf_q,))]),
        fn("nf_gradient", docs["nf_gradient"] + (" (+ the limit terms)." if model.limits else "."), [arg_q], of_q,
           in_d, [(Arg("grad", (nq,)), as_column(grad_q))]),
        fn("in_domain", docs["in_domain"], [arg_q], chart.layers, in_d, [], returns_bool=True),
    ]
    plant = build_plant(spec, geometry)
    compensated = spec.controller.gravity_compensation
    defs += controller_functions(spec, arg_q, arg_qd, of_q, in_d, grad_q, plant if compensated else None)
    composites: tuple[Composite, ...] = ()
    if plant is not None:
        extra, plant_composites = dynamics_functions(spec, plant, arg_q, arg_qd)
        defs += extra
        composites += plant_composites
        extra, safe = safe_control_functions(spec, geometry, model, chart, plant, arg_q, arg_qd)
        defs += extra
        composites += safe
    if lens is not None:              # before the functions of the image, which call it first
        composites += lens_composites(lens, ny)
    if model.pose_chart is not None:
        extra, pose_composites = pose_chart.pose_functions(spec, geometry, model, chart, of_q, limit_layers, nf_q,
                                                        plant if compensated else None, lens is not None)
        defs += extra
        composites += pose_composites
    return defs, composites, plant_manifest(spec, plant) if plant is not None else None


#: The name of the C function that computes the kernels of a derivation lowered together.
FAMILY = "kernels"


def lowered(defs) -> tuple[tuple[Kernel, ...], tuple[Family, ...]]:
    """The kernels of ``defs`` (in their order) and the families they are lowered in: every
    kernel with one output or a truth value lowered together (`family.lower_family`), so the C
    target prints what they share once; a kernel with more than one output on its own."""
    together = [d for d in defs if len(d.outputs) <= 1]
    if len(together) < 2:
        return tuple(lower(d) for d in defs), ()
    family, members = lower_family(FAMILY, together)
    by_name = {k.name: k for k in members}
    return tuple(by_name[d.name] if d.name in by_name else lower(d) for d in defs), (family,)
