"""The validated spec: typed, immutable, with the source position of every value.

Nothing after this stage reads YAML: geometry, model space and derivation take a `Spec`.
Errors found later (a goal outside D, say) still point at the spec through `Spec.diagnostic`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nfgen.errors import Diagnostic, SpecError
from nfgen.spec.source import Mark

Matrix = tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class SE2:
    """Planar rigid body in local coordinates q = (T_x, T_y, theta), Section 4.1."""

    coordinates: tuple[str, ...]
    kind: str = "se2"

    @property
    def dimension(self) -> int:
        return 3


@dataclass(frozen=True)
class Value:
    """A kinematic quantity sign * joint + constant (spec parameters already resolved)."""

    constant: float
    joint: str | None = None
    sign: float = 1.0


@dataclass(frozen=True)
class Elementary:
    """One elementary transform: rot_x/rot_y/rot_z (radians) or trans_x/trans_y/trans_z."""

    kind: str
    value: Value


@dataclass(frozen=True)
class Chain:
    """Serial chain ^wH_b(q) = product of elementary transforms (DH rows are expanded), Section 4.2.1.

    ``limits`` bound the base joints (the set R of Section 4.2.2, which keeps c one-to-one);
    joints without limits (the wrist) are circular.
    """

    joints: tuple[str, ...]
    transforms: tuple[Elementary, ...]
    limits: tuple[tuple[float, float] | None, ...]
    kind: str = "chain"
    #: for each elementary transform, the index one past the last of the spec entry it came from
    #: (a DH row is one entry of four): a link's frame is at the end of its joint's entry
    entry_ends: tuple[int, ...] = ()

    @property
    def coordinates(self) -> tuple[str, ...]:
        return self.joints

    @property
    def dimension(self) -> int:
        return len(self.joints)


@dataclass(frozen=True)
class SE3:
    """Free rigid body, q = (T_x, T_y, T_z, phi, psi, theta) and H = h1(T) h2(phi, psi, theta) (31)."""

    coordinates: tuple[str, ...]
    kind: str = "se3"

    @property
    def dimension(self) -> int:
        return 6


@dataclass(frozen=True)
class JointSpace:
    """Joints measured directly (y = q): bounded joints make the box, circular ones the torus."""

    coordinates: tuple[str, ...]
    bounds: tuple[tuple[float, float] | None, ...]
    kind: str = "joint_space"

    @property
    def dimension(self) -> int:
        return len(self.coordinates)


@dataclass(frozen=True)
class Lens:
    """A calibrated camera's lens distortion (issue 34, `nfgen.lens`): OpenCV's ``model``
    (plumb_bob, rational_polynomial, equidistant) with its ``coefficients`` in OpenCV's order, the
    raw pixel rectangle ``sensor_box`` (u0, v0, u1, v1) whose preimage the ideal image box is, and
    the ``bound`` (r^2 of a normalised ideal point, or theta for equidistant) up to which the model
    was checked one-to-one."""

    model: str
    coefficients: tuple[float, ...]
    sensor_box: tuple[float, float, float, float]
    bound: float


@dataclass(frozen=True)
class Pinhole:
    """Perspective camera (6)-(10): intrinsics A (8), extrinsics ^cH_w (4x4), FOV angles, image box.

    ``alpha`` = (alpha_11, alpha_12, alpha_21, alpha_22) and the image corners ``y_min``,
    ``y_max`` describe the same field of view (one is derived from the other).
    """

    A: Matrix
    extrinsics: Matrix
    alpha: tuple[float, float, float, float]
    y_min: tuple[float, float]
    y_max: tuple[float, float]
    kind: str = "pinhole"
    mount: Matrix | None = None     # the camera's pose in its mount's frame, where the spec gave it (`camera.pose`)
    mounted_on: str | None = None   # the chain's tip link (eye-in-hand), or None: fixed in the world
    #: the sensor's size (width, height) [px] where the spec or its calibration file gives it
    sensor: tuple[int, int] | None = None
    #: the lens distortion, None for an ideal pinhole; ``y_min``/``y_max`` are then the ideal image box
    lens: Lens | None = None
    #: the calibration file it was read from (`spec.calibration.Calibration`), or None
    calibration: object | None = None


@dataclass(frozen=True)
class Pointer:
    """A pointer feature (^b r, ^b v) in T_1 E^3 with the body normal ^b n of (23), Section 4.2.1."""

    position: tuple[float, float, float]
    direction: tuple[float, float, float]
    normal: tuple[float, float, float]
    kind: str = "pointer"


@dataclass(frozen=True)
class Tag:
    """A square fiducial marker (issue 34): its ``dictionary`` (`nfgen.spec.validate.tags.DICTIONARIES`),
    ``id`` and ``size`` (the side of its black square) [m]."""

    dictionary: str
    id: int
    size: float


@dataclass(frozen=True)
class CoplanarPoints:
    """N >= 4 points (x_i, y_i) on a face of the body, no three collinear (Section 4.3)."""

    points: tuple[tuple[float, float], ...]
    kind: str = "coplanar_points"
    #: features fixed in the world (eye-in-hand): the target frame's pose in the world as
    #: (xyz, rpy), the points on its face z = 0; None: the points are on the chain's tip
    world_pose: tuple | None = None
    #: the marker whose corners the points are (`features: {kind: tag}`), or None
    tag: Tag | None = None


@dataclass(frozen=True)
class Workspace:
    """The bounded workspace W_{delta,rho} (29) and the facing bound theta_max of (32)."""

    delta_min: float
    delta_max: float
    theta_max: float


@dataclass(frozen=True)
class BoxTorus:
    """Model space [-1, 1]^n x T^m (35) with the NF (36)-(37): K (n x n SPD) and kappa_i > 0.

    ``limit_gain`` weighs the joint-limit terms that a chain with limits adds to (36), so that
    phi rises to 1 on the faces of D that the limits make, and ``limit_band`` is the share of
    each half-range next to a limit where they act (see `model_space.joint_limits`)."""

    collars: tuple[float, ...]
    K: Matrix
    kappa: tuple[float, ...]
    workspace: Workspace | None = None
    limit_gain: float = 1.0
    limit_band: float = 0.25
    kind: str = "box_torus"


@dataclass(frozen=True)
class Pinhole1D:
    """Planar pinhole camera of unit focal length (16) with FOV angles alpha_1 < alpha_2."""

    alpha_min: float
    alpha_max: float
    kind: str = "pinhole_1d"


@dataclass(frozen=True)
class CollinearPoints:
    """Feature points ^b p_i = (l_i, 0) on the body's x-axis, l_1 < l_2 < ... (Section 4.1)."""

    l: tuple[float, ...]
    kind: str = "collinear_points"


