"""The `nfgen` command line: parses arguments and calls the pipeline, nothing more.

Its module imports only what is light, so that an interruption (Ctrl-C, SIGTERM) at any moment,
even while SymPy is still being imported, ends the command with exit 130 and one line, no
traceback (`main`)."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from pathlib import Path

from nfgen import __version__
from nfgen.errors import NfgenError, UsageError
from nfgen.output import check_destination, check_file, diff_tree, write_json, write_tree


#: The most interleaved rounds `nfgen bench --rounds` takes (each round times every comparison).
MAX_ROUNDS = 1000


def _parser() -> argparse.ArgumentParser:
    from nfgen.render.targets import DEFAULT_TARGETS, TARGETS as TARGET_REGISTRY
    from nfgen.simulate.scenarios import SCENARIOS

    p = argparse.ArgumentParser(prog="nfgen", description="Generate navigation-function visual servoing "
                                "controllers (Cowan, Weingarten and Koditschek) from YAML specs.")
    p.add_argument("--version", action="version", version=f"nfgen {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="write generated files for each spec")
    g.add_argument("specs", nargs="+", metavar="SPEC")
    g.add_argument("--out", metavar="DIR", help="output directory (default generated/<name>/; "
                   "with several specs, DIR/<name>/)")
    g.add_argument("--target", action="append", choices=list(TARGET_REGISTRY),
                   help="; ".join(f"{t.name}: {t.doc}" for t in TARGET_REGISTRY.values()) +
                   f" (default {' and '.join(DEFAULT_TARGETS)}; repeat for several)")

    c = sub.add_parser("check", help="compare generated files on disk with a fresh generation")
    c.add_argument("specs", nargs="+", metavar="SPEC")
    c.add_argument("--out", metavar="DIR")
    c.add_argument("--target", action="append", choices=list(TARGET_REGISTRY))

    v = sub.add_parser("validate", help="validate specs only")
    v.add_argument("specs", nargs="+", metavar="SPEC")
    v.add_argument("--explain", action="store_true",
                   help="print what nfgen understood of each spec: camera matrix, sensor, camera mount, "
                        "features, chain (the manifest's `setup`)")

    b = sub.add_parser("bench", help="time the generated code against its peers (CasADi, hand-written, OpenCV)")
    b.add_argument("specs", nargs="+", metavar="SPEC")
    b.add_argument("--json", metavar="FILE", help="write the report here (machine, results, codegen_seconds)")
    b.add_argument("--rounds", type=int, help="interleaved rounds per comparison (default 15; 3 with --quick)")
    b.add_argument("--quick", action="store_true", help="a smoke run: few rounds, calls and images")

    s = sub.add_parser("simulate", help="closed loops of the generated controller against classic IBVS, "
                       "judged by an independent truth model (docs/simulate.md)")
    s.add_argument("specs", nargs="+", metavar="SPEC")
    s.add_argument("--controller", action="append", metavar="NAME",
                   help="nf, ibvs or potential-4 (repeat for several; default all that apply to the spec)")
    s.add_argument("--plant", choices=("first", "position", "second"),
                   help="first order (12), the position command of Section 5.3, or second order (11) "
                        "with the Pinocchio truth plant (default first; position with --render)")
    s.add_argument("--trials", type=int, metavar="N",
                   help="starts per controller (default 20; per goal in the table scenarios: 40 and 50)")
    s.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the starts and the noise, >= 0 (default 0)")
    s.add_argument("--starts", choices=("uniform", "near-edge", "mixed"),
                   help="uniform in the model space, near the edge of D, or half of each (default)")
    s.add_argument("--noise", type=float, default=0.0, metavar="PX", help="Gaussian pixel noise, position command")
    s.add_argument("--render", action="store_true",
                   help="render the spec's tag into a synthetic image at every step and feed the corners "
                        "ArucoDetector finds to the controller (position command; needs nfgen[vision])")
    s.add_argument("--blur", type=float, metavar="PX", help="--render: Gaussian blur of the optics (default 0.7 px)")
    s.add_argument("--sensor-noise", type=float, metavar="GREY",
                   help="--render: Gaussian sensor noise in grey levels of 255 (default 2)")
    s.add_argument("--kinetic", type=float, metavar="K",
                   help="second order: start energy eta0 = Kp phi + K Kp (1 - phi), aimed at the edge "
                        "(K < 1: in E; K > 1: outside E; default 0.5)")
    s.add_argument("--detune", type=float, metavar="F",
                   help="second order: scale Kp and K_d of every law by F (the 'detuned' gains of Table 1; default 1)")
    s.add_argument("--torque-limit", type=float, metavar="TAU", help="second order: |u_i| <= TAU")
    s.add_argument("--t-end", type=float, metavar="T", help="time limit (s; iterations for the position command)")
    s.add_argument("--ibvs-depth", choices=("true", "goal"),
                   help="depth in IBVS's interaction matrix: the true one or the goal's (default true; "
                        "goal in figure-1, the classic constant-depth IBVS)")
    s.add_argument("--scenario", choices=SCENARIOS, help="a named experiment (docs/simulate.md)")
    s.add_argument("--json", metavar="FILE", help="write the report here (schema: docs/simulate.md)")
    s.add_argument("--plot", metavar="DIR", help="write PNG figures here")
    s.add_argument("--workers", type=int, default=1, metavar="N", help="local worker processes (default 1)")
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="a Dask scheduler (tcp://host:port) to run the trials on; 'local' starts a LocalCluster")

    ver = sub.add_parser("verify", help="check the paper's hypotheses on each spec over a seeded sample of D "
                       "(docs/verify.md)")
    ver.add_argument("specs", nargs="+", metavar="SPEC")
    ver.add_argument("--samples", type=int, default=2000, metavar="N", help="configurations of D (default 2000)")
    ver.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the sample, >= 0 (default 0)")
    ver.add_argument("--json", metavar="FILE", help="write the report here")
    return p


def _out_dir(args, name: str) -> Path:
    if args.out is None:
        return Path("generated") / name
    return Path(args.out) if len(args.specs) == 1 else Path(args.out) / name


def _derive(path: str, targets: tuple) -> tuple:
    """One spec's generation, in a worker process or not: ("ok", name, files, warnings, seconds)
    or ("error", message) -- plain data, as errors with diagnostics do not survive pickling."""
    from nfgen.pipeline import generate_file

    started = time.monotonic()
    warnings: list = []
    try:
        spec, files = generate_file(path, targets, warnings)
    except NfgenError as exc:
        return ("error", exc.message)
    return ("ok", spec.name, files, [w.format("warning") for w in warnings], time.monotonic() - started)


def _generate_all(args) -> list[tuple[Path, dict[str, str]]]:
    """Everything in memory first: one bad spec among several writes nothing at all.  Several
    specs are derived side by side, one process per core; the results keep the specs' order."""
    from nfgen.render.targets import DEFAULT_TARGETS

    targets = tuple(args.target) if args.target else DEFAULT_TARGETS
    progress = sys.stderr.isatty()   # a line per spec on a terminal; logs stay clean
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    workers = min(len(args.specs), cores)
    outcomes: list = [None] * len(args.specs)
    if workers > 1:
        from concurrent.futures import as_completed

        from nfgen.processes import stop, worker_pool

        pool = worker_pool(workers)
        try:
            futures = {pool.submit(_derive, str(path), targets): i for i, path in enumerate(args.specs)}
            for done, future in enumerate(as_completed(futures), 1):
                i = futures[future]
                outcomes[i] = future.result()
                if progress:
                    _report(done, len(args.specs), args.specs[i], outcomes[i])
        except BaseException:
            stop(pool)                  # an interruption ends the workers now, not after their specs
            raise
        pool.shutdown()
    else:
        for i, path in enumerate(args.specs):
            if progress:
                print(f"[{i + 1}/{len(args.specs)}] deriving {path} ...", file=sys.stderr, flush=True)
            outcomes[i] = _derive(str(path), targets)
            if progress:
                _report(i + 1, len(args.specs), path, outcomes[i])
    results, errors, names = [], [], {}
    for path, outcome in zip(args.specs, outcomes):
        if outcome[0] == "error":
            errors.append(outcome[1])
            continue
        _, name, files, warnings, _ = outcome
        for w in warnings:
            print(w, file=sys.stderr)
        if name in names:
            errors.append(f"{path}: error: name: the spec name {name!r} is also used by {names[name]}\n"
                          f"    fix: give each spec its own `name:`")
            continue
        names[name] = path
        results.append((_out_dir(args, name), name, files))
    if errors:
        raise UsageError("\n".join(errors))
    return results


