"""The `nfgen simulate` command: checks its arguments and the spec, runs the sweep or the
scenario, prints the summary, writes the report and the figures."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from nfgen import __version__
from nfgen.errors import UsageError


def _fail(option: str, problem: str, fix: str):
    raise UsageError(f"error: {option}: {problem}\n    fix: {fix}")


def _needs(module: str, extra: str, what: str):
    try:
        __import__(module)
    except ImportError:
        _fail(what, f"needs the Python package `{module}`", f"python -m pip install -e '.[{extra}]'")


def applicable(spec: dict) -> tuple[str, ...]:
    """The laws that apply to a spec: potential-4 needs coplanar points."""
    laws = ["nf", "ibvs"]
    if spec["features"]["kind"] in ("coplanar_points", "tag"):
        laws.append("potential-4")
    return tuple(laws)


def check(args, spec_data: dict) -> None:
    """Refuse (exit 2) what cannot run, before anything runs."""
    import yaml

    from nfgen.simulate.laws import LAWS
    spec = yaml.safe_load(spec_data["text"])
    name = spec_data["path"]
    if spec["configuration"]["kind"] == "joint_space":
        _fail(name, "a `joint_space` spec has no camera, so there is no image loop to simulate",
              "simulate a spec with `camera:` and `features:` (se2, se3 or chain)")
    for law in args.controller or ():
        if law not in LAWS:
            _fail("--controller", f"unknown controller {law!r}", f"use one of {', '.join(LAWS)}")
        if law not in applicable(spec):
            _fail("--controller", f"{law} (eq. (4)) needs coplanar points; {name} has {spec['features']['kind']} features",
                  f"use {' or '.join(applicable(spec))}")
    check_numbers(args)
    if not args.scenario:
        check_meaning(args)
    if args.plant == "second":
        if "dynamics" not in spec:
            _fail("--plant second", f"{name} has no `dynamics:` section, so there is no plant (11) to integrate",
                  "add the spec's inertial parameters (docs/spec.md, `dynamics`) or use --plant first")
        _needs("pinocchio", "dynamics", "--plant second")
    if args.scheduler:
        _needs("distributed", "simulate", "--scheduler")
    _needs("scipy", "simulate", "nfgen simulate")
    if args.plot:
        _needs("matplotlib", "simulate", "--plot")
    if getattr(args, "render", False):
        if spec["features"]["kind"] != "tag":
            _fail("--render", f"{name} has {spec['features']['kind']} features; the renderer draws a tag",
                  "give the spec `features: {kind: tag, dictionary, id, size}`")
        _needs("cv2", "vision", "--render")


#: Bounds of the sweep's size: trials per controller and local workers (memory grows with both).
MAX_TRIALS, MAX_WORKERS = 1_000_000, 64
#: The largest start energy factor --kinetic (eta0 = Kp phi + K Kp (1 - phi)): far beyond Table 1's
#: 3, where the integrator would only chase an arm flung at thousands of rad/s.
MAX_KINETIC = 100.0
#: The largest pixel noise, time limit, gain factor and torque limit: beyond these the run means nothing.
MAX_NOISE, MAX_T_END, MAX_DETUNE, MAX_TORQUE = 1e4, 1e6, 1e3, 1e9


def check_seed(value: int) -> None:
    if not 0 <= value < 2 ** 63:
        _fail("--seed", f"expected a seed between 0 and 2^63 - 1, got {value}", "--seed 0")


def _finite_in(option: str, value, low, high, fix: str, low_open: bool = True) -> None:
    import math

    ok = value is not None and math.isfinite(value) and (value > low if low_open else value >= low) and value <= high
    if not ok:
        bound = f"{'>' if low_open else '>='} {low:g} and at most {high:g}"
        _fail(option, f"expected a finite number {bound}, got {value}", fix)


def check_numbers(args) -> None:
    """Every number of the command line finite and within its bounds (exit 2 before any work)."""
    check_seed(args.seed)
    if args.trials is not None and not 1 <= args.trials <= MAX_TRIALS:
        _fail("--trials", f"expected between 1 and {MAX_TRIALS:,} trials per controller, got {args.trials}",
              "--trials 20 (a larger sweep: several runs with different --seed)")
    if not 1 <= args.workers <= MAX_WORKERS:
        _fail("--workers", f"expected between 1 and {MAX_WORKERS} workers, got {args.workers}", "--workers 2")
    _finite_in("--noise", args.noise, 0.0, MAX_NOISE, "--noise 0.3", low_open=False)
    if args.t_end is not None:
        _finite_in("--t-end", args.t_end, 0.0, MAX_T_END, "--t-end 20")
    if args.detune is not None:
        _finite_in("--detune", args.detune, 0.0, MAX_DETUNE, "--detune 0.25")
    if args.kinetic is not None:
        _finite_in("--kinetic", args.kinetic, 0.0, MAX_KINETIC, "--kinetic 0.5", low_open=False)
    if args.torque_limit is not None:
        _finite_in("--torque-limit", args.torque_limit, 0.0, MAX_TORQUE, "--torque-limit 50")
    if args.scheduler:
        check_scheduler(args.scheduler)


def check_render(args) -> None:
    """--render: the position command with the detector in the loop (`rendering`)."""
    if not getattr(args, "render", False):
        for option, value in (("--blur", getattr(args, "blur", None)), ("--sensor-noise", getattr(args, "sensor_noise", None))):
            if value is not None:
                _fail(option, "shapes the rendered images of --render only", f"add --render, or leave {option} out")
        return
    if args.plant != "position":
        _fail("--render", f"the detector closes the loop of the position command (Section 5.3), not the {args.plant}-"
              "order plant", "leave --plant out (or write --plant position)")
    if args.noise > 0:
        _fail("--noise", "--render measures the pixels in a rendered, noisy image; pixel noise on top means nothing",
              "use --sensor-noise GREY for the image's noise")
    if args.scenario:
        _fail("--render", "the scenarios reproduce the paper's ideal loop", "run --render without --scenario")
    _finite_in("--blur", 0.7 if args.blur is None else args.blur, 0.0, 10.0, "--blur 0.7", low_open=False)
    _finite_in("--sensor-noise", 2.0 if args.sensor_noise is None else args.sensor_noise, 0.0, 100.0,
               "--sensor-noise 2", low_open=False)


def check_meaning(args) -> None:
    """Refuse options that have no meaning for the plant asked for, rather than ignore them."""
    if args.noise > 0 and args.plant != "position":
        _fail("--noise", "pixel noise enters the position command only (Section 5.3)", "add --plant position")
    if args.plant == "position" and args.t_end is not None and args.t_end != int(args.t_end):
        _fail("--t-end", f"the position command counts iterations, so its limit is a whole number, got {args.t_end}",
              f"--t-end {max(1, int(args.t_end))}")
    for option, value in (("--kinetic", args.kinetic), ("--detune", args.detune), ("--torque-limit", args.torque_limit)):
        if value is not None and args.plant != "second":
            _fail(option, f"acts on the second-order plant (11) only; the {args.plant}-order plant has "
                  f"{'no velocity or energy' if option == '--kinetic' else 'no torque' if option == '--torque-limit' else 'no gains Kp, K_d'} "
                  "to change", f"add --plant second, or leave {option} out")


def check_scheduler(address: str) -> None:
    """'local' or tcp://HOST:PORT (a Dask scheduler address)."""
    from urllib.parse import urlsplit

    if address == "local":
        return
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:
        parts, port = None, None
    if parts is None or parts.scheme not in ("tcp", "tls", "inproc", "ucx") or not parts.hostname or port is None:
        _fail("--scheduler", f"expected 'local' or a Dask scheduler address such as tcp://127.0.0.1:8786, got "
              f"{address!r}", "--scheduler local (a LocalCluster on this machine) or --scheduler tcp://HOST:PORT")


