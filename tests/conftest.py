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


def generated_pair(spec_path, out_dir, build_dir):
    """(python module, C module, manifest) of a spec generated into out_dir."""
    from nfgen.cli import main

    assert main(["generate", str(spec_path), "--out", str(out_dir)]) == 0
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
