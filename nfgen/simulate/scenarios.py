"""The named experiments of `nfgen simulate --scenario`:

- ``figure-1``: Figure 1 from one start of the free body (specs/spatial.yaml): nf converges,
  ibvs (3) fails by self-occlusion, potential-4 (4) does not converge;
- ``optical-axis-rotation``: pure rotations about the optical axis at the goal depth, 90-180
  degrees both ways, each law's outcome and the camera's retreat along its axis;
- ``table-1``: the Buehler arm on the second-order plant (Section 5.2): 8 goals x 40 near-edge
  starts flung at the edge with tuned gains, 4 goals x 8 more aggressive starts with detuned gains;
- ``table-2``: the position command of Section 5.3 with 0.3 px noise and 30 iterations, 4 goals
  x 50 starts.

Each returns a report of the sweep's schema (docs/simulate.md) with ``scenario`` and ``table``
added, the per-trial records tagged with their ``run``.
"""

from __future__ import annotations

import re
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from nfgen.errors import UsageError

SCENARIOS = ("figure-1", "optical-axis-rotation", "table-1", "table-2")
#: table-1's detuned runs: the gains' factor (--detune) and the start energy factor (--kinetic),
#: eta0 = Kp phi + K Kp (1 - phi), above E for K > 1.
DETUNED_GAINS, DETUNED_KINETIC = 0.25, 3.0

#: Figure 1's start for specs/spatial.yaml, trial 183 of `nfgen simulate specs/spatial.yaml
#: --controller potential-4 --trials 400 --seed 21 --t-end 150` (one of the three that stall):
#: nf converges; ibvs, with the constant goal depth of classic IBVS, turns the plate edge-on to
#: the camera (a self-occlusion); potential-4 settles in the spurious minimum at the planar
#: pose ambiguity's second pose, 0.76 px from the goal image but its attitude 21 degrees from the goal's.
FIGURE_1_START = [0.01246990817557408, -0.05647622388369539, 1.3555830073493136,
                  -0.5997643674292843, -0.1721820437578483, 0.6236491049981348]

#: The paper's Table 1 (Buehler arm): goal, successes, trials, joint path mean (dev), pixel path mean (dev), tuned.
PAPER_TABLE_1 = [(1, 40, 40, 1.75, 0.12, 1.63, 0.19, True), (2, 40, 40, 2.38, 0.34, 1.85, 0.35, True),
                 (3, 36, 40, 2.02, 0.87, 1.65, 0.22, True), (4, 40, 40, 2.07, 0.36, 1.94, 0.50, True),
                 (5, 40, 40, 1.79, 0.36, 1.64, 0.23, True), (6, 37, 40, 2.15, 0.41, 2.00, 0.62, True),
                 (7, 36, 40, 1.96, 0.85, 1.63, 0.19, True), (8, 40, 40, 2.05, 0.65, 2.02, 0.75, True),
                 (1, 6, 8, 3.01, 1.93, 3.59, 1.94, False), (2, 6, 8, 1.64, 0.40, 2.41, 0.53, False),
                 (3, 5, 8, 2.54, 1.86, 3.91, 2.40, False), (4, 7, 8, 2.97, 0.46, 3.30, 0.65, False)]
#: The paper's Table 2 (RTX arm): goal, successes, trials, joint path mean (dev), pixel path mean (dev).
PAPER_TABLE_2 = [(1, 49, 51, 1.35, 0.39, 1.33, 0.49), (2, 47, 47, 1.36, 0.29, 1.27, 0.37),
                 (3, 55, 57, 1.32, 0.23, 1.27, 0.32), (4, 47, 48, 1.42, 0.36, 1.32, 0.25)]


def _fail(name: str, problem: str, fix: str):
    raise UsageError(f"error: --scenario {name}: {problem}\n    fix: {fix}")


