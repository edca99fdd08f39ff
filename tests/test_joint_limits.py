"""Joint limits are faces of dD: phi rises to 1 there and the first-order flow never leaves D.

The limit terms are checked against docs/spec.md's formula (tests/support.py `limit_terms`) in
test_box_torus and test_spatial_example; here the consequences: the limits of the committed PUMA
really cut its visible set, phi -> 1 at those faces, and gradient flows from hundreds of starts
drawn uniformly in D stay in D and end at q* (no spurious minimum found).
"""

import numpy as np
import pytest

from conftest import generated_pair
from support import ROOT, CField, CModule, gradient_flow, limit_terms, wrap


def _committed(name, build_dir):
    return generated_pair(ROOT / "specs" / f"{name}.yaml", None, build_dir)


@pytest.fixture(scope="module", params=["buehler", "puma560", "puma_wrist"])
def limited(request, build_dir, tmp_path_factory):
    folder = ROOT / ("tests/specs" if request.param == "puma_wrist" else "specs")
    py, c, manifest = generated_pair(folder / f"{request.param}.yaml", None, build_dir)
    return request.param, py, CField(c, py.NQ), manifest


def uniform_starts(field, manifest, n, rng):
    """n configurations drawn uniformly in D: uniformly within the limits (a free joint over one
    turn), kept where in_domain holds, so many lie near the faces."""
    limits = manifest["paper"]["limits"]
    lo = np.array([lim[0] if lim else -np.pi for lim in limits])
    hi = np.array([lim[1] if lim else np.pi for lim in limits])
    starts, tries = [], 0
    while len(starts) < n:
        tries += 1
        assert tries < 2000 * n
        q = lo + (hi - lo) * rng.random(lo.size)
        if field.in_domain(q):
            starts.append(q)
    return starts


def faces_reached(field, manifest, starts, distance=1e-7):
    """(q, joint) where a limit face is reachable inside D: q moved along one joint to within
    ``distance`` of its limit, every point of the way (100 of them) in D."""
    out = []
    for q0 in starts:
        for j, lim in enumerate(manifest["paper"]["limits"]):
            if lim is None:
                continue
            for end in (lim[0] + distance, lim[1] - distance):
                path = [q0 + t * (end - q0[j]) * np.eye(q0.size)[j] for t in np.linspace(0, 1, 100)]
                if all(field.in_domain(q) for q in path):
                    out.append((path[-1], j))
    return out


def test_the_puma_limits_cut_its_visible_set_and_phi_rises_to_one_there(build_dir, rng):
    """Without the limit terms the flow left D at these faces (29 of 267 starts, issue 8)."""
    py, c, manifest = _committed("puma560", build_dir)
    field = CField(c, py.NQ)
    reached = faces_reached(field, manifest, uniform_starts(field, manifest, 60, rng))
    assert len({j for _, j in reached}) >= 2, reached       # several joints' limits lie on dD
    for q, _ in reached:
        assert 1 - field.nf(q) < 1e-4
        assert limit_terms(q, manifest) > 1e3
        assert np.all(np.isfinite(py.nf_gradient(q)))


@pytest.mark.parametrize("distance", [1e-3, 1e-9, 1e-14])
def test_phi_is_finite_and_near_one_up_to_the_limit_face(build_dir, distance, rng):
    py, c, manifest = _committed("puma560", build_dir)
    field = CField(c, py.NQ)
    reached = faces_reached(field, manifest, uniform_starts(field, manifest, 20, rng), distance)
    assert reached
    for q, _ in reached:
        phi = py.nf(q)
        assert np.isfinite(phi) and phi < 1.0 and 1 - phi < 10 * distance ** 0.5
        assert np.all(np.isfinite(py.nf_gradient(q)))
        rc, _ = CModule.call(c, "nf_gradient", q)
        assert rc == 0


def test_gradient_flows_never_leave_d(limited, rng):
    """(12) from 120 uniform starts in D: no flow presses against dD, phi falls along it, and it
    converges to q* (modulo a turn of a free joint).  The wrist spec's goal is 4e-4-curved in one
    direction (q4 - q6 at the wrist singularity), so there only "stays in D and descends" is asked."""
    name, py, field, manifest = limited
    n = 60 if name == "puma_wrist" else 120
    free = [lim is None for lim in manifest["paper"]["limits"]]
    goal = np.array(py.Q_GOAL)
    for q0 in uniform_starts(field, manifest, n, rng):
        q, phi, _, left = gradient_flow(field, q0)
        assert not left, q0
        assert field.in_domain(q) and phi < field.nf(q0)
        if name != "puma_wrist":
            assert phi < 1e-6, (q0, phi)
            error = np.where(free, wrap(q - goal), q - goal)
            assert np.max(np.abs(error)) < 1e-2, (q0, q)
