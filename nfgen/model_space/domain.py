"""The safe set D as the model space reads it: the layers of intermediates from q and the
ordered groups of conditions (each ``expr > 0``) with the error a point failing them gets.

Examples 1 and 2: D = c^-1(I_rho) within V and the joint limits, read through y = c(q), then the
interior of Z as the NF computes it from z = g(y) (where g rounds a point of I_rho onto the face
z_i = +-1, D's test agrees with the NF to the last bit instead of letting it divide by sqrt(0)).
Example 3: D = F' ∩ W'' = (f o h)^-1 of the interior of Z (Section 4.3.3).
"""

from __future__ import annotations

from nfgen.geometry import Condition, Geometry
from nfgen.model_space.base import ModelSpace


def safe_set(geometry: Geometry, model: ModelSpace) -> tuple[tuple, tuple[tuple[tuple[Condition, ...], str], ...]]:
    """(layers of intermediates from q, ((conditions, error), ...) in the order they are tested)."""
    if model.pose_chart is not None:
        layers = model.pose_chart.from_q + (model.of_q_bindings,)
        groups = ((model.pose_chart.q_front, "OUTSIDE_DOMAIN"), (model.interior, "OUTSIDE_DOMAIN"))
        return layers, groups
    layers = (geometry.q_bindings, model.image_bindings, tuple(zip(model.z, model.image_to_model)),
              model.of_q_bindings)
    groups = ((geometry.limits, "OUTSIDE_DOMAIN"), (geometry.visible, "NOT_VISIBLE"),
              (model.image_space, "OUTSIDE_DOMAIN"), (model.interior, "OUTSIDE_DOMAIN"))
    return layers, groups
