"""c^-1 on detected corners (issue 34, item 5): on rendered frames of the tag spec, the generated
pose_from_image (Python and C) is as accurate as OpenCV's solvePnP variants against the truth
model's pose, and the comparison counts flips and refusals (times are benchmarks/'s business)."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cv2")

from conftest import generated_dir  # noqa: E402
from nfgen.bench.pose_peers import compare, errors, rendered_frames  # noqa: E402
from nfgen.harness import CModule, compile_shared, load_python, manifest_of  # noqa: E402

SPEC = Path(__file__).resolve().parents[1] / "specs" / "spatial_tag.yaml"


def test_nfgen_is_as_accurate_as_solvepnp_on_detected_corners(build_dir):
    out = generated_dir(SPEC)
    py = load_python(out / "spatial_tag.py", "spatial_tag_peers")
    c = CModule(compile_shared(out / "spatial_tag.c", build_dir), manifest_of(out))
    _, corners, R, T, truth = rendered_frames(SPEC, py, 40, np.random.default_rng(11))
    table = compare(py, corners, R, T, truth, 0.08, rounds=1, c_module=c, c_ns=1.0)
    ours, square = table["nfgen-python"], table["opencv-ippe-square-python"]
    for key in ("median", "p95", "max"):         # the C's poses are the scalar module's (to rounding)
        assert table["nfgen-c"]["rotation_deg"][key] == pytest.approx(ours["rotation_deg"][key], abs=1e-6)
    assert table["nfgen-c"]["flips"] == ours["flips"]
    assert ours["refused"] == 0 and ours["ambiguous"] > 30
    assert ours["rotation_deg"]["median"] <= 1.25 * square["rotation_deg"]["median"] + 0.05
    assert ours["translation_mm"]["median"] <= 1.25 * square["translation_mm"]["median"] + 0.5
    assert ours["flips"] <= square["flips"] + 2
    for name in ("opencv-ippe-python", "opencv-iterative-python", "opencv-sqpnp-python"):
        assert table[name]["frames"] == 40 and table[name]["rotation_deg"]["median"] < 5


def test_a_flip_is_the_mirrored_branch():
    """The planar ambiguity: the normal mirrored about the line of sight is a flip, the truth is not."""
    T = np.array([0.1, 0.0, 1.0])
    tilt = 0.3
    R = np.array([[np.cos(tilt), 0, np.sin(tilt)], [0, 1, 0], [-np.sin(tilt), 0, np.cos(tilt)]])
    assert errors(R, T, R, T) == (0.0, 0.0, False)
    v = T / np.linalg.norm(T)
    n = R[:, 2]
    m = 2 * (n @ v) * v - n
    axis = np.cross(n, m) / np.linalg.norm(np.cross(n, m))
    angle = np.arccos(np.clip(n @ m, -1, 1))
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    mirrored = (np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K) @ R
    rot, _, flipped = errors(mirrored, T, R, T)
    assert flipped and rot > 10
