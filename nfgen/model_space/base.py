"""What every model space provides to the derivation."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.geometry import Condition, Geometry
from nfgen.spec.model import Spec


@dataclass(frozen=True)
class ModelSpace:
    """Image space I_rho, model space Z, g: I_rho -> Z and the NF phi~: Z -> [0, 1].

    ``y`` and ``z`` are the input symbols of image and model functions; ``image_space`` holds the
    conditions of the interior of I_rho (in y), ``interior`` those of the interior of Z (in z).
    ``image_to_model`` is g(y) and ``nf`` is phi~(z); ``z_goal`` = g(y*).
    """

    kind: str
    y: tuple[sp.Symbol, ...]
    z: tuple[sp.Symbol, ...]
    image_space: tuple[Condition, ...]
    interior: tuple[Condition, ...]
    image_to_model: sp.Matrix
    nf: sp.Expr
    y_goal: tuple[float, ...]
    z_goal: tuple[float, ...]
    paper: dict

    @property
    def nz(self) -> int:
        return len(self.z)


def build_model_space(spec: Spec, geometry: Geometry) -> ModelSpace:
    from nfgen.model_space.ordered_interval import ordered_interval

    return ordered_interval(spec, geometry)
