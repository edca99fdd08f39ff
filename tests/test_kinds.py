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


def test_a_composite_that_calls_an_unknown_kernel_fails_at_generation():
    """Renaming a kernel a composite calls fails when the derivation is built, not at C compile time."""
    import pytest

    from nfgen.derivation.composites import Composite
    from nfgen.derivation.functions import Derivation
    from nfgen.derivation.ir import Arg

    y = Arg("y", (8,))
    with pytest.raises(ValueError, match="pose_to_modell"):
        Derivation(kernels=(), nq=6, ny=8, nz=6, composites=(
            Composite("image_to_model", "", (y,), (Arg("z", (6,)),), kernels=("pose_to_modell",)),))
    with pytest.raises(KeyError, match="no runtime routine"):
        Derivation(kernels=(), nq=6, ny=8, nz=6, composites=(
            Composite("pose_from_image", "", (y,), (Arg("H", (4, 4)),), runtime=("pose_from_pointz",)),))


def test_a_composite_template_sees_only_what_its_entry_declares():
    """A composite body that calls a kernel its entry does not declare fails to render."""
    import jinja2
    import pytest

    from nfgen.render.emit import environment

    template = environment().from_string("{{ calls.pose_to_model }}(H, z); {{ calls.control_from_pose }}(H)")
    with pytest.raises(jinja2.UndefinedError, match="control_from_pose"):
        template.render(calls={"pose_to_model": "spatial_pose_to_model"})
