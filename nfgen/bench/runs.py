"""One spec's bench: generate (timed), sample points and images of D, time the C side in one
program and the Python side in one process, each comparison in interleaved rounds."""

from __future__ import annotations

import json
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

from nfgen import processes
from nfgen.bench.c_program import CASADI, c_program, parse_c_output
from nfgen.harness import load_python, raw_image, sample_domain
from nfgen.pipeline import build_problem, generate_problem
from nfgen.spec import load_spec

BENCH_TARGETS = ("python", "c", "python-batch")
FUNCTIONS = ("nf", "nf_gradient", "control")
NOISE = 0.3    # pixels, on the images c^-1 is timed on


def bench_spec(path: Path, options, progress=None) -> tuple[list[dict], str, float]:
    """(rows, spec name, seconds of CPU to derive and render the spec's targets)."""
    started = time.process_time()
    problem = build_problem(load_spec(path))
    files = generate_problem(problem, BENCH_TARGETS)
    codegen = time.process_time() - started
    name = problem.spec.name
    from nfgen.peers.casadi_peer import fair_peer, formulations

    # the C and the Python comparisons time the same Functions; C also the other formulation
    kinds = formulations(problem.model)
    peers = {kind: fair_peer(problem, kind, CASADI[kind][1]) for kind in kinds}
    rng = np.random.default_rng(1)
    with tempfile.TemporaryDirectory(prefix="nfgen-bench-") as tmp:
        out = Path(tmp)
        for fname, text in files.items():
            (out / fname).write_text(text)
        manifest = json.loads(files[f"{name}.json"])
        ops = {f["name"]: f["ops"] for f in manifest["functions"]}
        py = load_python(out / f"{name}.py", f"{name}_bench")
        batch = load_python(out / f"{name}_batch.py", f"{name}_bench_batch")
        spatial = problem.model.pose_chart is not None
        q = sample_domain(py, 64, rng, 0.15 if spatial else 0.1)
        qd = rng.normal(size=q.shape)
        z = np.array([py.model_map(p) for p in q])
        images = _images(py, options.images, rng) if hasattr(py, "pose_from_image") else None
        hand = _hand_gradient(problem)
        if progress:
            progress(f"    {name}: C (nfgen, CasADi{', hand-written' if hand else ''}) ...")
        rows = _c_rows(problem, peers, name, out, q, qd, z, images, hand, options, ops)
        if images is not None:
            if progress:
                progress(f"    {name}: OpenCV's IPPE ...")
            rows += _opencv_rows(py, name, out, images, options)
        if progress:
            progress(f"    {name}: Python ...")
        rows += _python_rows(peers["chart"], py, batch, name, q, qd, images, options, ops)
        if getattr(problem.spec.features, "tag", None) is not None and _have_cv2():
            if progress:
                progress(f"    {name}: pose from the detected tag against solvePnP ...")
            from nfgen.bench.pose_peers import pose_peer_rows
            rows += pose_peer_rows(path, py, name, out, min(options.images, 200), options.rounds, rng)
    return rows, name, codegen


def _have_cv2() -> bool:
    try:
        import cv2  # noqa: F401
    except ImportError:
        return False
    return True


def _images(py, n: int, rng) -> np.ndarray:
    """n images of poses drawn uniformly in the model space (5 % inside its faces), 0.3 px noise;
    for a distorted camera its raw pixels (what pose_from_image takes), through the lens."""
    out = []
    while len(out) < n:
        z = np.concatenate([rng.uniform(-0.95, 0.95, 5), [rng.uniform(-np.pi, np.pi)]])
        H = py.model_to_pose(z)
        if np.all(np.isfinite(H)):
            out.append(raw_image(py, py.pose_to_image(H)) + rng.normal(size=py.NY) * NOISE)
    return np.array(out)


def _hand_gradient(problem) -> str | None:
    ms, model = problem.spec.model_space, problem.model
    if model.kind != "box_torus":
        return None
    from nfgen.peers.hand_box_torus import hand_gradient_c

    n = len(model.z) - model.torus
    return hand_gradient_c("hand_model_nf_gradient", n, model.torus, ms.K, ms.kappa, model.z_goal)


def _row(spec, function, impl, times, ops=None) -> dict:
    times = np.asarray(times, dtype=float)
    return {"spec": spec, "function": function, "impl": impl, "ns_per_call": float(np.median(times)),
            "ns_min": float(times.min()), "ns_max": float(times.max()), "ops": ops}


