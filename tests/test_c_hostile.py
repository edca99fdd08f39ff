"""The generated C on any input: sanitizers, extreme and non-finite values, -O3 -ffast-math."""

import subprocess

import numpy as np
import pytest

from conftest import generated_dir
from support import (GCC_FLAGS, NEEDS_CLANG, is_predicate, ROOT, SPECS, CModule, compile_shared, load_python, success_codes,
                     manifest_of, sample_domain, valid_input, doubles_around)

TEST_SPECS = sorted((ROOT / "tests" / "specs").glob("*.yaml"))
ALL = [(p.stem, p) for p in SPECS] + [(p.stem, p) for p in TEST_SPECS]
EXTREMES = [1e308, -1e308, 5e-324, -5e-324, 1e-310, 0.0, -0.0, 1.0, np.nan, np.inf, -np.inf, 1e-300, 3e154]
#: gcc, and clang where it is installed (`support.NEEDS_CLANG`)
COMPILERS = ["gcc", pytest.param("clang", marks=NEEDS_CLANG)]


@pytest.fixture(scope="module", params=[name for name, _ in ALL])
def generated(request, tmp_path_factory):
    name = request.param
    spec = dict(ALL)[name]
    return name, generated_dir(spec), manifest_of(generated_dir(spec))


def harness_source(name: str, manifest: dict) -> str:
    """A C program that reads `function-index values...` lines and prints `rc outputs...`."""
    cases, size = [], 1
    for index, f in enumerate(manifest["functions"]):
        size = max([size, *(int(np.prod(shape)) for _, shape in f["inputs"] + f["outputs"])])
        n_in = [int(np.prod(shape)) for _, shape in f["inputs"]]
        offsets = np.cumsum([0] + n_in)
        args = [f"in + {o}" for o in offsets[:-1]]
        if is_predicate(f):
            call = f"rc = {name}_{f['name']}({', '.join(args)}); n_out = 0;"
        else:
            n_out = int(np.prod(f["outputs"][0][1]))
            call = f"rc = {name}_{f['name']}({', '.join(args)}, out); n_out = {n_out};"
        cases.append(f"        case {index}: n_in = {offsets[-1]}; if (read(in, n_in)) return 1; {call} break;")
    return f"""#include <stdio.h>
#include "{name}.h"

static int read(double *x, int n)
{{
    int i;
    for (i = 0; i < n; ++i) {{
        if (scanf("%lf", &x[i]) != 1) {{
            return 1;
        }}
    }}
    return 0;
}}

int main(void)
{{
    double in[{2 * size}], out[{size}];
    int fn, rc, n_in, n_out, i;
    while (scanf("%d", &fn) == 1) {{
        switch (fn) {{
{chr(10).join(cases)}
        default: return 2;
        }}
        (void)n_in;
        printf("%d", rc);
        for (i = 0; i < n_out; ++i) {{
            printf(" %.17g", out[i]);
        }}
        printf("\\n");
    }}
    return 0;
}}
"""


def c_text(x: float) -> str:
    return "nan" if np.isnan(x) else ("inf" if x > 0 else "-inf") if np.isinf(x) else repr(float(x))


