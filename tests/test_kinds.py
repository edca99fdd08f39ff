"""The kind registries agree: every configuration and feature kind the loader accepts has a pose
or image builder in the geometry, and the loader's tables are read from the registry."""

from nfgen.geometry.images import IMAGES
from nfgen.geometry.poses import POSES
from nfgen.spec import validate
from nfgen.spec.kinds import CONFIGURATION_KINDS, FEATURE_KINDS


def test_every_kind_has_its_builder():
    assert set(CONFIGURATION_KINDS) == set(POSES)
    assert set(FEATURE_KINDS) | {"joints"} == set(IMAGES)
    for kind in CONFIGURATION_KINDS.values():
        assert set(kind.features) <= set(FEATURE_KINDS)


def test_the_loader_reads_the_registry():
    assert validate.COMBINATIONS["chain"][1] == ["pointer", "coplanar_points"]
    assert validate.MODEL_DIMENSION == {k: f.model_dimension for k, f in FEATURE_KINDS.items()}