def _check_destinations_first(args) -> None:
    """`generate`'s destinations, refused before any derivation runs (a spec that does not load
    is reported by the generation itself, with its diagnostics)."""
    from nfgen.spec import load_spec

    for path in args.specs:
        try:
            name = load_spec(path).name
        except NfgenError:
            continue
        check_destination(_out_dir(args, name), owner=("generate", name), inputs=args.specs)


def _explained(spec) -> str:
    """The spec's `setup` (docs/generated-api.md) as indented YAML, for `validate --explain`."""
    import yaml

    text = yaml.safe_dump(spec.setup, sort_keys=False, default_flow_style=None, width=100)
    return "\n".join("  " + line for line in text.rstrip().splitlines())


def _lens_line(spec) -> str | None:
    """A distorted camera's field of view, in one line: the ideal image box and the raw rectangle
    it distorts into (issue 34)."""
    setup = spec.setup or {}
    if "ideal_image_box" not in setup:
        return None
    box = ", ".join(f"{v:.3f}" for v in setup["ideal_image_box"])
    raw = ", ".join(f"{v:g}" for v in setup["raw_field_of_view"])
    return (f"  {setup['distortion']['model']} lens: the ideal image box [{box}] distorts inside the raw pixels "
            f"[{raw}] of the {setup['sensor'][0]} x {setup['sensor'][1]} sensor")