def sanitized_harness(name, directory, manifest, tmp_path, compiler, sanitizers):
    """The `harness_source` program of a spec's generated C, built with ``compiler`` under the
    ``sanitizers`` (-O1, no recovery: the first report ends the run)."""
    harness = tmp_path / "harness.c"
    harness.write_text(harness_source(name, manifest))
    exe = tmp_path / "harness"
    cmd = [compiler, *GCC_FLAGS, "-O1", "-g", f"-fsanitize={sanitizers}", "-fno-sanitize-recover=all",
           "-fno-omit-frame-pointer", f"-I{directory}", str(harness), str(directory / f"{name}.c"), "-o", str(exe), "-lm"]
    build = subprocess.run(cmd, capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    return exe


def run_harness(exe, calls, timeout):
    """The harness run on ``calls`` ((function index, inputs) each), one line of input per call."""
    stdin = "\n".join(f"{i} " + " ".join(c_text(x) for v in values for x in v) for i, values in calls) + "\n"
    return subprocess.run([str(exe)], input=stdin, capture_output=True, text=True, timeout=timeout)


def hostile_inputs(manifest, py, rng):
    """(function index, inputs) for random, extreme and non-finite inputs and points of D."""
    calls = []
    points = sample_domain(py, 20, rng, 0.2)
    for index, f in enumerate(manifest["functions"]):
        sizes = [int(np.prod(shape)) for _, shape in f["inputs"]]
        for _ in range(60):
            kind = rng.integers(3)
            values = []
            for size in sizes:
                if kind == 0:
                    v = rng.normal(size=size) * 10.0 ** rng.integers(-3, 4)
                elif kind == 1:
                    v = rng.choice(EXTREMES, size=size)
                else:
                    v = rng.normal(size=size)
                    v[rng.integers(size)] = rng.choice(EXTREMES)
                values.append(v)
            calls.append((index, values))
        for q in points:
            calls.append((index, [valid_input(py, name, q, rng) for name, _ in f["inputs"]]))
    return calls


@pytest.mark.parametrize("compiler", COMPILERS)
@pytest.mark.parametrize("sanitizers", ["address,undefined,float-divide-by-zero"])
def test_sanitized_c_on_hostile_inputs(generated, tmp_path, rng, sanitizers, compiler):
    """gcc and clang (whose UBSan reported divisions by zero in the Buehler Jacobian when a guard
    came after the division it protects)."""
    name, directory, manifest = generated
    py = load_python(directory / f"{name}.py", f"{name}_hostile")
    exe = sanitized_harness(name, directory, manifest, tmp_path, compiler, sanitizers)
    calls = hostile_inputs(manifest, py, rng)
    run = run_harness(exe, calls, timeout=300)
    assert run.returncode == 0 and "runtime error" not in run.stderr and "Sanitizer" not in run.stderr, run.stderr[-3000:]
    lines = run.stdout.strip().splitlines()
    assert len(lines) == len(calls)
    errors = manifest["errors"]
    ok = 0
    for (index, values), line in zip(calls, lines):
        f = manifest["functions"][index]
        rc, *out = line.split()
        rc, out = int(rc), np.array([float(x) for x in out])
        finite = all(np.all(np.isfinite(v)) for v in values)
        if is_predicate(f):
            assert rc in (0, 1) and (finite or rc == 0)
            assert bool(rc) == getattr(py, f["name"])(*values), (f["name"], values)
            continue
        expected = np.atleast_1d(getattr(py, f["name"])(*values)).ravel()
        if not finite:
            assert rc == errors["NONFINITE"], (f["name"], values)
        if rc not in success_codes(manifest, f["name"]):
            assert rc in errors.values() and np.all(np.isnan(out)), (f["name"], rc, out)
            assert np.all(np.isnan(expected)), (f["name"], values, expected)
        else:
            ok += 1
            assert np.all(np.isfinite(out))
            if f["name"] == "pose_from_image":
                # On a random image (no pose fits it exactly) the least-squares homography is an
                # eigenvector whose conditioning is the eigen-gap, which may be small: there C and
                # numpy agree only to that conditioning.  Both must still give a rigid motion;
                # agreement to 1e-12 on images of D is asserted in test_targets.py.
                R = out.reshape(4, 4)[:3, :3]
                assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and abs(np.linalg.det(R) - 1) < 1e-12
                continue
            np.testing.assert_allclose(out, expected, rtol=1e-11, atol=1e-13, err_msg=f["name"])
    assert ok > 100  # the valid cases were exercised too


@NEEDS_CLANG
def test_clang_sanitizers_build(generated, tmp_path):
    name, directory, _ = generated
    result = subprocess.run(["clang", "-std=c99", "-fsanitize=address,undefined", "-c", str(directory / f"{name}.c"),
                             "-o", str(tmp_path / "x.o")], capture_output=True, text=True)
    assert result.returncode == 0 and not result.stderr, result.stderr


@pytest.mark.parametrize("compiler", COMPILERS)
def test_fast_math_still_refuses_non_finite_inputs(generated, tmp_path, compiler):
    """-O3 -ffast-math lets the compiler assume no NaN or infinity, and isfinite() was folded to
    true (every Buehler function returned OK for NaN); the bit-pattern test is not."""
    name, directory, manifest = generated
    fast = CModule(compile_shared(directory / f"{name}.c", tmp_path, ["-O3", "-ffast-math"], compiler=compiler), manifest)
    for f in manifest["functions"]:
        for bad in (np.nan, np.inf, -np.inf):
            args = []
            for k, (_, shape) in enumerate(f["inputs"]):
                value = np.zeros(int(np.prod(shape)))
                if k == len(f["inputs"]) - 1:
                    value[-1] = bad
                args.append(value)
            rc, out = fast.call(f["name"], *args)
            if is_predicate(f):
                assert rc == 0, (f["name"], bad)
            else:
                assert rc == manifest["errors"]["NONFINITE"], (f["name"], bad, rc)
                assert np.all(np.isnan(out))


@pytest.mark.parametrize("flags", [["-O2"], ["-O3", "-ffast-math"]])
def test_every_non_finite_entry_is_refused_at_a_point_of_d(generated, tmp_path, rng, flags):
    """From a valid input at a point of D, each entry of each input in turn made NaN, +inf and
    -inf: every function refuses with NONFINITE and NaN outputs (a predicate: false).  An entry
    that a family member's guards refuse is not tested before them (guards.covered_entries): this holds
    the guards and the refusal path to the contract, and -ffast-math to its full tests."""
    name, directory, manifest = generated
    py = load_python(directory / f"{name}.py", f"{name}_entries")
    module = CModule(compile_shared(directory / f"{name}.c", tmp_path, flags), manifest)
    q = sample_domain(py, 1, rng, 0.05)[0]
    checked = 0
    for f in manifest["functions"]:
        names = [n for n, _ in f["inputs"]]
        if not set(names) <= {"q", "qdot", "z", "H"}:
            continue
        base = [np.asarray(valid_input(py, n, q, rng), dtype=float).ravel() for n in names]
        for k, value in enumerate(base):
            for i in range(value.size):
                for bad in (np.nan, np.inf, -np.inf):
                    args = [v.copy() for v in base]
                    args[k][i] = bad
                    rc, out = module.call(f["name"], *args)
                    if is_predicate(f):
                        assert rc == 0, (f["name"], names[k], i, bad)
                    else:
                        assert rc == manifest["errors"]["NONFINITE"] and np.all(np.isnan(out)), \
                            (f["name"], names[k], i, bad, rc)
                    checked += 1
    assert checked > 0


@pytest.mark.parametrize("compiler", COMPILERS)
def test_fast_math_never_returns_ok_with_a_non_finite_output(generated, tmp_path, rng, compiler):
    """Issue 32: on finite but extreme inputs (an overflow inside, a NaN from inf - inf), a
    -O3 -ffast-math build may refuse with another code than -O2, but never returns OK with a NaN
    output, and a predicate says 'inside' only where the -O2 build does.  (+inf is a result only
    of speed_limit at rest, docs/generated-api.md.)"""
    name, directory, manifest = generated
    plain = CModule(compile_shared(directory / f"{name}.c", tmp_path, ["-O2"], compiler=compiler), manifest)
    fast = CModule(compile_shared(directory / f"{name}.c", tmp_path, ["-O3", "-ffast-math"], compiler=compiler),
                   manifest)
    values = np.array([v for v in EXTREMES if np.isfinite(v)] + [-1.0, 0.5, 2.0, 1e15, -3e154, 1e200])
    for f in manifest["functions"]:
        for trial in range(60):
            args = [rng.choice(values, size=int(np.prod(s))) * (rng.random(int(np.prod(s))) if trial % 2 else 1.0)
                    for _, s in f["inputs"]]
            rc_plain, _ = plain.call(f["name"], *args)
            rc, out = fast.call(f["name"], *args)
            if is_predicate(f):
                assert rc <= rc_plain, (f["name"], args)
            elif rc in success_codes(manifest, f["name"]):
                out = np.atleast_1d(out)
                assert not np.any(np.isnan(out)), (f["name"], args)
                assert f["name"] == "speed_limit" or np.all(np.isfinite(out)), (f["name"], args)


def test_fast_math_gives_the_same_results_on_valid_inputs(generated, tmp_path, rng):
    """-O3 -ffast-math against -O2, at points of D: the same to 1e-12 relative (see docs/spec.md);
    non-finite inputs are refused in such builds too (the test above)."""
    name, directory, manifest = generated
    py = load_python(directory / f"{name}.py", f"{name}_fast")
    plain = CModule(compile_shared(directory / f"{name}.c", tmp_path, ["-O2"]), manifest)
    fast = CModule(compile_shared(directory / f"{name}.c", tmp_path, ["-O3", "-ffast-math"]), manifest)
    worst = 0.0
    for q in sample_domain(py, 100, rng, 0.2):
        for f in manifest["functions"]:
            if f["inputs"][0][0] != "q" or is_predicate(f):
                continue
            args = [q] + [rng.normal(size=np.prod(s)) for _, s in f["inputs"][1:]]
            rc1, a = plain.call(f["name"], *args)
            rc2, b = fast.call(f["name"], *args)
            assert rc1 == rc2 and rc1 in success_codes(manifest, f["name"])
            a, b = np.atleast_1d(a), np.atleast_1d(b)
            scale = np.maximum(np.abs(a), 1e-300)
            worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(scale, np.max(np.abs(a)) * 1e-3))))
    assert worst < 1e-12, worst


