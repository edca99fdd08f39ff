"""Every committed spec: generated Python against generated C (compiled here with gcc)."""

import json
import re

import numpy as np
import pytest

from conftest import generated_dir
from support import (ROOT, is_predicate, SPECS, CModule, compile_shared, load_python, manifest_of, sample_domain,
                     success_codes, valid_input)

#: Standard deviations (per coordinate) for sampling around each spec's goal.
SCALES = {"planar": [0.5, 0.8, 0.4]}
#: Functions computed through the inverse camera map c^-1 (an eigen-problem, Section 4.3.2).
POSE_FAMILY = ("pose_from_image", "image_to_model", "control_from_image", "position_step")
#: The committed specs, and the specs of tests/specs (generated here, not committed).
TEST_SPECS = sorted((ROOT / "tests" / "specs").glob("*.yaml"))
NAMES = [p.stem for p in SPECS] + [p.stem for p in TEST_SPECS]


@pytest.fixture(scope="module", params=NAMES)
def pair(request, build_dir, tmp_path_factory):
    committed = ROOT / "specs" / f"{request.param}.yaml"
    directory = generated_dir(committed if committed.exists() else ROOT / "tests" / "specs" / f"{request.param}.yaml")
    manifest = manifest_of(directory)
    py = load_python(directory / f"{manifest['name']}.py", f"{manifest['name']}_targets")
    c = CModule(compile_shared(directory / f"{manifest['name']}.c", build_dir), manifest)
    return request.param, py, c, manifest


def inputs_for(py, manifest, fn, q, rng):
    f = next(f for f in manifest["functions"] if f["name"] == fn)
    return tuple(valid_input(py, name, q, rng) for name, _ in f["inputs"])


def test_manifest_lists_the_contract_functions(pair):
    name, py, _, manifest = pair
    names = {f["name"] for f in manifest["functions"]}
    assert {"camera_map", "camera_jacobian", "image_to_model", "model_map", "model_map_jacobian", "model_nf",
            "model_nf_gradient", "nf", "nf_gradient", "in_domain", "gradient_step", "control"} <= names
    if "dynamics" in manifest:
        assert {"mass_matrix", "gravity_torque", "coriolis", "energy", "in_safe_set", "speed_limit"} <= names
    for f in manifest["functions"]:
        assert callable(getattr(py, f["name"]))
        # every public function reports its true operation count: zero only for the copies of a
        # joint-space spec, whose image is q itself (y = q, Dc = I), and the gravity torque of
        # a plant without gravity (g = 0)
        copies = manifest["dims"]["y"] == manifest["dims"]["q"] and "joints" in name
        no_gravity = "dynamics" in manifest and manifest["dynamics"]["gravity"] is None
        assert f["ops"] > 0 or (copies and f["name"] in ("camera_map", "camera_jacobian")) or \
            (no_gravity and f["name"] == "gravity_torque"), f["name"]
    assert manifest["dims"] == {"q": py.NQ, "y": py.NY, "z": py.NZ}


def test_composite_operation_counts_add_up(pair):
    """A composite's operations are those of the kernels and composites it calls plus the bound of
    the runtime's c^-1: image_to_model = pose_from_image + pose_to_model, and so on."""
    _, _, _, manifest = pair
    ops = {f["name"]: f["ops"] for f in manifest["functions"]}
    for f in manifest["functions"]:
        if "calls" not in f:
            continue
        called = [c for c in f["calls"]["composites"] if c in ops]      # the public ones (the manifest's)
        public_kernels = [k for k in f["calls"]["kernels"] if k in ops]
        assert f["ops"] >= sum(ops[c] for c in called) + sum(ops[k] for k in public_kernels), f["name"]
        assert f["ops"] == f["symbolic_ops"] + f["numeric_ops_bound"]
    if "image_to_model" in ops and "pose_from_image" in ops:
        assert ops["image_to_model"] == ops["pose_from_image"] + ops["pose_to_model"]


def test_python_and_c_agree_to_1e_12_in_d(pair, rng):
    name, py, c, manifest = pair
    points = sample_domain(py, 200, rng, np.array(SCALES.get(name, 0.2)))
    for f in manifest["functions"]:
        for q in points:
            args = inputs_for(py, manifest, f["name"], q, rng)
            rc, out = c.call(f["name"], *args)
            expected = getattr(py, f["name"])(*args)
            if f["name"] == "in_domain":
                assert rc == 1      # the points are D's by the Python module (the sampler): C must agree
                continue
            if is_predicate(f):
                assert bool(rc) == expected, (f["name"], q)
                continue
            assert rc in success_codes(manifest, f["name"]), (f["name"], q)
            if f["name"] in POSE_FAMILY and hasattr(py, "pose_from_image"):
                # Different eigen-solvers (Jacobi in C, LAPACK in numpy): agreement is relative to
                # the size of the whole result, not of each (possibly tiny) entry.
                scale = max(1.0, float(np.max(np.abs(expected))))
                assert np.max(np.abs(out - expected)) <= 1e-12 * scale, (f["name"], q)
                continue
            np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-15, err_msg=f"{f['name']} at {q}")


