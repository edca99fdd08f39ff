"""The python-batch target: every function on stacked rows equals the scalar module row by row
(NaN rows exactly where the scalar function returns NaN), on points of D and outside it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nfgen.cli import main
from nfgen.harness import agree, near_and_far, through_inverse_camera_map
from support import ROOT, load_python, manifest_of, valid_input

SPECS = ["planar", "buehler", "spatial", "puma560"]


class _BatchModules(dict):
    """name -> the python-batch module of a committed spec, generated on first use (so the test
    workers each generate only the specs they test)."""

    def __init__(self, out):
        super().__init__()
        self.out = out

    def __missing__(self, name):
        out = self.out / name
        assert main(["generate", str(ROOT / "specs" / f"{name}.yaml"), "--out", str(out),
                     "--target", "python-batch"]) == 0
        self[name] = load_python(out / f"{name}_batch.py", f"{name}_batch")
        return self[name]


@pytest.fixture(scope="module")
def batch_modules(tmp_path_factory):
    return _BatchModules(tmp_path_factory.mktemp("batch"))


#: Functions through the iterative c^-1 (`harness.through_inverse_camera_map`) agree to 1e-8 of the
#: result: Levenberg-Marquardt stops where the reprojection error no longer falls, and from a
#: closed-form start one rounding apart (a stacked product) it may stop ~1e-10 of the pose away;
#: every other function agrees to 1e-12 entry by entry.
INVERSE_TOL = 1e-8


@pytest.mark.parametrize("name", SPECS)
def test_batch_equals_scalar_row_by_row(batch_modules, name, rng):
    py = load_python(ROOT / "generated" / name / f"{name}.py", f"{name}_scalar_for_batch")
    batch = batch_modules[name]
    manifest = manifest_of(ROOT / "generated" / name)
    qs = near_and_far(py, 120, rng)
    for f in manifest["functions"]:
        names = [a for a, _ in f["inputs"]]
        rows = []
        for q in qs:
            args = [valid_input(py, a, q, rng) for a in names]
            if "y" in names:
                args[names.index("y")] = np.asarray(args[names.index("y")]) + rng.normal(size=py.NY) * 0.3
            rows.append(args)
        stacked = [np.array([r[i] for r in rows]) for i in range(len(names))]
        out = getattr(batch, f["name"])(*stacked)
        assert len(out) == len(qs)
        defined = 0
        for i, args in enumerate(rows):
            scalar = getattr(py, f["name"])(*args)
            if isinstance(scalar, (bool, np.bool_)):
                assert bool(out[i]) == scalar, (f["name"], i)
                defined += scalar
                continue
            inverse = through_inverse_camera_map(f)
            assert agree(scalar, out[i], INVERSE_TOL if inverse else 1e-12, whole=inverse), (f["name"], i, scalar, out[i])
            defined += bool(np.all(np.isfinite(scalar)))
        # the points exercise both sides of D's boundary; the plant (M, g, C) is defined beyond D
        if f["name"] == "safe_control":                  # a command everywhere (issue 35)
            assert defined == len(qs), (f["name"], defined)
        elif f["name"] in ("model_to_pose", "mass_matrix", "gravity_torque", "coriolis"):
            assert defined > 0, (f["name"], defined)
        else:
            assert 0 < defined < len(qs), (f["name"], defined)


def test_batch_mask_and_shapes(batch_modules, rng):
    batch = batch_modules["buehler"]
    py = load_python(ROOT / "generated" / "buehler" / "buehler.py", "buehler_scalar_for_mask")
    qs = near_and_far(py, 50, rng)
    grad, ok = batch.nf_gradient(qs, mask=True)
    assert grad.shape == (50, 3) and ok.dtype == bool
    np.testing.assert_array_equal(ok, batch.in_domain(qs))
    assert np.all(np.isnan(grad[~ok])) and np.all(np.isfinite(grad[ok]))
    assert batch.camera_jacobian(qs).shape == (50, py.NY, 3)
    assert batch.nf(qs).shape == (50,)
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        batch.nf(qs[0])
    with pytest.raises(ValueError, match="rows"):
        batch.control(qs, qs[:10])
    with pytest.raises(TypeError):
        batch.nf(qs > 0)
    with pytest.raises(TypeError):
        batch.nf(qs.astype(complex))


@pytest.mark.parametrize("name", ["spatial", "puma560"])
def test_a_batch_of_only_degenerate_images_gives_nan_rows(batch_modules, name):
    """Every row refused (coincident points, a line, NaN): NaN rows and a false mask, no exception
    from the empty set of rows left for the refinement."""
    batch = batch_modules[name]
    line = np.tile(np.linspace(0.0, 300.0, batch.NY // 2).repeat(2), (2, 1))
    y = np.vstack([np.full((2, batch.NY), 100.0), line, np.full((1, batch.NY), np.nan)])
    H, ok = batch.pose_from_image(y, mask=True)
    assert H.shape == (5, 4, 4) and not ok.any() and np.all(np.isnan(H))
    q = np.tile(batch.Q_GOAL, (5, 1))
    status, q_next = batch.position_command(y, q)
    assert np.all(status == batch.ERR_DEGENERATE_IMAGE) and np.all(np.isnan(q_next))
    assert np.all(np.isnan(batch.image_to_model(y))) and np.all(np.isnan(batch.control_from_image(y, q, q)))


@pytest.mark.parametrize("name", SPECS)
def test_every_batch_function_takes_zero_rows_and_mask(batch_modules, name):
    """Zero rows give an empty result of the right shape, and ``mask=True`` a boolean mask beside
    it, for every function of the manifest and the position command alike (issue 32)."""
    import inspect

    batch = batch_modules[name]
    manifest = json.loads((ROOT / "generated" / name / f"{name}.json").read_text())
    names = [f["name"] for f in manifest["functions"]] + (["position_command"] if hasattr(batch, "position_command") else [])
    shapes = {f["name"]: f for f in manifest["functions"]}
    for fname in names:
        fn = getattr(batch, fname)
        assert "mask" in inspect.signature(fn).parameters, fname
        f = shapes.get(fname) or shapes["position_step"]
        args = [np.zeros((0,) + tuple(s)) for _, s in f["inputs"]]
        result = fn(*args, mask=True)
        if f["outputs"] == [["inside", []]]:        # a truth-valued function: its value is its mask
            assert isinstance(result, np.ndarray) and result.shape == (0,) and result.dtype == bool, fname
            continue
        out, ok = result
        assert isinstance(ok, np.ndarray) and ok.shape == (0,) and ok.dtype == bool, fname
        for part in (out if isinstance(out, tuple) else (out,)):
            assert np.shape(part)[0] == 0, (fname, np.shape(part))