@pytest.mark.parametrize("name", ["spatial", "puma560"])
def test_no_division_by_zero_at_the_apex_of_the_workspace(tmp_path, name):
    """Example 3's x_1 and x_2 divide by the width and height of W at the depth T_z, which vanish
    at the apex of its cone (below delta_min, so outside D): the functions of the pose (and the
    free body's of q, its chart) must refuse such a depth before they divide
    (model_space.pose_chart.beyond_apex).  At the 201 doubles around each apex depth (of the width,
    of the height), under UBSan's float-divide-by-zero, none divides by zero (both bodies' did
    without that test)."""
    from nfgen.model_space.pose_chart import workspace
    from nfgen.spec import load_spec
    from nfgen.pipeline import build_problem
    directory = ROOT / "generated" / name
    manifest = manifest_of(directory)
    spec = load_spec(ROOT / "specs" / f"{name}.yaml")
    geometry = build_problem(spec).geometry
    ws, cam = spec.model_space.workspace, spec.camera
    w = workspace(cam.alpha, geometry.rho, ws.delta_min, ws.delta_max)
    depths = []
    for m, d in ((w.m1, w.d1), (w.m2, w.d2)):                # where m x_3 + d = 0, width and height
        depths += doubles_around(w.b[2] + w.v[2] * (-d / m), 100)
    exe = sanitized_harness(name, directory, manifest, tmp_path, "gcc", "float-divide-by-zero")
    calls = []
    for index, f in enumerate(manifest["functions"]):
        names = [n for n, _ in f["inputs"]]
        if names not in ((["q"], ["q", "qdot"], ["H"]) if name == "spatial" else (["H"],)):
            continue
        for tz in depths:
            q = np.array([0.0, 0.0, tz, 0.0, 0.0, 0.0])
            H = np.eye(4)
            H[2, 3] = tz
            values = {"q": q, "qdot": np.zeros(6), "H": H.ravel()}
            calls.append((index, [values[n] for n in names]))
    run = run_harness(exe, calls, timeout=120)
    assert run.returncode == 0 and "runtime error" not in run.stderr, run.stderr[-2000:]
    errors = manifest["errors"]
    for (index, _), line in zip(calls, run.stdout.strip().splitlines()):
        f = manifest["functions"][index]
        rc = int(line.split()[0])
        if not is_predicate(f):
            assert rc in (errors["OUTSIDE_DOMAIN"], errors["NOT_VISIBLE"]) or rc in success_codes(manifest, f["name"]), \
                (f["name"], rc)
