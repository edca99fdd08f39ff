"""From a `Located` YAML tree to a `Spec`, refusing every mistake with file:line:column.

The schema is documented in docs/spec.md; each section of it is read by the module of its name
(`parameters`, `configuration`, `camera`, `features`, `model_space`, `controller` for `goal` and
`controller`, `dynamics`).  Sections are read independently, so the mistakes of several
sections are reported together.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace

from nfgen.errors import SpecError
from nfgen.spec.kinds import CONFIGURATION_KINDS, FEATURE_KINDS
from nfgen.spec.model import Chain, Spec
from nfgen.spec.reader import SPEC_NAME, Invalid, Reader
from nfgen.spec.setup import setup_of
from nfgen.spec.source import Located, load_file, load_text, plain
from nfgen.spec.validate.camera import check_mount, read_camera
from nfgen.spec.validate.configuration import read_configuration, refuse_aligned_axes
from nfgen.spec.validate.controller import read_controller, read_goal, refuse_uncompensated
from nfgen.spec.validate.dynamics import read_dynamics
from nfgen.spec.validate.features import read_features
from nfgen.spec.validate.model_space import read_model_space
from nfgen.spec.validate.parameters import read_parameters
from nfgen.spec.validate.urdf_configuration import expand_urdf, is_urdf

TOP_REQUIRED = ("name", "configuration", "model_space", "goal", "controller")


TOP_OPTIONAL = ("description", "parameters", "camera", "features", "dynamics")


#: Which camera, features and model space go with each configuration kind (the paper's examples).
COMBINATIONS = {k: (c.camera, list(c.features) or None, c.model_space) for k, c in CONFIGURATION_KINDS.items()}


def load_spec(path) -> Spec:
    tree, file = load_file(path)
    return validate(tree, file)


def load_spec_text(text: str, file: str = "<spec>") -> Spec:
    return validate(load_text(text, file), file)


def validate(tree: Located, file: str) -> Spec:
    r = Reader(file)
    written, sources = tree, ()
    try:
        if is_urdf(tree):              # the URDF's chain, written into the tree as the chain it is
            tree, source = expand_urdf(r, tree, file)
            sources = (source,)
        top = r.mapping(tree, "", TOP_REQUIRED, TOP_OPTIONAL)
    except Invalid:
        raise SpecError(r.diagnostics) from None

    name = r.section(lambda: r.identifier(top["name"], "name", pattern=SPEC_NAME, what="a lower-case C identifier"))
    description = r.section(lambda: r.string(top["description"], "description")) if "description" in top else ""
    parameters = r.section(lambda: read_parameters(r, top["parameters"])) if "parameters" in top else {}
    if parameters is None:
        # the kinematics would only report every use of the broken parameters again
        raise SpecError(r.diagnostics)
    configuration = r.section(lambda: read_configuration(r, top["configuration"], parameters))
    kind = configuration.kind if configuration else None
    camera = features = None
    if kind is not None:
        want_camera, want_features, want_model = COMBINATIONS[kind]
        want_kind = want_features[0] if want_features else None
        camera = r.section(lambda: _optional(r, top, "camera", want_camera, kind,
                                             lambda n: read_camera(r, n, want_camera, parameters)))
        features = r.section(lambda: _optional(r, top, "features", want_kind, kind,
                                               lambda n: read_features(r, n, want_features)))
        model_space = r.section(lambda: read_model_space(r, top["model_space"], want_model, kind, configuration, features,
                                                     camera))
        if configuration is not None and features is not None:
            if r.section(lambda: _same_dimension(r, top["configuration"], configuration, features) or True) \
                    and isinstance(configuration, Chain):
                r.section(lambda: refuse_aligned_axes(r, top["configuration"].value, configuration.joints,
                                                configuration.transforms, configuration.limits))
    else:
        model_space = None
    if camera is not None and features is not None and configuration is not None:
        r.section(lambda: check_mount(r, top, configuration, camera, features, sources))
    if getattr(camera, "lens", None) is not None and features is not None and features.kind != "coplanar_points":
        r.note(top["camera"].mark, "camera", f"lens distortion is supported for point features (coplanar points, "
               f"a tag), not for a {features.kind}: the image angle of a pointer would need the distortion's Jacobian",
               "use an undistorted (rectified) image, or point features")
    nq = configuration.dimension if configuration else None
    goal = r.section(lambda: read_goal(r, top["goal"], nq))
    controller = r.section(lambda: read_controller(r, top["controller"], nq))
    dynamics = None
    if "dynamics" in top and configuration is not None:
        dynamics = r.section(lambda: read_dynamics(r, top["dynamics"], configuration))
    if controller is not None and controller.gravity_compensation and configuration is not None \
            and not ("dynamics" in top and dynamics is None):      # a broken section has said its own
        r.section(lambda: refuse_uncompensated(r, top, dynamics))
    if controller is not None and controller.damping_ratio is not None and "dynamics" not in top:
        r.note(top["controller"].value["Kd"].mark, "controller.Kd",
               "`Kd: critical` tunes K_d to the plant's M(q*), and the spec gives no `dynamics:`",
               "add the plant's inertial parameters (`dynamics:`), or give K_d as numbers")
    if r.diagnostics:
        raise SpecError(r.diagnostics)

    # the spec as written, and the bytes of every file it reads: an edited URDF is another spec
    files = {s.file: s.sha256 for s in sources}
    calibration = getattr(camera, "calibration", None)
    if calibration is not None:
        files[calibration.file] = calibration.sha256
    payload = plain(written) if not files else {"spec": plain(written), "files": files}
    canonical = json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    spec = Spec(
        name=name, description=description or "", configuration=configuration, camera=camera,
        features=features, model_space=model_space, goal_q=goal, controller=controller, file=file,
        sha256=hashlib.sha256(canonical.encode()).hexdigest(), canonical=canonical,
        parameters=dict(parameters), dynamics=dynamics, marks=dict(r.marks), sources=sources,
    )
    return replace(spec, setup=setup_of(spec))


#: dim Z of each feature kind's model space: a pointer's (u, v, theta), a plate's [-1, 1]^5 x S^1.
MODEL_DIMENSION = {k: f.model_dimension for k, f in FEATURE_KINDS.items()}


def _same_dimension(r: Reader, node: Located, configuration, features) -> None:
    """g o c: D -> Z must be a diffeomorphism (Section 4), so dim Q = dim Z."""
    nz, nq = MODEL_DIMENSION[features.kind], configuration.dimension
    if nq == nz:
        return
    what = FEATURE_KINDS[features.kind].what
    key = "configuration.joints" if configuration.kind == "chain" else "configuration"
    mark = node.value["joints"].mark if configuration.kind == "chain" and "joints" in node.value else node.mark
    r.fail(mark, key,
           f"the configuration has {nq} coordinates but {what}: g o c must be a diffeomorphism from D onto the "
           f"model space (Section 4), so dim Q must equal dim Z = {nz}; with {'more' if nq > nz else 'fewer'} "
           "joints the NF has a " + ("continuum of minima and the flow stalls away from q*" if nq > nz else
                                     "Jacobian that cannot be inverted"),
           (f"fix {nq - nz} joint(s) (write the angle as a number in its transform and remove it from `joints`)"
            if nq > nz else f"give the chain {nz} joints") + f", or use features with {nq} image coordinates")


def _optional(r: Reader, top, key: str, want: str | None, kind: str, read):
    """A section that one configuration kind needs and another must not have."""
    if want is None:
        if key in top:
            r.fail(top[key].mark, key, f"a `{kind}` configuration measures q directly and takes no `{key}:` section",
                   f"remove `{key}:` or use a configuration with a camera (kind: chain or se2)")
        return None
    if key not in top:
        r.fail(top["configuration"].mark, key, f"missing required key (a `{kind}` configuration needs a {key})",
               f"add a `{key}:` section with `kind: {want}`")
    return read(top[key])
