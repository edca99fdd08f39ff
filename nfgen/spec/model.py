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
class Controller:
    """Gains of (12) and (13): damping K_d and the metric M of the gradient step."""

    Kd: Matrix
    metric: Matrix


@dataclass(frozen=True)
class Spec:
    name: str
    description: str
    configuration: SE2
    camera: Pinhole1D
    features: CollinearPoints
    model_space: OrderedInterval
    goal_q: tuple[float, ...]
    controller: Controller
    file: str
    sha256: str
    canonical: str = field(repr=False)
    marks: dict[str, Mark] = field(repr=False, compare=False, default_factory=dict)

    def diagnostic(self, path: str, message: str, fix: str) -> Diagnostic:
        """A diagnostic at the position of ``path`` (or its nearest written parent)."""
        probe = path
        while probe and probe not in self.marks:
            probe = probe.rsplit(".", 1)[0] if "." in probe else (probe.rsplit("[", 1)[0] if "[" in probe else "")
        mark = self.marks.get(probe, Mark(1, 1))
        return Diagnostic(self.file, mark.line, mark.column, path, message, fix)

    def refuse(self, path: str, message: str, fix: str):
        raise SpecError([self.diagnostic(path, message, fix)])
