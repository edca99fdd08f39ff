"""The generated code under the misuse a driver may commit (issue 32): outputs that alias inputs,
a q outside D handed to the image composites, and the C and Python answers to both."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from support import ROOT, SPECS, CModule, compile_shared, load_python, manifest_of, raw_image, sample_domain

NAMES = [p.stem for p in SPECS]
P = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module", params=NAMES)
def spec(request, build_dir):
    directory = ROOT / "generated" / request.param
    manifest = manifest_of(directory)
    lib = ctypes.CDLL(str(compile_shared(directory / f"{request.param}.c", build_dir)))
    return request.param, load_python(directory / f"{request.param}.py", f"{request.param}_alias"), lib, manifest


def _inputs(py, f, q, rng):
    values = {"q": q, "qdot": rng.normal(size=q.size) * 0.1}
    if hasattr(py, "camera_map"):
        # what the functions of the image take: a distorted camera's raw pixels
        values["y"] = values["y_raw"] = raw_image(py, py.camera_map(q)) if hasattr(py, "undistort_points") \
            else py.camera_map(q)
        values["z"] = py.model_map(q)
    if hasattr(py, "model_to_pose"):
        values["H"] = py.model_to_pose(py.model_map(q))
    return [np.ascontiguousarray(np.asarray(values[a], dtype=float).reshape(-1)) for a, _ in f["inputs"]]


def test_outputs_may_alias_inputs(spec, rng):
    """Every C function with an output, called with its first output in the same buffer as each
    of its inputs in turn, returns what it returns with separate buffers (docs/generated-api.md),
    at points of D and at points that are refused (the code must not change with the buffers)."""
    name, py, lib, manifest = spec
    checked = 0
    inside = sample_domain(py, 6, rng, 0.2)
    for q in list(inside) + list(inside + rng.normal(size=inside.shape) * 2.0):    # and refusals
        for f in manifest["functions"]:
            if f["outputs"] == [["inside", []]]:
                continue
            fn = getattr(lib, f"{name}_{f['name']}")
            fn.restype = ctypes.c_int
            ins = _inputs(py, f, q, rng)
            sizes = [int(np.prod(s)) for _, s in f["outputs"]]
            apart = [np.zeros(n) for n in sizes]
            rc = fn(*[a.ctypes.data_as(P) for a in ins], *[o.ctypes.data_as(P) for o in apart])
            for k, a in enumerate(ins):
                shared = np.zeros(max(a.size, sizes[0]))
                shared[:a.size] = a
                args = [x.ctypes.data_as(P) for x in ins]
                args[k] = shared.ctypes.data_as(P)
                extra = [o.ctypes.data_as(P) for o in (np.zeros(n) for n in sizes[1:])]
                assert fn(*args, shared.ctypes.data_as(P), *extra) == rc, (f["name"], f["inputs"][k][0])
                np.testing.assert_allclose(shared[:sizes[0]], apart[0], rtol=1e-13, atol=1e-13,
                                           err_msg=f"{f['name']} with its output over {f['inputs'][k][0]}")
                checked += 1
    assert checked > 20


def test_the_image_composites_refuse_a_q_outside_d_alike_in_c_and_python(spec, rng, build_dir):
    """control_from_image with the joints far outside D (a q_2 of 2^53: sin and cos of it mean
    nothing) is refused, OUTSIDE_DOMAIN in C and NaN in Python, and at points of D both agree."""
    name, py, lib, manifest = spec
    if not hasattr(py, "control_from_image"):
        pytest.skip("no inverse camera map in this spec")
    c = CModule(compile_shared(ROOT / "generated" / name / f"{name}.c", build_dir), manifest)
    for q in sample_domain(py, 10, rng, 0.2):
        y, qdot = py.camera_map(q), rng.normal(size=q.size) * 0.1
        if hasattr(py, "undistort_points"):
            y = raw_image(py, y)
        rc, u = c.call("control_from_image", y, q, qdot)
        assert rc == 0
        np.testing.assert_allclose(py.control_from_image(y, q, qdot), u, rtol=1e-8, atol=1e-10)
        far = q.copy()
        far[1] = 2.0 ** 53
        rc, u = c.call("control_from_image", y, far, qdot)
        assert rc == manifest["errors"]["OUTSIDE_DOMAIN"] and np.all(np.isnan(u))
        assert np.all(np.isnan(py.control_from_image(y, far, qdot)))
