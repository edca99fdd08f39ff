"""The alternative forms a spec may use give the same geometry."""

import math

import numpy as np
import pytest
import sympy as sp

from nfgen.geometry.kinematics import chain_transform
from nfgen.spec import load_spec_text
from support import ROOT, without_dynamics

BUEHLER = (ROOT / "specs" / "buehler.yaml").read_text()


def test_paper_intrinsics_give_eq_8():
    text = BUEHLER.replace("intrinsics: {fx: 1400.0, fy: 1400.0, cx: 264.0, cy: 256.0, skew: 0.0}",
                           "intrinsics: {lambda: 0.01, alpha_x: 140000.0, alpha_y: 140000.0, s_x: 264.0, s_y: 256.0}")
    spec = load_spec_text(text)
    np.testing.assert_allclose(spec.camera.A, [[-1400.0, 0, 264.0], [0, -1400.0, 256.0], [0, 0, 1]])
    # the negative focal length of (8) mirrors the image: the FOV angles keep their order
    assert spec.camera.alpha[0] < spec.camera.alpha[1] and spec.camera.alpha[2] < spec.camera.alpha[3]


def test_paper_intrinsics_with_skew_are_refused_with_a_fov():
    text = BUEHLER.replace("intrinsics: {fx: 1400.0, fy: 1400.0, cx: 264.0, cy: 256.0, skew: 0.0}",
                           "intrinsics: {lambda: 1.0, alpha_x: 1400.0, alpha_y: 1400.0, s_x: 264.0, s_y: 256.0, theta: 1.4}")
    with pytest.raises(Exception, match="only agree without skew"):
        load_spec_text(text)


def test_fov_angles_and_image_corners_describe_the_same_view():
    spec = load_spec_text(BUEHLER)
    alpha = spec.camera.alpha
    text = BUEHLER.replace("fov: {y_min: [0.0, 0.0], y_max: [528.0, 512.0]}", f"fov: {{alpha: {list(alpha)}}}")
    again = load_spec_text(text)
    np.testing.assert_allclose(again.camera.y_min, [0, 0], atol=1e-9)
    np.testing.assert_allclose(again.camera.y_max, [528, 512], rtol=1e-12)
    assert alpha[1] == pytest.approx(math.atan(264 / 1400), rel=1e-14)


def test_dh_row_is_rz_tz_tx_rx():
    text = without_dynamics(BUEHLER).replace("""    - rot_z: q1
    - trans_x: delta
    - rot_x: q2""", """    - dh: {theta: q1, d: 0.0, a: delta, alpha: q2}""")
    spec = load_spec_text(text)
    q = sp.symbols("a b c", real=True)
    H = chain_transform(spec.configuration.transforms, dict(zip(spec.configuration.joints, q)))
    ref = chain_transform(load_spec_text(BUEHLER).configuration.transforms, dict(zip(("q1", "q2", "q3"), q)))
    f = sp.lambdify(q, H - ref)
    for x in np.random.default_rng(0).uniform(-3, 3, (20, 3)):
        np.testing.assert_allclose(np.array(f(*x), dtype=float), 0, atol=1e-15)


def test_values_with_signs_and_offsets():
    text = BUEHLER.replace("    - rot_x: q2\n", "    - rot_x: -q2 + 0.25\n    - trans_y: -delta\n")
    spec = load_spec_text(text)
    kinds = [(t.kind, t.value.joint, t.value.sign, t.value.constant) for t in spec.configuration.transforms]
    assert ("rot_x", "q2", -1.0, 0.25) in kinds and ("trans_y", None, 1.0, -0.02) in kinds


def test_extrinsics_as_transforms_equal_look_at():
    """The look_at camera written as elementary transforms gives the same matrix."""
    spec = load_spec_text(BUEHLER)
    H = np.array(spec.camera.extrinsics)
    R, T = H[:3, :3], H[:3, 3]
    # ZYX Euler angles of R, then translation first: H = Tr(T) Rz Ry Rx
    b = math.asin(-R[2, 0])
    a = math.atan2(R[1, 0], R[0, 0])
    c = math.atan2(R[2, 1], R[2, 2])
    lines = "\n".join(f"    - {k}: {float(v)!r}" for k, v in
                      [("trans_x", T[0]), ("trans_y", T[1]), ("trans_z", T[2]), ("rot_z", a), ("rot_y", b), ("rot_x", c)])
    start = BUEHLER.index("  extrinsics:")
    end = BUEHLER.index("features:")
    again = load_spec_text(BUEHLER[:start] + "  extrinsics:\n" + lines + "\n" + BUEHLER[end:])
    np.testing.assert_allclose(np.array(again.camera.extrinsics), H, atol=1e-14)
