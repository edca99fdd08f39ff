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
