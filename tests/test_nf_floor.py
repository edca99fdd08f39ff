"""The hand-written forms of the spatial body's phi(q) in `benchmarks/nf_floor.py`, the floor that
issue 11's `nf` target is measured against: they compute phi (against the generated Python, a
target independent of the C they are timed beside), and the checked one refuses where nfgen does."""

from __future__ import annotations

import ctypes
import importlib.util
import math

import numpy as np

from support import ROOT, compile_shared, load_python
from nfgen.harness import near_and_far


def _floor_script():
    spec = importlib.util.spec_from_file_location("nf_floor", ROOT / "benchmarks" / "nf_floor.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_hand_written_forms_compute_phi_and_refuse_outside_d(tmp_path):
    floor = _floor_script()
    py = load_python(ROOT / "generated" / "spatial" / "spatial.py", "spatial_for_floor")
    forms = {}
    for form in floor.FORMS:
        source = tmp_path / f"{form.function}.c"
        source.write_text(floor.hand_source(form))
        f = getattr(ctypes.CDLL(str(compile_shared(source, tmp_path))), form.function)
        f.restype, f.argtypes = ctypes.c_int, [ctypes.POINTER(ctypes.c_double)] * 2
        forms[form.function] = (f, form.checks, form.is_phi)
    qs = near_and_far(py, 400, np.random.default_rng(5))
    inside = 0
    for q in qs:
        want = py.nf(q)
        for fn, (f, checks, is_phi) in forms.items():
            arg, out = (ctypes.c_double * 6)(*q), (ctypes.c_double * 1)()
            rc = f(arg, out)
            if not is_phi:
                continue
            if math.isfinite(want):
                assert rc == 0 and abs(out[0] - want) <= 1e-14 * abs(want), (fn, q, out[0], want)
            elif checks:
                assert rc != 0 and math.isnan(out[0]), (fn, q, rc, out[0])
        inside += math.isfinite(want)
    assert 0 < inside < len(qs)          # both sides of D's boundary were tried
    # a non-finite input is refused by the checked form, as by nfgen's C
    f = forms["hand_checked"][0]
    for k in (0, 1, 5):
        q = np.array(py.Q_GOAL, dtype=float)
        q[k] = math.inf
        out = (ctypes.c_double * 1)()
        assert f((ctypes.c_double * 6)(*q), out) == 1 and math.isnan(out[0])
