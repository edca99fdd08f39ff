"""A sweep: the same starts for every controller, split into chunks that run in this process,
in local worker processes (`workers`) or on a Dask distributed cluster (`scheduler`), and
gathered into the report of docs/simulate.md.  Each chunk carries the spec and the text of its
generated modules, so a worker needs nothing but nfgen installed."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from nfgen.simulate import engine, starts as start_sets
from nfgen.simulate.laws import make_law
from nfgen.simulate.problem import load_problem

PLANTS = ("first", "position", "second")
#: Arrival's pixel tolerance of `nfgen simulate --render` (see `limits`).
RENDER_PIXEL_TOL = 2.0
OUTCOMES = ("success", "visibility_lost", "stalled", "timeout", "diverged")


@dataclass
class Options:
    plant: str = "first"
    controllers: tuple = ("nf",)
    trials: int = 20
    seed: int = 0
    starts: str = "mixed"              # uniform, near-edge or mixed
    noise: float = 0.0                 # pixels, position command
    t_end: float | None = None         # default: 30 / rate (first and second order, at least 20 s), 30 iterations
    pixel_tol: float | None = None     # default: 0.5 px, or 1e-3 image units for the 1-D camera
    kinetic: float = 0.5               # second order: eta0 = Kp phi + kinetic Kp (1 - phi)
    gain_scale: tuple = (1.0, 1.0)     # (Kp, Kd) factors: "detuned" gains
    torque_limit: list | None = None   # |u_i| <= this, second order
    ibvs_depth: str = "true"           # true or goal (the constant goal depth Z*)
    keep_traces: int = 4               # trials per controller whose histories are kept (plots)
    chunk: int = 0                     # trials per task (default: trials / (2 workers))
    q0: list | None = None             # explicit starts (scenarios), overriding the draw
    qdot0: list | None = None
    render: dict | None = None         # {blur, noise}: the detector in the loop (`rendering`), position command


def limits(problem, o: Options) -> engine.Limits:
    if o.t_end is not None:
        t_end = o.t_end
    else:
        t_end = {"first": 30.0 / problem.rate, "position": 30,
                 "second": max(20.0, 30.0 / problem.second_order_rate(*o.gain_scale)) if problem.plant else 20.0}[o.plant]
    # arrived within 0.5 px (1e-3 image units for the 1-D camera); with the detector in the loop within
    # RENDER_PIXEL_TOL: its corners err by ~0.3 px RMS, ~1 px at worst, with a bias that moves with the
    # pose, and the position command settles where the measured image, not the true one, is at its goal
    tol = o.pixel_tol if o.pixel_tol is not None else (1e-3 if problem.truth.kind == "se2" else
                                                       RENDER_PIXEL_TOL if o.render else 0.5)
    h_max = min(0.5 / problem.fastest, t_end / 200)
    tau = None if o.torque_limit is None else np.broadcast_to(np.array(o.torque_limit, dtype=float), problem.q_goal.shape)
    if o.plant == "second" and problem.plant is not None:
        h_max = min(1.0, 0.1 / problem.second_order_rate(*o.gain_scale))   # solve_ivp's max_step
    return engine.Limits(t_end=t_end, pixel_tol=tol, h_max=h_max, torque_limit=tau)


def draw_starts(problem, o: Options):
    """(q0, qdot0 or None, start-set names, (eta0, in E) per start or None)."""
    if o.q0 is not None:
        q0 = np.atleast_2d(np.array(o.q0, dtype=float))
        names = ["given"] * len(q0)
    else:
        q0, names = start_sets.draw(problem, o.trials, o.seed, o.starts)
    if o.plant != "second":
        return q0, None, names, None
    if o.qdot0 is not None:
        qd = np.atleast_2d(np.array(o.qdot0, dtype=float))
        kp = problem.Kp * o.gain_scale[0]
        etas = []
        for q, v in zip(q0, qd):
            eta = kp * float(problem.py.nf(q)) + 0.5 * float(v @ problem.plant.mass_matrix(q) @ v)
            etas.append((eta, bool(eta < kp)))
        return q0, qd, names, etas
    qd, etas = start_sets.velocities(problem, q0, o.kinetic, problem.Kp * o.gain_scale[0])
    return q0, qd, names, etas


def run_chunk(spec_data: dict, files: dict, o: Options, law_name: str, q0, qdot0, first: int, progress=None) -> dict:
    """One task: the trials (rows of q0) of one controller.  Returns records and kept traces;
    ``progress(k)`` (in this process only) hears of every k trials that end."""
    problem = load_problem(spec_data, files, plant=o.plant == "second")
    law = make_law(law_name, problem, tuple(o.gain_scale), o.ibvs_depth)
    lim = limits(problem, o)
    lim.keep_traces = o.keep_traces
    q0 = np.array(q0, dtype=float)
    if o.plant == "first":
        mon = engine.first_order(problem, law, q0, lim, progress)
    elif o.plant == "position":
        seeds = [[o.seed, first + i] for i in range(len(q0))]      # trial i's noise: the same for every law
        camera = None
        if o.render is not None:
            from nfgen.simulate.rendering import RenderedCamera
            camera = RenderedCamera(problem.truth, problem.truth.spec["features"], **o.render)
        mon = engine.position(problem, law, q0, lim, o.noise, seeds, progress, camera)
    else:
        mon = engine.second_order(problem, law, q0, np.array(qdot0, dtype=float), lim, progress)
    recs = mon.records()
    traces = [tr.trace for tr in mon.tracks if tr.trace is not None]
    if mon.detector is not None:
        for i, tr in enumerate(traces):
            tr["frames"] = mon.detector[i].kept
    return {"records": recs, "traces": traces}


def _executor(workers: int, scheduler: str | None):
    """A submit/result interface: Dask's Client for a scheduler address (or 'local' for a
    LocalCluster), a process pool for workers > 1, else this process."""
    if scheduler:
        from distributed import Client, LocalCluster
        if scheduler == "local":
            cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, host="127.0.0.1",
                                   dashboard_address=None, processes=True)
            client = Client(cluster)
            return client, lambda: (client.close(), cluster.close())
        client = Client(scheduler)
        return client, client.close
    if workers > 1:
        from nfgen.processes import stop, worker_pool
        pool = worker_pool(workers)
        return pool, lambda: stop(pool)
    return None, lambda: None


def run(spec_data: dict, files: dict, o: Options, workers: int = 1, scheduler: str | None = None,
        progress=None) -> dict:
    """The report of a sweep (docs/simulate.md): every controller on the same starts."""
    problem = load_problem(spec_data, files, plant=o.plant == "second")
    q0, qdot0, names, etas = draw_starts(problem, o)
    n = len(q0)
    if o.chunk:
        chunk = o.chunk
    elif workers > 1 or scheduler:
        chunk = max(1, -(-n // (2 * workers)))          # two tasks per worker, for balance
    else:
        chunk = n
    tasks = []
    for law in o.controllers:
        for a in range(0, n, chunk):
            b = min(n, a + chunk)
            oc = Options(**{**asdict(o), "keep_traces": max(0, o.keep_traces - a)})
            tasks.append((law, a, (spec_data, files, oc, law, q0[a:b].tolist(),
                                   None if qdot0 is None else qdot0[a:b].tolist(), a)))
    pool, close = _executor(workers, scheduler)
    results = {}
    try:
        if pool is None:
            for law, a, args in tasks:
                results[(law, a)] = run_chunk(*args, progress=progress)
        else:
            futures = {pool.submit(run_chunk, *args): (law, a) for law, a, args in tasks}
            pending = dict(futures)
            if scheduler:
                from distributed import as_completed
            else:
                from concurrent.futures import as_completed
            for fut in as_completed(list(futures)):
                key = pending[fut]
                results[key] = fut.result()
                if progress:
                    progress(len(results[key]["records"]))
    finally:
        close()
    report = {"spec": spec_data["name"], "spec_file": spec_data["path"], "plant": o.plant, "seed": o.seed,
              "trials": n, "starts": o.starts if o.q0 is None else "given", "noise_px": o.noise,
              **({"render": o.render} if o.render else {}),
              "limits": _limits_json(limits(problem, o)), "gain_scale": list(o.gain_scale),
              "ibvs_depth": o.ibvs_depth, "controllers": {}}
    traces = {}
    for law in o.controllers:
        recs, kept = [], []
        for a in range(0, n, chunk):
            part = results[(law, a)]
            for r in part["records"]:
                r["trial"] += a
                r["start_set"] = names[r["trial"]]
                if etas is not None:
                    r["eta0"], r["in_E"] = etas[r["trial"]]
                recs.append(r)
            kept.extend(part["traces"])
        counts = {k: sum(r["outcome"] == k for r in recs) for k in OUTCOMES}
        report["controllers"][law] = {"trials": n, "succeeded": counts["success"],
                                      "visibility_lost": counts["visibility_lost"], "stalled": counts["stalled"],
                                      "timeout": counts["timeout"], "diverged": counts["diverged"], "per_trial": recs}
        traces[law] = kept
    return report, traces


def _limits_json(lim: engine.Limits) -> dict:
    return {"t_end": lim.t_end, "pixel_tol": lim.pixel_tol, "pose_tol": lim.pose_tol,
            "torque_limit": None if lim.torque_limit is None else list(map(float, lim.torque_limit))}
