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
    if spec["features"]["kind"] == "coplanar_points":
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
    if args.trials is not None and args.trials < 1:
        _fail("--trials", f"expected a positive number of trials, got {args.trials}", "--trials 20")
    if args.workers < 1:
        _fail("--workers", f"expected at least 1 worker, got {args.workers}", "--workers 2")
    if args.noise < 0 or args.noise != args.noise:
        _fail("--noise", f"expected a pixel noise >= 0, got {args.noise}", "--noise 0.3")
    if args.noise > 0 and args.plant != "position":
        _fail("--noise", "pixel noise enters the position command only (Section 5.3)", "add --plant position")
    if args.t_end is not None and not args.t_end > 0:
        _fail("--t-end", f"expected a positive time limit, got {args.t_end}", "--t-end 20")
    if not args.detune > 0:
        _fail("--detune", f"expected a positive gain factor, got {args.detune}", "--detune 0.25")
    if not args.kinetic >= 0:
        _fail("--kinetic", f"expected a kinetic fraction >= 0, got {args.kinetic}", "--kinetic 0.5")
    if args.torque_limit is not None and not args.torque_limit > 0:
        _fail("--torque-limit", f"expected a positive torque, got {args.torque_limit}", "--torque-limit 50")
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

    if len(args.specs) != 1:
        _fail("SPEC", f"nfgen simulate takes one spec, got {len(args.specs)}", "run it once per spec")
    path = args.specs[0]
    if args.scenario:
        scenarios.check(args.scenario, path)
    if sys.stderr.isatty():
        print(f"deriving {path} ...", file=sys.stderr, flush=True)
    spec_data, files = generate_controller(path)          # an invalid spec: SpecError, exit 2
    check(args, spec_data)
    if args.json:
        check_file(Path(args.json))
    if args.plot:
        check_destination(Path(args.plot), "--plot")
    import yaml
    spec = yaml.safe_load(spec_data["text"])
    o = Options(plant=args.plant, controllers=tuple(args.controller or applicable(spec)), trials=args.trials or 20,
                seed=args.seed, starts=args.starts, noise=args.noise, t_end=args.t_end, kinetic=args.kinetic,
                gain_scale=(args.detune, args.detune), torque_limit=args.torque_limit, ibvs_depth=args.ibvs_depth or "true")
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
        figs[PLOTS_INDEX] = json.dumps({"nfgen_version": __version__, "spec": spec_data["name"],
                                        "plots": sorted(figs)}, indent=1) + "\n"
        write_tree(Path(args.plot), figs, "--plot")
        print(f"wrote {args.plot}/ ({', '.join(sorted(n for n in figs if n.endswith('.png')))})")
    return 0