def check(name: str, path) -> None:
    """Refuse a spec the scenario does not apply to (exit 2)."""
    import yaml
    try:
        spec = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError):
        return                                   # the spec's own loader reports it
    if not isinstance(spec, dict):
        return
    kind = (spec.get("configuration") or {}).get("kind")
    feats = (spec.get("features") or {}).get("kind")
    if name in ("figure-1", "optical-axis-rotation") and not (kind == "se3" and feats == "coplanar_points"):
        _fail(name, f"needs a free body with coplanar points (`se3`, as specs/spatial.yaml); {path} is `{kind}`",
              f"nfgen simulate specs/spatial.yaml --scenario {name}")
    if name == "table-1" and not (kind == "chain" and "dynamics" in spec):
        _fail(name, f"needs an arm with `dynamics:` (as specs/buehler.yaml); {path} is `{kind}`"
              + ("" if "dynamics" in spec else " without dynamics"), "nfgen simulate specs/buehler.yaml --scenario table-1")
    if name == "table-2" and feats != "coplanar_points":
        _fail(name, f"needs coplanar points and c^-1 for the position command (as specs/puma560.yaml); {path} has "
              f"{feats} features", "nfgen simulate specs/puma560.yaml --scenario table-2")


#: The command-line options each scenario reads; any other one given is refused (issue 35: a
#: scenario used to ignore --kinetic and --starts silently).  table-1's --kinetic is the start
#: energy factor of its detuned runs (3 by default: eta0 = Kp phi + 3 Kp (1 - phi)), --starts
#: its start set (near-edge by default); table-2's --starts its start set (mixed by default).
SCENARIO_OPTIONS = {
    "figure-1": ("--controller", "--ibvs-depth", "--t-end"),
    "optical-axis-rotation": ("--controller", "--ibvs-depth", "--t-end", "--workers", "--scheduler"),
    "table-1": ("--controller", "--trials", "--seed", "--t-end", "--detune", "--kinetic", "--starts", "--torque-limit",
                "--ibvs-depth", "--workers", "--scheduler"),
    "table-2": ("--controller", "--trials", "--seed", "--t-end", "--noise", "--starts", "--ibvs-depth", "--workers",
                "--scheduler"),
}


def check_options(name: str, args, plant_given: bool) -> None:
    """Refuse (exit 2) an option the scenario does not read, rather than ignore it."""
    given = {"--plant": plant_given, "--trials": args.trials is not None, "--starts": args.starts is not None,
             "--noise": args.noise > 0, "--kinetic": args.kinetic is not None, "--detune": args.detune is not None,
             "--torque-limit": args.torque_limit is not None, "--t-end": args.t_end is not None,
             "--ibvs-depth": args.ibvs_depth is not None, "--seed": args.seed != 0,
             "--workers": args.workers != 1, "--scheduler": bool(args.scheduler),
             "--controller": bool(args.controller)}
    for option, on in given.items():
        if on and option not in SCENARIO_OPTIONS[name]:
            _fail(name, f"{option} has no meaning here: the scenario sets it itself"
                  + (" (its plant)" if option == "--plant" else ""),
                  f"leave {option} out (the scenario reads {', '.join(SCENARIO_OPTIONS[name])})")


def run(name, path, spec_data, files, o, args):
    return {"figure-1": figure_1, "optical-axis-rotation": optical_axis_rotation,
            "table-1": table_1, "table-2": table_2}[name](path, spec_data, files, o, args)


def _merge(name: str, parts: list[tuple[str, dict]], table: list[dict]) -> dict:
    """One report from several runs: counts summed, records tagged with their run."""
    first = parts[0][1]
    out = {k: v for k, v in first.items() if k != "controllers"}
    out.update({"scenario": name, "trials": sum(r["trials"] for _, r in parts), "runs": [], "controllers": {},
                "table": table})
    for label, rep in parts:
        out["runs"].append({"run": label, "spec_file": rep["spec_file"], "trials": rep["trials"],
                            "gain_scale": rep["gain_scale"], "limits": rep["limits"]})
        for law, c in rep["controllers"].items():
            agg = out["controllers"].setdefault(law, {"trials": 0, "succeeded": 0, "visibility_lost": 0, "stalled": 0,
                                                      "timeout": 0, "diverged": 0, "per_trial": []})
            for key in ("trials", "succeeded", "visibility_lost", "stalled", "timeout", "diverged"):
                agg[key] += c[key]
            agg["per_trial"].extend({**t, "run": label} for t in c["per_trial"])
    return out


