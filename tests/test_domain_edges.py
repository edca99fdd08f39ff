"""D's test and the NF agree to the last bit (issue 9): every point that in_domain accepts,
however close to a face of D, has a finite NF, gradient and control, in Python and in C."""

import math

import numpy as np
import pytest

from support import ROOT, SPECS, doubles_around, CModule, compile_shared, load_python, manifest_of, sample_domain

NAMES = [p.stem for p in SPECS]
SCALE = {"planar": 0.4, "buehler": 0.4, "spatial": 0.3, "puma560": 0.3, "ur5_eye_to_hand": 0.3, "ur5_eye_in_hand": 0.3,
         "spatial_tag": 0.3}


@pytest.fixture(scope="module", params=NAMES)
def spec_modules(request, build_dir):
    directory = ROOT / "generated" / request.param
    manifest = manifest_of(directory)
    return (load_python(directory / f"{request.param}.py", f"{request.param}_edges"),
            CModule(compile_shared(directory / f"{request.param}.c", build_dir), manifest))


def face_points(py, rng, n, scale):
    """Points within an ulp of dD: bisection in t on q_in + t (q_out - q_in) down to adjacent
    doubles of t, then the last inside point and its neighbours, 1..4 ulps of every coordinate."""
    inside = sample_domain(py, n, rng, scale)
    out = []
    for q_in in inside:
        d = rng.normal(size=q_in.size)
        q_out = q_in + d
        k = 0
        while py.in_domain(q_out) and k < 60:
            q_out = q_in + d * 2.0 ** k
            k += 1
        if py.in_domain(q_out):
            continue
        lo, hi = 0.0, 1.0
        while np.nextafter(lo, 1.0) < hi:
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            if py.in_domain(q_in + mid * (q_out - q_in)):
                lo = mid
            else:
                hi = mid
        edge = q_in + lo * (q_out - q_in)
        out.append(edge)
        for ulps in range(1, 5):
            out.append(np.array([np.nextafter(x, x + np.sign(x - c) * np.inf) if ulps % 2 else x
                                 for x, c in zip(edge, q_in)]))
            edge = out[-1]
    return out


def test_every_point_in_d_has_a_finite_nf(spec_modules, rng):
    py, c = spec_modules
    name = c.name
    checked = 0
    for q in face_points(py, rng, 60, SCALE[name]):
        inside = py.in_domain(q)
        rc_in, _ = c.call("in_domain", q)
        assert bool(rc_in) == inside                     # C and Python decide alike at the edge
        if not inside:
            continue
        checked += 1
        qdot = np.ones(q.size)
        assert np.isfinite(py.nf(q)) and np.all(np.isfinite(py.nf_gradient(q))), q.tolist()
        assert np.all(np.isfinite(py.control(q, qdot))) and np.all(np.isfinite(py.gradient_step(q)))
        for fn, args in (("nf", (q,)), ("nf_gradient", (q,)), ("gradient_step", (q,)), ("control", (q, qdot))):
            rc, out = c.call(fn, *args)
            assert rc == 0 and np.all(np.isfinite(out)), (fn, q.tolist(), rc)
    assert checked > 60


def test_the_buehler_point_of_the_issue(buehler):
    """Near the issue's point, y_1 = 20.000000000000011 rounded to z_1 = -1 and the NF divided by
    sqrt(0) while in_domain was 1.  The image edge y_1 = 20 is found again by bisection in q_0
    (the committed constants move the crossing by ulps when they are recomputed), and on the
    doubles around it D's test and the NF agree in both languages: inside, a finite NF; outside,
    NaN and OUTSIDE_DOMAIN."""
    py, c, _ = buehler
    q = np.array([float.fromhex(h) for h in ("-0x1.dda394d2e9128p-4", "-0x1.4c3bb9caa29eep-1", "0x1.912e5ddef8d1fp-1")])
    assert py.camera_map(q)[1] == pytest.approx(20.0, abs=1e-13)

    def above(q0):
        return py.camera_map(np.array([q0, q[1], q[2]]))[1] > 20.0

    lo, hi = q[0] - 1e-9, q[0] + 1e-9
    assert above(lo) != above(hi)
    side = above(lo)
    while math.nextafter(lo, hi) != hi:
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if above(mid) == side else (lo, mid)
    seen = set()
    for q0 in doubles_around(lo, 400):      # an ulp of q_0 moves y_1 by a tenth of an ulp of 20
        x = np.array([q0, q[1], q[2]])
        inside = bool(py.in_domain(x))
        seen.add(inside)
        assert (c.call("in_domain", x)[0] == 1) == inside
        if inside:
            assert np.isfinite(py.nf(x)) and c.call("nf", x)[0] == 0
        else:
            assert np.isnan(py.nf(x)) and c.call("nf", x)[0] == c.errors["OUTSIDE_DOMAIN"]
    assert seen == {True, False}        # the doubles straddle the face of D


def test_image_to_model_returns_z_inside_the_model_box_or_refuses(buehler, rng):
    """g is defined on I_rho (the contract's image space): on hostile images (around the edges of
    the collared image box, 20,000 of them) it returns z strictly inside [-1, 1]^n or
    OUTSIDE_DOMAIN with NaN, never a z on or beyond a face (229 of 20,000 did), in both languages."""
    py, c, manifest = buehler
    lo, hi, rho = (np.array(manifest["paper"][k], dtype=float) for k in ("y_min", "y_max", "rho"))
    edges = np.concatenate([lo + rho, hi - rho])
    for _ in range(20000):
        y = np.concatenate([rng.choice(edges.reshape(2, 2)[:, i]) + rng.normal(size=1) * 10.0 ** rng.integers(-16, 1)
                            for i in range(2)] + [rng.uniform(-10, 10, 1)])
        z = py.image_to_model(y)
        rc, zc = c.call("image_to_model", y)
        if rc == 0:
            assert np.all(np.abs(z[:2]) < 1) and np.all(np.abs(zc[:2]) < 1), (y.tolist(), z)
        else:
            assert rc == manifest["errors"]["OUTSIDE_DOMAIN"] and np.all(np.isnan(zc)) and np.all(np.isnan(z))
