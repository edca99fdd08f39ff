"""Stage 3 of the pipeline: the model space Z, the change of coordinates g: I -> Z and the
navigation function phi~ on Z (Section 4, Appendix A).

Each model space is one module and one entry of `MODEL_SPACES`, keyed by the kind `kind_of`
reads from the spec: the ordered interval of Example 1 (20)-(21), the box torus of Example 2
(35)-(37) on an image box, and the box torus through the pose chart f of Example 3 (29)-(33),
where g holds the inverse camera map (a `box_torus` with a `workspace`).
"""

from dataclasses import dataclass
from typing import Callable

from nfgen.model_space import box_torus, ordered_interval, pose_chart
from nfgen.model_space.base import ModelSpace, PoseChartMaps


@dataclass(frozen=True)
class ModelSpaceKind:
    """``build(spec, geometry)`` -> its `ModelSpace`; ``paper(spec, model, controller)`` -> the
    manifest's `paper` block, with the controller's own entries ``controller`` in their place."""

    build: Callable
    paper: Callable


#: kind -> the model space's builder and manifest entries.
MODEL_SPACES = {
    "ordered_interval": ModelSpaceKind(ordered_interval.ordered_interval, ordered_interval.paper_entries),
    "box_torus": ModelSpaceKind(box_torus.box_torus, box_torus.paper_entries),
    "pose_chart": ModelSpaceKind(pose_chart.pose_chart_space, pose_chart.paper_entries),
}


def kind_of(spec) -> str:
    """The model space a spec asks for: its `model_space.kind`, or `pose_chart` for a box torus
    with a workspace (the features' pose is its chart: Section 4.3)."""
    ms = spec.model_space
    return "pose_chart" if ms.kind == "box_torus" and ms.workspace is not None else ms.kind


def build_model_space(spec, geometry) -> ModelSpace:
    return MODEL_SPACES[kind_of(spec)].build(spec, geometry)


__all__ = ["MODEL_SPACES", "ModelSpace", "ModelSpaceKind", "PoseChartMaps", "build_model_space", "kind_of"]