# -- Figure 1 and the optical axis -------------------------------------------------------------


def figure_1(path, spec_data, files, o, args):
    from nfgen.simulate import plots
    from nfgen.simulate.problem import load_problem
    from nfgen.simulate.runner import run as sweep

    problem = load_problem(spec_data, files)
    if not problem.batch.in_domain(np.array([FIGURE_1_START]))[0]:
        _fail("figure-1", f"Figure 1's start {FIGURE_1_START} is outside D of {path}",
              "use specs/spatial.yaml, or run a sweep: nfgen simulate SPEC --controller nf --controller ibvs ...")
    o = replace(o, plant="first", controllers=("nf", "ibvs", "potential-4"), q0=[FIGURE_1_START], keep_traces=1,
                ibvs_depth=args.ibvs_depth or "goal")
    report, traces = sweep(spec_data, files, o, workers=1)
    lines = ["Figure 1 from one start q0 = " + ", ".join(f"{x:.3f}" for x in FIGURE_1_START)
             + f" (ibvs with the {'constant goal' if o.ibvs_depth == 'goal' else 'true'} depth)"]
    table = []
    paper = {"nf": "converges (top)", "ibvs": "self-occlusion (middle)", "potential-4": "spurious minimum (bottom)"}
    for law, c in report["controllers"].items():
        t = c["per_trial"][0]
        what = t["outcome"] + (f" ({'self-occlusion' if t['lost_by'] == 'facing' else t['lost_by']})" if t["lost_by"] else "")
        lines.append(f"  {law:12} {what:32} at t = {t['time']:.1f} s   final error {t['final_pixel_error']:.1f} px   "
                     f"paper: {paper[law]}")
        table.append({"controller": law, "outcome": t["outcome"], "lost_by": t["lost_by"], "time": t["time"],
                      "final_pixel_error": t["final_pixel_error"], "paper": paper[law]})
    report = _merge("figure-1", [("figure-1", report)], table)
    fig, axes = plots._figure(3, 1, figsize=(5.2, 11))
    for ax, law in zip(axes, ("nf", "ibvs", "potential-4")):
        t = report["controllers"][law]["per_trial"][0]
        plots.image_panel(ax, problem, traces[law], f"{law}: {t['outcome']}" + (
            " (self-occlusion)" if t["lost_by"] == "facing" else f" ({t['lost_by']})" if t["lost_by"] else ""))
    fig.tight_layout()
    return report, traces, "\n".join(lines), {"figure-1.png": plots._png(fig)}, problem


def rotated_starts(problem, degrees) -> np.ndarray:
    """The goal pose turned about the camera's optical axis by each angle (its depth unchanged),
    in the chart's coordinates (31)."""
    from nfgen.simulate.truth import chart_coordinates
    R, T = problem.truth.pose(problem.q_goal[None])
    out = []
    for a in np.radians(degrees):
        c, s = np.cos(a), np.sin(a)
        Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        out.append(chart_coordinates((Rz @ R[0])[None], (Rz @ T[0])[None])[0])
    return np.array(out)


OPTICAL_AXIS_DEGREES = [90, 120, 150, 160, 170, 175, 179, 180, -90, -120, -150, -160, -170, -175, -179]


