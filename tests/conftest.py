import numpy as np
import pytest

from support import CModule, ROOT, compile_shared, load_python, manifest_of


@pytest.fixture(scope="session")
def build_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("build")


@pytest.fixture(scope="session")
def planar_py():
    return load_python(ROOT / "generated" / "planar" / "planar.py")


@pytest.fixture(scope="session")
def planar_c(build_dir):
    directory = ROOT / "generated" / "planar"
    return CModule(compile_shared(directory / "planar.c", build_dir), manifest_of(directory))


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


_GENERATED: dict = {}


def generated_dir(spec_path, tmp_path_factory=None):
    """The directory of a spec's generated files: generated/NAME for a committed spec, else one
    generation per test session (the PUMA-sized test specs take seconds each)."""
    from nfgen.cli import main

    spec_path = ROOT / spec_path if not str(spec_path).startswith("/") else spec_path
    if spec_path.parent == ROOT / "specs":
        return ROOT / "generated" / spec_path.stem
    if spec_path not in _GENERATED:
        _GENERATED[spec_path] = _shared_generation(spec_path, main)
    return _GENERATED[spec_path]


def _shared_generation(spec_path, main):
    """One generation of a test spec per test run: under pytest-xdist the workers share it through
    a directory of the run (PYTEST_XDIST_TESTRUNUID) and a file lock; alone, a temporary one."""
    import fcntl
    import os
    import tempfile
    from pathlib import Path

    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if run is None:
        out = Path(tempfile.mkdtemp(prefix="nfgen-tests-")) / spec_path.stem
        assert main(["generate", str(spec_path), "--out", str(out)]) == 0
        return out
    base = Path(tempfile.gettempdir()) / f"nfgen-tests-{run}"
    base.mkdir(exist_ok=True)
    out = base / spec_path.stem
    with open(base / f"{spec_path.stem}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)        # the first worker generates, the others wait for it
        if not any(out.glob("*.json")):       # a finished generation (the output is swapped in whole)
            assert main(["generate", str(spec_path), "--out", str(out)]) == 0
    return out


def generated_pair(spec_path, out_dir, build_dir):
    """(python module, C module, manifest) of a spec, generated once per session (``out_dir`` is
    kept for the callers' signature; the session's copy is used)."""
    out_dir = generated_dir(spec_path)
    manifest = manifest_of(out_dir)
    name = manifest["name"]
    return (load_python(out_dir / f"{name}.py", f"{name}_{out_dir.name}"),
            CModule(compile_shared(out_dir / f"{name}.c", build_dir), manifest), manifest)


@pytest.fixture(scope="session")
def joints_n3_m2(tmp_path_factory, build_dir):
    return generated_pair(ROOT / "tests" / "specs" / "joints_n3_m2.yaml", tmp_path_factory.mktemp("j5"), build_dir)


@pytest.fixture(scope="session")
def buehler(build_dir):
    directory = ROOT / "generated" / "buehler"
    manifest = manifest_of(directory)
    return (load_python(directory / "buehler.py"), CModule(compile_shared(directory / "buehler.c", build_dir), manifest),
            manifest)


_CONTROLLERS: dict = {}


def simulation_controller(spec_path):
    """(spec data, generated files) of a spec for `nfgen simulate` (its scalar and batched Python,
    nfgen.simulate.problem.generate_controller): one derivation per test run, shared by the
    pytest-xdist workers through the run's directory and a file lock."""
    import fcntl
    import json
    import os
    import tempfile
    from pathlib import Path

    from nfgen.simulate.problem import generate_controller

    spec_path = Path(spec_path)
    if spec_path in _CONTROLLERS:
        return _CONTROLLERS[spec_path]
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if run is None:
        _CONTROLLERS[spec_path] = generate_controller(spec_path)
        return _CONTROLLERS[spec_path]
    base = Path(tempfile.gettempdir()) / f"nfgen-tests-{run}"
    base.mkdir(exist_ok=True)
    cache = base / f"{spec_path.stem}.simulate.json"
    with open(base / f"{spec_path.stem}.simulate.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not cache.exists():
            cache.write_text(json.dumps(generate_controller(spec_path)))
        data, files = json.loads(cache.read_text())
    _CONTROLLERS[spec_path] = (data, files)
    return data, files
