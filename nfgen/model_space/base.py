"""What every model space provides to the derivation."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nfgen.geometry import Condition, Geometry
from nfgen.spec.model import Spec
from nfgen.symbolic import Bindings


@dataclass(frozen=True)
class ModelSpace:
    """Image space I_rho, model space Z, g: I_rho -> Z and the NF phi~: Z -> [0, 1].

    ``y`` and ``z`` are the symbols of image and model coordinates.  ``image_bindings`` are
    named intermediates in y (for example the gaps of Section 4.1.2) and ``image_space`` the
    conditions of the interior of I_rho, in y and those intermediates; ``model_bindings`` and
    ``interior`` are the same for Z in z.  ``image_to_model`` is g(y); ``nf`` is phi~ and
    ``nf_gradient`` the column Dphi~^T, both in z and the model intermediates (the gradient may
    come from another, equal form of phi~ that is smoother to differentiate).
    """

    kind: str
    y: tuple[sp.Symbol, ...]
    z: tuple[sp.Symbol, ...]
    image_bindings: Bindings
    image_space: tuple[Condition, ...]
    model_bindings: Bindings
    interior: tuple[Condition, ...]
    image_to_model: sp.Matrix
    nf: sp.Expr
    nf_gradient: sp.Matrix
    y_goal: tuple[float, ...]
    z_goal: tuple[float, ...]
    paper: dict

    @property
    def nz(self) -> int:
        return len(self.z)


def build_model_space(spec: Spec, geometry: Geometry) -> ModelSpace:
    from nfgen.model_space.box_torus import box_torus
    from nfgen.model_space.ordered_interval import ordered_interval

    return {"ordered_interval": ordered_interval, "box_torus": box_torus}[spec.model_space.kind](spec, geometry)