def optical_axis_rotation(path, spec_data, files, o, args):
    from nfgen.simulate import plots
    from nfgen.simulate.problem import load_problem
    from nfgen.simulate.runner import run as sweep

    problem = load_problem(spec_data, files)
    q0 = rotated_starts(problem, OPTICAL_AXIS_DEGREES)
    inside = problem.batch.in_domain(q0)
    o = replace(o, plant="first", controllers=tuple(args.controller or ("nf", "ibvs", "potential-4")),
                q0=q0.tolist(), keep_traces=0)
    report, traces = sweep(spec_data, files, o, workers=args.workers, scheduler=args.scheduler)
    laws = list(report["controllers"])
    lines = [f"Rotations about the optical axis at the goal depth ({spec_data['name']}; retreat = largest increase "
             f"of the points' mean depth, m)",
             f"{'angle':>6} {'in D':>5} " + " ".join(f"{law + ' outcome':>24} {'retreat':>8}" for law in laws)]
    table = []
    for i, deg in enumerate(OPTICAL_AXIS_DEGREES):
        row = {"degrees": deg, "in_D": bool(inside[i])}
        cells = []
        for law in laws:
            t = report["controllers"][law]["per_trial"][i]
            what = t["outcome"] + (f" ({t['lost_by']})" if t["lost_by"] else "")
            row[law] = {"outcome": t["outcome"], "lost_by": t["lost_by"], "max_retreat": t["max_retreat"]}
            cells.append(f"{what:>24} {t['max_retreat']:>8.3f}")
        table.append(row)
        lines.append(f"{deg:>6} {'yes' if inside[i] else 'no':>5} " + " ".join(cells))
    report = _merge("optical-axis-rotation", [("optical-axis-rotation", report)], table)
    fig, ax = plots._figure(figsize=(6.5, 3.8))
    pos = [i for i, d in enumerate(OPTICAL_AXIS_DEGREES) if d > 0]
    for law in laws:
        ax.plot([OPTICAL_AXIS_DEGREES[i] for i in pos],
                [report["controllers"][law]["per_trial"][i]["max_retreat"] for i in pos], "o-", label=f"{law} (+)")
        ax.plot([-OPTICAL_AXIS_DEGREES[i] for i in range(len(OPTICAL_AXIS_DEGREES)) if OPTICAL_AXIS_DEGREES[i] < 0],
                [report["controllers"][law]["per_trial"][i]["max_retreat"] for i in range(len(OPTICAL_AXIS_DEGREES))
                 if OPTICAL_AXIS_DEGREES[i] < 0], "x--", label=f"{law} (-)")
    ax.set_xlabel("rotation about the optical axis [deg]")
    ax.set_yscale("symlog", linthresh=0.01)
    ax.set_ylabel("largest retreat along the axis [m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return report, traces, "\n".join(lines), {"optical-axis-rotation.png": plots._png(fig)}, problem


# -- Tables 1 and 2: several goals ----------------------------------------------------------------


def _with_goal(text: str, goal) -> str:
    """The spec's YAML with its goal replaced (the `goal:` section's `q:` line)."""
    new, n = re.subn(r"(^goal:\s*\n(?:[ \t]+#.*\n)*[ \t]+q:[ \t]*)\[[^\]]*\]",
                     lambda m: m.group(1) + "[" + ", ".join(repr(float(x)) for x in goal) + "]", text, count=1, flags=re.M)
    if n != 1:
        raise UsageError("error: goal: the scenario could not find the spec's `goal:` / `q: [...]` lines to vary\n"
                         "    fix: write the goal as `goal:` followed by an indented `q: [...]` line")
    return new


def _goals(problem, n: int, seed: int) -> list:
    """n goals: the spec's own, then configurations drawn uniformly in D with phi < 0.5 (away
    from the edge, as the paper chose goals spanning the workspace)."""
    from nfgen.simulate import starts
    rng = np.random.default_rng(seed + 1000)
    q = starts.uniform(problem, 40 * n, rng)
    q = q[problem.batch.nf(q) < 0.5]
    goals = [problem.q_goal]
    for qi in q:
        if len(goals) == n:
            break
        if min(np.linalg.norm(problem.wrap(qi - g)) for g in goals) > 0.3:
            goals.append(qi)
    return goals


def _variants(path, spec_data, files, goals, workers):
    """(spec_data, files) of the spec with each goal, generated side by side."""
    from nfgen.simulate.problem import generate_controller
    tmp = Path(tempfile.mkdtemp(prefix="nfgen-goals-"))
    paths = []
    for i, g in enumerate(goals):
        if i == 0:
            paths.append(None)
            continue
        p = tmp / f"goal{i}" / Path(path).name
        p.parent.mkdir()
        p.write_text(_with_goal(spec_data["text"], g))
        paths.append(p)
    out = [(spec_data, files)] + [None] * (len(goals) - 1)
    todo = [(i, p) for i, p in enumerate(paths) if p is not None]
    if workers > 1 and todo:
        from nfgen.processes import stop, worker_pool
        pool = worker_pool(workers)
        try:
            for (i, _), res in zip(todo, pool.map(generate_controller, [str(p) for _, p in todo])):
                out[i] = res
        finally:
            stop(pool)
    else:
        for i, p in todo:
            out[i] = generate_controller(str(p))
    for i, (data, _) in enumerate(out[1:], 1):
        data["path"] = f"{path} (goal {i + 1})"         # not the temporary file: the report stays reproducible
    return out


def _stats(recs, space):
    v = [t["path_ratio"][space] for t in recs if t["outcome"] == "success" and t["path_ratio"][space] is not None]
    return (float(np.mean(v)), float(np.std(v))) if v else (None, None)


def _fmt(mean, dev):
    return "-" if mean is None else f"{mean:.2f} ({dev:.2f})"


def table_1(path, spec_data, files, o, args):
    from nfgen.simulate.problem import load_problem
    from nfgen.simulate.runner import run as sweep

    problem = load_problem(spec_data, files, plant=True)
    per_goal = args.trials or 40
    detuned_trials = max(1, per_goal // 5)
    goals = _goals(problem, 8, o.seed)
    variants = _variants(path, spec_data, files, goals, args.workers)
    parts, table = [], []
    lines = [f"Table 1 analogue: {spec_data['name']}, second order, t_end {o.t_end or 6.0:g} s "
             f"(tuned: {per_goal} {args.starts or 'near-edge'} starts per goal flung at the edge, eta0 = Kp (phi + 0.5 "
             f"(1 - phi)); detuned: gains x{args.detune or DETUNED_GAINS:g}, {detuned_trials} starts, "
             f"eta0 = Kp (phi + {DETUNED_KINETIC if args.kinetic is None else args.kinetic:g} (1 - phi)))",
             f"{'goal':>4} {'tuned':>6} {'nf success':>11} {'joint path':>13} {'pixel path':>13} {'lost':>5}   "
             f"{'paper success':>13} {'joint path':>13} {'pixel path':>13}"]
    laws = tuple(args.controller or ("nf",))
    runs = [(i, True, per_goal, (1.0, 1.0), 0.5) for i in range(len(goals))]
    scale = args.detune or DETUNED_GAINS
    runs += [(i, False, detuned_trials, (scale, scale), DETUNED_KINETIC if args.kinetic is None else args.kinetic)
             for i in range(min(4, len(goals)))]
    for k, (i, tuned, n, gains, kinetic) in enumerate(runs):
        sd, fs = variants[i]
        oo = replace(o, plant="second", controllers=laws, trials=n, seed=o.seed + k, starts=args.starts or "near-edge",
                     gain_scale=gains, kinetic=kinetic, t_end=o.t_end or 6.0, keep_traces=2 if k in (0, len(goals)) else 0)
        rep, _ = sweep(sd, fs, oo, workers=args.workers, scheduler=args.scheduler)
        label = f"goal {i + 1} {'tuned' if tuned else 'detuned'}"
        parts.append((label, rep))
        c = rep["controllers"]["nf" if "nf" in rep["controllers"] else laws[0]]
        jm, js = _stats(c["per_trial"], "joint")
        pm, ps = _stats(c["per_trial"], "pixel")
        paper = next(r for r in PAPER_TABLE_1 if r[0] == i + 1 and r[7] == tuned)
        row = {"goal": i + 1, "goal_q": [float(x) for x in goals[i]], "tuned": tuned, "succeeded": c["succeeded"],
               "trials": c["trials"], "visibility_lost": c["visibility_lost"], "joint_path": [jm, js],
               "pixel_path": [pm, ps], "paper": {"succeeded": paper[1], "trials": paper[2],
                                                 "joint_path": list(paper[3:5]), "pixel_path": list(paper[5:7])}}
        table.append(row)
        lines.append(f"{i + 1:>4} {'yes' if tuned else 'no':>6} {c['succeeded']:>5}/{c['trials']:<5} {_fmt(jm, js):>13} "
                     f"{_fmt(pm, ps):>13} {c['visibility_lost']:>5}   {paper[1]:>7}/{paper[2]:<5} "
                     f"{_fmt(paper[3], paper[4]):>13} {_fmt(paper[5], paper[6]):>13}")
    report = _merge("table-1", parts, table)
    return report, {}, "\n".join(lines), _table_figure(report, "Table 1 analogue"), problem


def table_1_detuned_curve(path, spec_data, files, o, factors, trials: int = 8, workers: int = 1) -> list[dict]:
    """Table 1's detuned case (the first 4 goals x ``trials`` near-edge starts, gains x 0.25) at each
    start energy factor K of ``factors`` (eta0 = Kp phi + K Kp (1 - phi)): the count of trials
    that arrived, lost a feature or timed out, per factor (issue 35: the paper's 8 of 32 lost lies
    on this curve; the scenario's own run uses K = 3)."""
    from nfgen.simulate.problem import load_problem
    from nfgen.simulate.runner import run as sweep

    problem = load_problem(spec_data, files, plant=True)
    every = _goals(problem, 8, o.seed)             # the scenario's goals; its detuned runs take the first 4
    variants = _variants(path, spec_data, files, every[:4], workers)
    rows = []
    for factor in factors:
        counts = {"kinetic": float(factor), "trials": 0, "succeeded": 0, "visibility_lost": 0, "timeout": 0,
                  "other": 0}
        for i, (sd, fs) in enumerate(variants):
            oo = replace(o, plant="second", controllers=("nf",), trials=trials, seed=o.seed + len(every) + i,
                         starts="near-edge", gain_scale=(DETUNED_GAINS, DETUNED_GAINS),
                         kinetic=float(factor), t_end=o.t_end or 6.0, keep_traces=0)
            rep, _ = sweep(sd, fs, oo, workers=workers)
            c = rep["controllers"]["nf"]
            counts["trials"] += c["trials"]
            counts["succeeded"] += c["succeeded"]
            counts["visibility_lost"] += c["visibility_lost"]
            counts["timeout"] += c["timeout"]
            counts["other"] += c["stalled"] + c["diverged"]
        rows.append(counts)
    return rows


def table_2(path, spec_data, files, o, args):
    from nfgen.simulate.problem import load_problem
    from nfgen.simulate.runner import run as sweep

    problem = load_problem(spec_data, files)
    per_goal = args.trials or 50
    goals = _goals(problem, 4, o.seed)
    variants = _variants(path, spec_data, files, goals, args.workers)
    noise = args.noise if args.noise else 0.3
    laws = tuple(args.controller or ("nf",))
    parts, table = [], []
    lines = [f"Table 2 analogue: {spec_data['name']}, position command, {noise:g} px noise, "
             f"{int(o.t_end or 30)} iterations, {per_goal} starts per goal (half near the edge of D)",
             f"{'goal':>4} {'nf success':>11} {'joint path':>13} {'cart. path':>13} {'pixel path':>13} "
             f"{'settle':>7} {'RMS px':>7}   {'paper success':>13} {'joint path':>13} {'pixel path':>13}"]
    for i, (sd, fs) in enumerate(variants):
        oo = replace(o, plant="position", controllers=laws, trials=per_goal, seed=o.seed + i, starts=args.starts or "mixed",
                     noise=noise, t_end=o.t_end or 30, keep_traces=4 if i == 0 else 0)
        rep, _ = sweep(sd, fs, oo, workers=args.workers, scheduler=args.scheduler)
        parts.append((f"goal {i + 1}", rep))
        c = rep["controllers"]["nf" if "nf" in rep["controllers"] else laws[0]]
        ok = [t for t in c["per_trial"] if t["outcome"] == "success"]
        jm, js = _stats(c["per_trial"], "joint")
        cm, cs = _stats(c["per_trial"], "cartesian")
        pm, ps = _stats(c["per_trial"], "pixel")
        settle = float(np.mean([t["settling_time"] for t in ok])) if ok else None
        rms = float(np.mean([t["final_pixel_error"] for t in ok])) if ok else None
        paper = PAPER_TABLE_2[i]
        table.append({"goal": i + 1, "goal_q": [float(x) for x in goals[i]], "succeeded": c["succeeded"],
                      "trials": c["trials"], "joint_path": [jm, js], "cartesian_path": [cm, cs], "pixel_path": [pm, ps],
                      "settling_iterations": settle, "final_rms_px": rms,
                      "paper": {"succeeded": paper[1], "trials": paper[2], "joint_path": list(paper[3:5]),
                                "pixel_path": list(paper[5:7])}})
        lines.append(f"{i + 1:>4} {c['succeeded']:>5}/{c['trials']:<5} {_fmt(jm, js):>13} {_fmt(cm, cs):>13} "
                     f"{_fmt(pm, ps):>13} {settle if settle is None else round(settle, 1)!s:>7} "
                     f"{rms if rms is None else round(rms, 2)!s:>7}   {paper[1]:>7}/{paper[2]:<5} "
                     f"{_fmt(paper[3], paper[4]):>13} {_fmt(paper[5], paper[6]):>13}")
    report = _merge("table-2", parts, table)
    return report, {}, "\n".join(lines), _table_figure(report, "Table 2 analogue"), problem


def _table_figure(report, title) -> dict[str, bytes]:
    """Success rates and path ratios per goal, nfgen's beside the paper's."""
    from nfgen.simulate import plots
    rows = report["table"]
    fig, axes = plots._figure(1, 2, figsize=(11, 3.6))
    x = np.arange(len(rows))
    labels = [f"{r['goal']}{'' if r.get('tuned', True) else 'd'}" for r in rows]
    axes[0].bar(x - 0.2, [r["succeeded"] / r["trials"] for r in rows], 0.4, label="nfgen")
    axes[0].bar(x + 0.2, [r["paper"]["succeeded"] / r["paper"]["trials"] for r in rows], 0.4, label="paper")
    axes[0].set_ylabel("success rate")
    axes[0].set_ylim(0, 1.05)
    for ax in axes:
        ax.set_xticks(x, labels)
        ax.set_xlabel("goal ('d': detuned)" if any(not r.get("tuned", True) for r in rows) else "goal")
    for k, (space, marker) in enumerate((("joint_path", "o"), ("pixel_path", "s"))):
        m = [r[space][0] if r[space][0] is not None else np.nan for r in rows]
        d = [r[space][1] if r[space][1] is not None else 0 for r in rows]
        axes[1].errorbar(x - 0.15 + 0.1 * k, m, d, fmt=marker, label=f"nfgen {space.split('_')[0]}")
        axes[1].errorbar(x + 0.05 + 0.1 * k, [r["paper"][space][0] for r in rows], [r["paper"][space][1] for r in rows],
                         fmt=marker, mfc="none", label=f"paper {space.split('_')[0]}")
    axes[1].set_ylabel("path / straight line")
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=7, ncol=2)
    fig.suptitle(f"{title}: {report['spec']}")
    fig.tight_layout()
    return {f"{report['scenario']}.png": plots._png(fig)}