def _c_rows(problem, peers, name, out, q, qd, z, images, hand, options, ops) -> list[dict]:
    import casadi as ca

    cg = ca.CodeGenerator("peer.c", {"with_header": True})
    for functions in peers.values():
        for f in functions:
            cg.add(f)
    cg.generate(str(out) + "/")
    source = c_program(name, problem.geometry.nq, len(problem.model.z), q, qd, z, images, hand, options, tuple(peers))
    (out / "bench.c").write_text(source)
    exe = out / "bench"
    cmd = ["gcc", *options.flags, "-std=gnu99", f"-I{out}", str(out / "bench.c"), str(out / f"{name}.c"),
           str(out / "peer.c"), "-o", str(exe), "-lm"]
    processes.run(cmd, check=True, capture_output=True, text=True)
    lines = processes.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines()
    times, agree = parse_c_output(lines)
    peer_ops = {(CASADI[kind][0], f.name()[len(CASADI[kind][1]) + 1:]): int(f.n_instructions())
                for kind, functions in peers.items() for f in functions}
    rows = []
    for (function, impl), t in times.items():
        row = _row(name, function, impl, t, ops.get(function) if impl == "nfgen-c" else peer_ops.get((impl, function)))
        if (function, impl) in agree:
            row["max_rel_difference"] = agree[(function, impl)]
        rows.append(row)
    return rows


def _opencv_rows(py, name, out, images, options) -> list[dict]:
    from nfgen.peers.opencv_peer import cpp_ippe_times, python_ippe_times

    body, A = np.array(py._BODY), np.array(py._A)
    D = None
    if hasattr(py, "undistort_points"):        # the peer undistorts the raw pixels itself
        if len(py._LENS_COEFFICIENTS) == 4:
            return []                          # solvePnP has no equidistant model
        D = np.array(py._LENS_COEFFICIENTS)
    times = cpp_ippe_times(out, body, A, images, options) if D is None else None
    if times is not None:
        return [_row(name, "pose_from_image", "opencv-ippe-cpp", times)]
    times = python_ippe_times(body, A, images, options, D)
    return [] if times is None else [_row(name, "pose_from_image", "opencv-ippe-python", times)]


def _python_rows(peers, py, batch, name, q, qd, images, options, ops) -> list[dict]:
    """The scalar module per call, the batched target per point, CasADi's Function per call and
    its map per point: the same points, rounds interleaved (the order rotating)."""
    peers = dict(zip(FUNCTIONS, peers))
    k = options.python_calls
    pts, rates = q[np.arange(k) % len(q)], qd[np.arange(k) % len(q)]
    big = q[np.arange(options.batch) % len(q)]
    big_rates = qd[np.arange(options.batch) % len(q)]
    rows = []
    for fn in FUNCTIONS:
        scalar = getattr(py, fn)
        stacked = getattr(batch, fn)
        peer = peers[fn]
        mapped = peer.map(options.batch)
        two = fn == "control"
        impls = {
            "nfgen-python": (lambda: [scalar(a, b) if two else scalar(a) for a, b in zip(pts, rates)], k),
            "nfgen-python-batch": (lambda: stacked(big, big_rates) if two else stacked(big), options.batch),
            "casadi-python-function": (lambda: [peer(a, b) for a, b in zip(pts, rates)], k),
            "casadi-python-map": (lambda: mapped(big.T, big_rates.T), options.batch),
        }
        rows += [_row(name, fn, impl, t, ops.get(fn) if impl.startswith("nfgen") else int(peer.n_instructions()))
                 for impl, t in _interleaved(impls, options.rounds).items()]
    if images is not None:
        few = images[: min(len(images), options.python_calls)]
        impls = {
            "nfgen-python": (lambda: [py.pose_from_image(y) for y in few], len(few)),
            "nfgen-python-batch": (lambda: batch.pose_from_image(images), len(images)),
        }
        rows += [_row(name, "pose_from_image", impl, t, ops.get("pose_from_image"))
                 for impl, t in _interleaved(impls, max(3, options.rounds // 3)).items()]
    return rows


def _interleaved(impls: dict, rounds: int) -> dict[str, list[float]]:
    """ns per call of each (callable, calls) over ``rounds`` rounds, the order rotating."""
    names = list(impls)
    times = {n: [] for n in names}
    for fn, _ in impls.values():
        fn()                                   # warm: imports, caches, first-call costs
    for r in range(rounds):
        for i in range(len(names)):
            n = names[(i + r) % len(names)]
            fn, calls = impls[n]
            times[n].append(timeit.timeit(fn, number=1) / calls * 1e9)
    return times
