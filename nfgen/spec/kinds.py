"""The kinds a spec may name, as one registry the loader, the geometry and the docs agree on.

A configuration kind names its camera, the feature kinds it carries and its model space; a
feature kind names the dimension of its model space and, for the box-torus model space, how
many of its image coordinates are bounded by the image edges (each gets a collar) and how many
lie on a circle.  The geometry has one builder per kind (`nfgen.geometry.poses.POSES`,
`nfgen.geometry.images.IMAGES`); tests/test_kinds.py checks that every kind here has one.
Adding a feature kind: its entry here, its spec dataclass and reader (`model.py`,
`validate/`), its image builder, and docs/spec.md (docs/extending.md walks through it).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ConfigurationKind:
    camera: str | None
    features: tuple[str, ...]
    model_space: str


@dataclass(frozen=True)
class FeatureKind:
    """``model_dimension``: dim Z (= dim Q, g o c is a diffeomorphism); ``what``: why, for an
    error message; ``box``/``angles``: image coordinates with collars / on a circle (None where
    the model space is not built from the image box)."""

    model_dimension: int
    what: str
    box: int | None = None
    angles: int | None = None


CONFIGURATION_KINDS = {
    "se2": ConfigurationKind("pinhole_1d", ("collinear_points",), "ordered_interval"),
    "se3": ConfigurationKind("pinhole", ("coplanar_points",), "box_torus"),
    "chain": ConfigurationKind("pinhole", ("pointer", "coplanar_points"), "box_torus"),
    "joint_space": ConfigurationKind(None, (), "box_torus"),
}

FEATURE_KINDS = {
    "collinear_points": FeatureKind(3, "the image of three collinear points has 3 coordinates"),
    "pointer": FeatureKind(3, "a pointer's image (u, v, theta) has 3 coordinates", box=2, angles=1),
    "coplanar_points": FeatureKind(6, "a rigid plate's pose (the model space [-1, 1]^5 x S^1) has 6 coordinates"),
}
