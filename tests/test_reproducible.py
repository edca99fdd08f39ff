"""The same spec gives the same bytes on every machine (docs/spec.md, "Reproducible output").

Every example spec is regenerated in subprocesses under environments that change what a
floating-point library may do -- OpenBLAS's kernel family and thread count, numpy's vector
units, the hash seed, the locale, the working directory -- and each must give exactly the
committed files.  Before nfgen/exact.py, the PUMA's manifest and C moved under any other
OpenBLAS kernel, and the Buehler arm's C under Sandybridge's.  The arithmetic itself is tested
against exact references in tests/test_exact.py.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from support import ROOT, ALL_SPECS


def _vector_units() -> str:
    """numpy's run-time dispatched vector units that this CPU has (disabling one it lacks, or a
    baseline one, is an error), as NPY_DISABLE_CPU_FEATURES takes them."""
    from numpy._core import _multiarray_umath as umath

    return " ".join(f for f in umath.__cpu_dispatch__ if umath.__cpu_features__.get(f))


#: Two environments, each a different kernel family of OpenBLAS (Sandybridge: AVX; Prescott:
#: SSE3) and everything else changed at once, so that the specs generate twice, not ten times.
ENVIRONMENTS = {
    "sandybridge-1-thread-C-locale": {"OPENBLAS_CORETYPE": "Sandybridge", "OPENBLAS_NUM_THREADS": "1",
                                      "OMP_NUM_THREADS": "1", "PYTHONHASHSEED": "1", "LC_ALL": "C"},
    "prescott-no-simd-hash-seed": {"OPENBLAS_CORETYPE": "Prescott", "OPENBLAS_NUM_THREADS": "2",
                                   "NPY_DISABLE_CPU_FEATURES": _vector_units(), "PYTHONHASHSEED": "987654321",
                                   "LC_ALL": "C.UTF-8", "TZ": "Pacific/Kiritimati"},
}


@pytest.mark.parametrize("label", ENVIRONMENTS)
def test_every_spec_regenerates_to_the_committed_bytes(tmp_path, label):
    env = {**os.environ, **ENVIRONMENTS[label]}
    env.pop("OPENBLAS_L2_SIZE", None)   # goes with OPENBLAS_CORETYPE where the machine sets one
    workdir = tmp_path / "elsewhere"     # another working directory: no path of the checkout is read
    workdir.mkdir()
    result = subprocess.run([sys.executable, "-m", "nfgen", "check", *map(str, ALL_SPECS), "--out", str(ROOT / "generated")],
                            capture_output=True, text=True, cwd=workdir, env=env, timeout=600)
    assert result.returncode == 0, f"under {ENVIRONMENTS[label]}:\n{result.stdout[-4000:]}\n{result.stderr[-2000:]}"
    assert result.stdout.count("is up to date") == len(ALL_SPECS)


def test_the_environments_change_what_numpy_computes():
    """The environments are not vacuous: the kernel family really reaches numpy's BLAS (an
    eigenvalue computed by LAPACK moves in its last digits under Prescott's kernel, as the
    committed PUMA's spectrum did), so the test above would see a number printed through BLAS."""
    probe = ("import numpy as np; rng = np.random.default_rng(3); A = rng.standard_normal((40, 40)); "
             "print(repr(float(np.linalg.eigvalsh(A @ A.T).sum())), repr(float((A @ A)[3, 7])))")
    outputs = set()
    for label in ENVIRONMENTS:
        env = {**os.environ, **ENVIRONMENTS[label]}
        env.pop("OPENBLAS_L2_SIZE", None)
        outputs.add(subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env,
                                   check=True).stdout)
    plain = {**os.environ}
    plain.pop("OPENBLAS_CORETYPE", None)
    plain.pop("OPENBLAS_L2_SIZE", None)
    outputs.add(subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=plain,
                               check=True).stdout)
    assert len(outputs) > 1, f"numpy gave the same bits under every kernel family: {outputs}"