def progress_bar(total: int, unit: str = "trial"):
    """A tqdm bar on a terminal, nothing otherwise (or without tqdm): (update or None, close)."""
    if not sys.stderr.isatty():
        return None, lambda: None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=total, unit=unit, file=sys.stderr, leave=False)
    return bar.update, bar.close


def simulate(args) -> int:
    from nfgen.output import PLOTS_INDEX, check_destination, check_file, write_json, write_tree
    from nfgen.simulate import summary_table
    from nfgen.simulate.problem import generate_controller
    from nfgen.simulate.runner import Options, run
    from nfgen.simulate import scenarios
    from nfgen.spec import load_spec

    if len(args.specs) != 1:
        _fail("SPEC", f"nfgen simulate takes one spec, got {len(args.specs)}", "run it once per spec")
    path = args.specs[0]
    plant_given = args.plant is not None
    args.plant = args.plant or ("position" if getattr(args, "render", False) else "first")
    check_numbers(args)                                  # the command line first: nothing derived yet
    check_render(args)
    name = load_spec(path).name                          # an invalid spec: SpecError, exit 2
    if args.json:
        check_file(Path(args.json), inputs=[path])
    if args.plot:
        check_destination(Path(args.plot), "--plot", owner=("plot", name), inputs=[path])
        if args.json and Path(args.json).resolve().is_relative_to(Path(args.plot).resolve()):
            _fail("--json", f"{args.json} lies inside the --plot directory {args.plot}, which is replaced as a whole",
                  "write the report beside the figures, not among them")
    if args.scenario:
        scenarios.check(args.scenario, path)
        scenarios.check_options(args.scenario, args, plant_given)
    if sys.stderr.isatty():
        print(f"deriving {path} ...", file=sys.stderr, flush=True)
    spec_data, files = generate_controller(path)
    check(args, spec_data)
    kinetic = 0.5 if args.kinetic is None else args.kinetic        # (a scenario reads the options as given)
    detune = 1.0 if args.detune is None else args.detune
    import yaml
    spec = yaml.safe_load(spec_data["text"])
    render = {"blur": 0.7 if args.blur is None else args.blur,
              "noise": 2.0 if args.sensor_noise is None else args.sensor_noise} if getattr(args, "render", False) else None
    o = Options(plant=args.plant, controllers=tuple(args.controller or (("nf",) if render else applicable(spec))),
                trials=args.trials or 20, render=render,
                seed=args.seed, starts=args.starts or "mixed", noise=args.noise, t_end=args.t_end, kinetic=kinetic,
                gain_scale=(detune, detune), torque_limit=args.torque_limit, ibvs_depth=args.ibvs_depth or "true")
    extra = {}
    if args.scenario:
        report, traces, text, extra, problem = scenarios.run(args.scenario, path, spec_data, files, o, args)
    else:
        update, close = progress_bar(o.trials * len(o.controllers))
        try:
            report, traces = run(spec_data, files, o, workers=args.workers, scheduler=args.scheduler, progress=update)
        finally:
            close()
        text = summary_table(report)
        if render:
            from nfgen.simulate.rendering import detector_summary
            text += "\n" + detector_summary(report)
        problem = None
    print(text)
    if args.json:
        write_json(Path(args.json), report)
        print(f"wrote {args.json}")
    if args.plot:
        from nfgen.simulate import plots
        from nfgen.simulate.problem import load_problem
        problem = problem or load_problem(spec_data, files, plant=args.plant == "second")
        figs = dict(extra)
        if report.get("controllers"):
            figs.update(plots.figures(problem, report, traces))
        if render:
            from nfgen.simulate.rendering import frames_figure
            figs["rendered_frames.png"] = frames_figure(traces["nf"] if "nf" in traces else next(iter(traces.values())))
        figs[PLOTS_INDEX] = json.dumps({"nfgen_version": __version__, "spec": spec_data["name"],
                                        "plots": sorted(figs)}, indent=1) + "\n"
        write_tree(Path(args.plot), figs, "--plot", owner=("plot", spec_data["name"]))
        print(f"wrote {args.plot}/ ({', '.join(sorted(n for n in figs if n.endswith('.png')))})")
    return 0
