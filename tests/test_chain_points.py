"""Coplanar points carried by a chain (Section 5.3): the generated camera map must project the
spec's own points through the spec's own chain, wherever they sit on the last link.

The reference is computed in tests/support.py from the YAML alone (its own DH products, look_at
and intrinsics), not from nfgen's geometry.
"""

import numpy as np
import pytest
import yaml

from conftest import generated_pair
from support import ROOT, project_points, sample_domain


@pytest.fixture(scope="module", params=["puma560", "puma_offcentre"])
def chain_points(request, tmp_path_factory, build_dir):
    """(spec dict, python module, C module) of the committed PUMA and of the off-centre plate."""
    path = ROOT / ("specs" if request.param == "puma560" else "tests/specs") / f"{request.param}.yaml"
    py, c, _ = generated_pair(path, None, build_dir)
    return yaml.safe_load(path.read_text()), py, c


def test_camera_map_projects_the_specs_points(chain_points, rng):
    spec, py, c = chain_points
    points = np.vstack([np.array(spec["goal"]["q"]), sample_domain(py, 40, rng, 0.15)])
    for q in points:
        truth = project_points(spec, q)
        assert np.max(np.abs(py.camera_map(q) - truth)) < 1e-9
        rc, y = c.call("camera_map", q)
        assert rc == 0 and np.max(np.abs(y - truth)) < 1e-9


def test_position_step_from_the_true_goal_image_stays_at_the_goal(chain_points):
    """The image a real camera sees at q* must command no motion: q_next = q*."""
    spec, py, c = chain_points
    q_goal = np.array(spec["goal"]["q"])
    y_goal = project_points(spec, q_goal)
    assert np.max(np.abs(py.position_step(y_goal, q_goal) - q_goal)) < 1e-10
    rc, q_next = c.call("position_step", y_goal, q_goal)
    assert rc == 0 and np.max(np.abs(q_next - q_goal)) < 1e-10


def test_image_based_control_is_defined_wherever_q_is_in_domain(chain_points, rng):
    """In D, the control from the true image exists (the issue's start had in_domain true and
    control_from_image refusing) and equals the control computed from q."""
    spec, py, _ = chain_points
    for q in sample_domain(py, 40, rng, 0.3):
        qdot = rng.normal(size=q.size)
        u_image = py.control_from_image(project_points(spec, q), q, qdot)
        assert np.all(np.isfinite(u_image))
        np.testing.assert_allclose(u_image, py.control(q, qdot), rtol=1e-7, atol=1e-9)
