"""The built package works as a user installs it: sdist and wheel built, the wheel installed into
a fresh virtual environment outside the checkout, and nfgen run there from an empty directory.

An editable install (which the rest of the suite uses) reads templates and runtime sources from
the checkout, so it cannot notice a file left out of the package; this test can: before
pyproject's package-data covered them, the wheel shipped 14 of the 44 templates and no runtime
C, and every `nfgen generate` stopped with a KeyError.
"""

from __future__ import annotations

import filecmp
import os
import shutil
import subprocess
import sys
import tarfile
import venv
import zipfile
from pathlib import Path

import pytest

from support import ROOT, ALL_SPECS

pytestmark = pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(),
                                reason="builds from the git checkout's tracked files")


def _tracked_files() -> list[str]:
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    return [f for f in out.decode().split("\0") if f and (ROOT / f).is_file()]


def _package_data() -> set[str]:
    """Every tracked file under nfgen/ that is not Python source: what the package reads at run time."""
    return {f for f in _tracked_files() if f.startswith("nfgen/") and not f.endswith(".py")}


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    """(sdist, wheel) built from a copy of the tracked files (the build writes nothing into the
    checkout), the wheel from the sdist, as `python -m build` does."""
    source = tmp_path_factory.mktemp("source")
    for f in _tracked_files():
        (source / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, source / f)
    out = tmp_path_factory.mktemp("dist")
    result = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out), str(source)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    (sdist,), (wheel,) = out.glob("nfgen-*.tar.gz"), out.glob("nfgen-*.whl")
    return sdist, wheel


def test_the_wheel_and_the_sdist_hold_every_package_file(dist):
    sdist, wheel = dist
    needed = _package_data() | {f for f in _tracked_files() if f.startswith("nfgen/") and f.endswith(".py")}
    assert any(f.endswith(".jinja") for f in needed) and any(f.endswith(".c") for f in needed)
    in_wheel = set(zipfile.ZipFile(wheel).namelist())
    assert needed - in_wheel == set()
    with tarfile.open(sdist) as tar:
        in_sdist = {name.split("/", 1)[1] for name in tar.getnames() if "/" in name}
    assert needed - in_sdist == set()
    assert {"LICENSE", "README.md", "pyproject.toml"} <= in_sdist
    metadata = next(n for n in in_wheel if n.endswith(".dist-info/METADATA"))
    text = zipfile.ZipFile(wheel).read(metadata).decode()
    for field in ("License: MIT", "Classifier: License :: OSI Approved :: MIT License", "Project-URL: Paper",
                  "Requires-Dist: sympy==1.14.0", "Requires-Dist: mpmath", "Description-Content-Type: text/markdown"):
        assert field in text, field


@pytest.fixture(scope="module")
def installed(dist, tmp_path_factory):
    """A fresh virtual environment (no site packages of this one, so not the editable checkout)
    with the wheel installed; its dependencies come from the package index, as for a user."""
    _, wheel = dist
    env_dir = tmp_path_factory.mktemp("venv")
    venv.create(env_dir, with_pip=True, clear=True)
    python = env_dir / "bin" / "python"
    result = subprocess.run([str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheel)],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return env_dir


def _run(env_dir: Path, cwd: Path, *args):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run([str(env_dir / "bin" / "nfgen"), *args], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=900)


def test_the_installed_wheel_generates_the_committed_bytes_from_anywhere(installed, tmp_path):
    work = tmp_path / "empty"            # an empty directory, far from the checkout
    work.mkdir()
    for spec in ALL_SPECS:
        shutil.copy2(spec, work / spec.name)
    shutil.copytree(ALL_SPECS[0].parent / "robots", work / "robots")     # the URDFs the specs name
    shutil.copytree(ALL_SPECS[0].parent / "cameras", work / "cameras")   # and their calibration files
    where = subprocess.run([str(installed / "bin" / "python"), "-c", "import nfgen; print(nfgen.__file__)"],
                           capture_output=True, text=True, cwd=work, check=True).stdout.strip()
    assert Path(where).resolve().is_relative_to(installed.resolve()), where   # not the checkout's nfgen

    version = _run(installed, work, "--version")
    assert version.returncode == 0 and version.stdout.startswith("nfgen ")

    specs = [s.name for s in ALL_SPECS]
    result = _run(installed, work, "generate", *specs, "--out", "out")
    assert result.returncode == 0, result.stderr[-3000:]
    for spec in ALL_SPECS:
        ours, committed = work / "out" / spec.stem, ROOT / "generated" / spec.stem
        names = sorted(p.name for p in committed.iterdir())
        assert sorted(p.name for p in ours.iterdir()) == names
        match, mismatch, errors = filecmp.cmpfiles(committed, ours, names, shallow=False)
        assert mismatch == [] and errors == [], (spec.name, mismatch, errors)

    checked = _run(installed, work, "check", *specs, "--out", "out")
    assert checked.returncode == 0 and checked.stdout.count("is up to date") == len(ALL_SPECS), checked.stdout[-2000:]
    validated = _run(installed, work, "validate", *specs)
    assert validated.returncode == 0 and validated.stdout.count(": ok") == len(ALL_SPECS), validated.stderr[-2000:]
    verified = _run(installed, work, "verify", *specs, "--samples", "200")
    assert verified.returncode == 0, verified.stdout[-3000:] + verified.stderr[-2000:]

    api = subprocess.run([str(installed / "bin" / "python"), "-c",
                          "import nfgen; files = nfgen.generate(nfgen.load_spec('planar.yaml')); print(sorted(files))"],
                         capture_output=True, text=True, cwd=work, timeout=300)
    assert api.returncode == 0 and api.stdout.strip() == "['planar.c', 'planar.h', 'planar.json', 'planar.py']", api.stderr