def _report(done: int, total: int, path, outcome) -> None:
    what = "refused" if outcome[0] == "error" else f"{outcome[4]:.1f} s"
    print(f"[{done}/{total}] {path}: {what}", file=sys.stderr, flush=True)


def main(argv=None, restore_signals: bool = True) -> int:
    """The command; SIGINT and SIGTERM, at any moment (parsing and the imports included), end it
    with exit 130 and one line: the previous output is untouched, the workers are stopped
    (`processes.stop`), the temporaries removed."""
    from nfgen import processes

    handlers = {}
    if threading.current_thread() is threading.main_thread():
        processes.INTERRUPTED.clear()
        handlers = {s: signal.signal(s, processes.interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = _run(_parser().parse_args(argv))
        processes.check_interrupted()              # one that Python swallowed ("Exception ignored")
        return code
    except KeyboardInterrupt:
        print("interrupted: the previous output is untouched", file=sys.stderr)
        return 130
    finally:
        for s, previous in handlers.items():
            if restore_signals:
                signal.signal(s, previous)


def entry() -> None:
    """The `nfgen` program (console script and ``python -m nfgen``): `main`, then an immediate
    exit with its code, signals ignored from the moment the command is done.  (The interpreter's
    shutdown after SymPy takes a while, and a signal in it would end the process as killed, -15
    or -2; CPython also remembers a KeyboardInterrupt that passed through code run by exec() --
    dataclasses and SymPy build classes so -- and would end the process by SIGINT although `main`
    handled it.)"""
    code = 130
    try:
        code = main(restore_signals=False)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    except KeyboardInterrupt:           # in the instant between the command's end and the line above
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)


def _bench(args) -> int:
    """`nfgen bench`: every spec validated first (a bad one: exit 2, nothing run or written)."""
    from dataclasses import replace

    try:
        import casadi  # noqa: F401
    except ImportError:
        raise UsageError("error: nfgen bench needs CasADi, its peer\n"
                         "    fix: python -m pip install -e '.[peers]' (OpenCV too: '.[peers,vision]')") from None
    errors = []
    from nfgen.spec import load_spec

    for path in args.specs:
        try:
            load_spec(path)
        except NfgenError as exc:
            errors.append(exc.message)
    if args.rounds is not None and not 1 <= args.rounds <= MAX_ROUNDS:
        errors.append(f"error: --rounds: expected between 1 and {MAX_ROUNDS} interleaved rounds, got {args.rounds}\n"
                      f"    fix: --rounds 15")
    if errors:
        raise UsageError("\n".join(errors))
    if args.json:
        check_file(Path(args.json), inputs=args.specs)
    from nfgen.bench import BenchOptions, run, table

    options = BenchOptions.quick() if args.quick else BenchOptions()
    if args.rounds is not None:
        options = replace(options, rounds=args.rounds)
    progress = (lambda line: print(line, file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    report = run([Path(p) for p in args.specs], options, progress)
    print(table(report))
    if args.json:
        write_json(Path(args.json), report)
        print(f"wrote {args.json}")
    return 0


def _simulate(args) -> int:
    """`nfgen simulate`: everything checked first (exit 2, nothing run or written), the sweep,
    then the report and the figures written atomically."""
    from nfgen.simulate.cli import simulate
    return simulate(args)


def _run(args) -> int:
    try:
        if args.command == "bench":
            return _bench(args)
        if args.command == "simulate":
            return _simulate(args)
        if args.command == "verify":
            from nfgen.verify.cli import verify_command
            return verify_command(args)
        if args.command == "validate":
            errors = []
            for path in args.specs:
                try:
                    from nfgen.pipeline import build_problem
                    from nfgen.spec import load_spec
                    problem = build_problem(load_spec(path))
                except NfgenError as exc:
                    errors.append(exc.message)
                else:
                    for w in problem.warnings:
                        print(w.format("warning"), file=sys.stderr)
                    print(f"{path}: ok")
                    lens = _lens_line(problem.spec)
                    if lens:
                        print(lens)
                    if args.explain:
                        print(_explained(problem.spec))
            if errors:
                raise UsageError("\n".join(errors))
            return 0
        if args.command == "generate":
            _check_destinations_first(args)
        results = _generate_all(args)
        if args.command == "generate":
            for out_dir, name, _ in results:       # every destination refused before any is written
                check_destination(out_dir, owner=("generate", name), inputs=args.specs)
            for out_dir, name, files in results:
                write_tree(out_dir, files, owner=("generate", name))
                print(f"wrote {out_dir}/ ({', '.join(sorted(files))})")
            return 0
        differs = False
        for out_dir, _, files in results:
            diff = diff_tree(out_dir, files)
            if diff:
                differs = True
                sys.stdout.write(diff)
                print(f"{out_dir}/ is out of date; update it with: nfgen generate {' '.join(args.specs)}", file=sys.stderr)
            else:
                print(f"{out_dir}/ is up to date")
        return 1 if differs else 0
    except NfgenError as exc:
        print(exc.message, file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:
        # the reader went away (`nfgen check ... | head`): say nothing more, and do not let
        # Python's shutdown complain about the closed pipe either
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