@dataclass(frozen=True)
class OrderedInterval:
    """Model space (20) with collars rho_0..rho_n and the NF (21) with exponent k."""

    collars: tuple[float, ...]
    k: float
    kind: str = "ordered_interval"


@dataclass(frozen=True)
class RigidBody:
    """The inertial parameters of one rigid body: a chain's link, or the free body of se2/se3.

    ``mass`` [kg]; ``com`` the centre of mass in the body's frame [m]; ``inertia`` the inertia
    tensor about the centre of mass in that frame's axes, (Ixx, Iyy, Izz, Ixy, Iyz, Ixz) [kg m^2]
    (a planar body has only Izz).  A chain's link also carries its joint's motor: rotor inertia
    ``motor_inertia`` J_m and ``gear_ratio`` G, reflected to the joint as G^2 J_m on the diagonal
    of M, and ``viscous`` friction B at the motor, G^2 B at the joint (Corke's convention).
    ``consistent`` False accepts an identified tensor that breaks the triangle inequality."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    motor_inertia: float = 0.0
    gear_ratio: float = 1.0
    viscous: float = 0.0
    consistent: bool = True

    @property
    def reflected_inertia(self) -> float:
        return self.gear_ratio ** 2 * self.motor_inertia

    @property
    def reflected_viscous(self) -> float:
        return self.gear_ratio ** 2 * self.viscous


@dataclass(frozen=True)
class Dynamics:
    """The plant M(q) qddot + C(q, qdot) qdot + g(q) = u of (11): one `RigidBody` per joint of a
    chain (in the order of `joints`) or one for a free body, ``gravity`` the acceleration of
    gravity as a vector (world frame of a chain, the camera frame of a free body; None for a
    gravity-free plant), or a constant ``mass_matrix`` for joints measured directly."""

    bodies: tuple[RigidBody, ...] = ()
    gravity: tuple[float, float, float] | None = None
    mass_matrix: Matrix | None = None

    @property
    def has_gravity(self) -> bool:
        return self.gravity is not None and any(v != 0.0 for v in self.gravity)


@dataclass(frozen=True)
class Controller:
    """Gains of (12) and (13): damping K_d, the metric M of the gradient step, and the step size
    alpha of the position command q_{k+1} = q_k + alpha u_k (Section 5.3); None lets nfgen choose
    it from the curvature of phi at the goal.  ``Kp`` scales the potential in the plant's energy
    units, u = -Kp D_q phi^T - K_d qdot (+ g(q) with ``gravity_compensation``), so that the
    energy of (14) is eta = Kp phi + 1/2 qdot^T M qdot and the safe set (15) E = {eta < Kp}."""

    Kd: Matrix
    metric: Matrix
    step: float | None = None
    Kp: float = 1.0
    gravity_compensation: bool = False
    #: `Kd: critical`: K_d is computed at the goal for this damping ratio (`dynamics.critical_damping`)
    #: when the problem is built; until then ``Kd`` is the identity (None: K_d as the spec gives it)
    damping_ratio: float | None = None
    #: seconds the loop is allowed to settle in (`controller.horizon`): a longer predicted 5 % settling
    #: time draws a warning (`pipeline.settling_warnings`); None: the default threshold
    horizon: float | None = None


@dataclass(frozen=True)
class SpecHeader:
    """What a generated file says of its spec: the name, the file it was read from, its
    description, the sha256 of its canonical form and the names of q's coordinates (the only
    part of a spec the render stage reads; everything else comes through the derivation)."""

    name: str
    file: str
    description: str
    sha256: str
    coordinates: tuple[str, ...]
    sources: tuple = ()            # files the spec read (a URDF): `RobotSource`s
    setup: dict | None = None      # what nfgen understood of the rig (`nfgen.spec.setup`)


@dataclass(frozen=True)
class Spec:
    name: str
    description: str
    configuration: SE2 | SE3 | Chain | JointSpace
    camera: Pinhole1D | Pinhole | None
    features: CollinearPoints | Pointer | CoplanarPoints | None
    model_space: OrderedInterval | BoxTorus
    goal_q: tuple[float, ...]
    controller: Controller
    file: str
    sha256: str
    canonical: str = field(repr=False)
    parameters: dict[str, float] = field(default_factory=dict)
    dynamics: Dynamics | None = None
    marks: dict[str, Mark] = field(repr=False, compare=False, default_factory=dict)
    sources: tuple = ()            # files the spec read (a URDF): `RobotSource`s
    setup: dict | None = field(default=None, repr=False, compare=False)

    @property
    def header(self) -> SpecHeader:
        return SpecHeader(self.name, self.file, self.description, self.sha256, tuple(self.configuration.coordinates),
                          self.sources, self.setup)

    def diagnostic(self, path: str, message: str, fix: str) -> Diagnostic:
        """A diagnostic at the position of ``path`` (or its nearest written parent)."""
        probe = path
        while probe and probe not in self.marks:
            probe = probe.rsplit(".", 1)[0] if "." in probe else (probe.rsplit("[", 1)[0] if "[" in probe else "")
        mark = self.marks.get(probe, Mark(1, 1))
        return Diagnostic(self.file, mark.line, mark.column, path, message, fix)

    def refuse(self, path: str, message: str, fix: str):
        raise SpecError([self.diagnostic(path, message, fix)])