def test_outside_d_both_targets_refuse_with_nan(pair, rng):
    name, py, c, manifest = pair
    scale = 6 * np.array(SCALES.get(name, 0.2))
    refused = 0
    for _ in range(300):
        q = py.Q_GOAL + rng.normal(size=py.NQ) * scale
        inside = py.in_domain(q)
        assert c.call("in_domain", q)[0] == int(inside)
        for fn in ("nf", "nf_gradient", "model_map", "gradient_step", "control"):
            args = inputs_for(py, manifest, fn, q, rng)
            rc, out = c.call(fn, *args)
            expected = getattr(py, fn)(*args)
            if inside:
                assert rc == 0
                np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-15)
            else:
                refused += 1
                assert rc in (manifest["errors"]["NOT_VISIBLE"], manifest["errors"]["OUTSIDE_DOMAIN"]), rc
                assert np.all(np.isnan(out)) and np.all(np.isnan(expected))
    assert refused > 100


def test_non_finite_input_gives_the_nonfinite_code(pair):
    _, py, c, manifest = pair
    for bad in (np.nan, np.inf, -np.inf):
        q = np.array(py.Q_GOAL, dtype=float)
        q[0] = bad
        for f in manifest["functions"]:
            if is_predicate(f):
                args = [np.full(shape, bad) if i == 0 else np.zeros(shape) for i, (_, shape) in enumerate(f["inputs"])]
                assert c.call(f["name"], *args)[0] == 0 and getattr(py, f["name"])(*args) is False
                continue
            args = [np.full(shape, bad) if i == 0 else np.zeros(shape) for i, (_, shape) in enumerate(f["inputs"])]
            rc, out = c.call(f["name"], *args)
            assert rc == manifest["errors"]["NONFINITE"]
            assert np.all(np.isnan(out)) and np.all(np.isnan(getattr(py, f["name"])(*args)))


def test_python_rejects_wrong_shapes(pair):
    _, py, _, _ = pair
    with pytest.raises(ValueError, match="must have"):
        py.nf(np.zeros(py.NQ + 1))


def test_manifest_is_strict_json_and_lists_the_header(pair):
    """The manifest file is JSON without NaN or Infinity tokens, and its functions are exactly the
    public functions the C header declares, with the header's parameters."""
    name, _, _, manifest = pair
    committed = ROOT / "specs" / f"{name}.yaml"
    directory = generated_dir(committed if committed.exists() else ROOT / "tests" / "specs" / f"{name}.yaml")
    name = manifest["name"]

    def refuse(token):
        raise AssertionError(f"{name}.json holds the non-JSON token {token}")

    assert json.loads((directory / f"{name}.json").read_text(), parse_constant=refuse) == manifest
    assert len(manifest["spec_sha256"]) == 64 and manifest["nfgen_version"]
    header = (directory / f"{name}.h").read_text()
    declared = dict(re.findall(rf"^int {name}_(\w+)\((.*)\);$", header, flags=re.M))
    assert set(declared) == {f["name"] for f in manifest["functions"]}
    for f in manifest["functions"]:
        params = [p.split("*")[1] for p in declared[f["name"]].split(", ")]
        outputs = [] if f["outputs"] == [["inside", []]] else [o for o, _ in f["outputs"]]
        assert params == [a for a, _ in f["inputs"]] + outputs, f["name"]


@pytest.mark.parametrize("bad", ["complex", "strings", "bytes", "booleans", "ragged"])
def test_python_refuses_inputs_that_are_not_real_numbers(pair, bad):
    """planar.nf(np.array([0, 2, 0]) + 1j) returned a value and in_domain True: every function now
    raises TypeError naming the argument for input that is not n real numbers (issue 9)."""
    name, py, _, manifest = pair
    q = np.array(py.Q_GOAL, dtype=float)
    value = {"complex": q + 1j, "strings": [str(v) for v in q], "bytes": b"\x00" * q.size,
             "booleans": [True] * q.size, "ragged": [list(q[:1]), list(q[1:])]}[bad]
    for fn in ("nf", "in_domain", "nf_gradient", "camera_map"):
        with pytest.raises(TypeError, match="q must be"):
            getattr(py, fn)(value)
    assert py.nf(q.reshape(-1, 1)) == py.nf(q)            # a column of n numbers is flattened
    with pytest.raises(ValueError, match="elements"):
        py.nf(np.concatenate([q, q]))
