"""The `nfgen` command line: parses arguments and calls the pipeline, nothing more."""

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
from nfgen.output import check_destination, diff_tree, write_tree
from nfgen.pipeline import generate_file
from nfgen.render.targets import DEFAULT_TARGETS, TARGETS as TARGET_REGISTRY
from nfgen.spec import load_spec
from nfgen.simulate.scenarios import SCENARIOS


def _parser() -> argparse.ArgumentParser:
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
    s.add_argument("--plant", choices=("first", "position", "second"), default="first",
                   help="first order (12), the position command of Section 5.3, or second order (11) "
                        "with the Pinocchio truth plant (default first)")
    s.add_argument("--trials", type=int, metavar="N",
                   help="starts per controller (default 20; per goal in the table scenarios: 40 and 50)")
    s.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the starts and the noise (default 0)")
    s.add_argument("--starts", choices=("uniform", "near-edge", "mixed"), default="mixed",
                   help="uniform in the model space, near the edge of D, or half of each (default)")
    s.add_argument("--noise", type=float, default=0.0, metavar="PX", help="Gaussian pixel noise, position command")
    s.add_argument("--kinetic", type=float, default=0.5, metavar="K",
                   help="second order: start energy eta0 = Kp phi + K Kp (1 - phi), aimed at the edge "
                        "(K < 1: in E; K > 1: outside E; default 0.5)")
    s.add_argument("--detune", type=float, default=1.0, metavar="F",
                   help="scale Kp and K_d of every law by F (the 'detuned' gains of Table 1; default 1)")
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
    ver.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the sample (default 0)")
    ver.add_argument("--json", metavar="FILE", help="write the report here")
    return p


def _out_dir(args, name: str) -> Path:
    if args.out is None:
        return Path("generated") / name
    return Path(args.out) if len(args.specs) == 1 else Path(args.out) / name


def _derive(path: str, targets: tuple) -> tuple:
    """One spec's generation, in a worker process or not: ("ok", name, files, warnings, seconds)
    or ("error", message) -- plain data, as errors with diagnostics do not survive pickling."""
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
    targets = tuple(args.target) if args.target else DEFAULT_TARGETS
    progress = sys.stderr.isatty()   # a line per spec on a terminal; logs stay clean
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    workers = min(len(args.specs), cores)
    outcomes: list = [None] * len(args.specs)
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_derive, str(path), targets): i for i, path in enumerate(args.specs)}
            try:
                for done, future in enumerate(as_completed(futures), 1):
                    i = futures[future]
                    outcomes[i] = future.result()
                    if progress:
                        _report(done, len(args.specs), args.specs[i], outcomes[i])
            except BaseException:
                for future in futures:
                    future.cancel()
                raise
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
        results.append((_out_dir(args, name), files))
    if errors:
        raise UsageError("\n".join(errors))
    return results


def _report(done: int, total: int, path, outcome) -> None:
    what = "refused" if outcome[0] == "error" else f"{outcome[4]:.1f} s"
    print(f"[{done}/{total}] {path}: {what}", file=sys.stderr, flush=True)


def _terminated(signum, frame):
    """SIGTERM ends nfgen as SIGINT does: the temporaries are removed, the old output stays."""
    raise KeyboardInterrupt


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _terminated) if threading.current_thread() is threading.main_thread() \
        else None
    try:
        return _run(args)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _bench(args) -> int:
    """`nfgen bench`: every spec validated first (a bad one: exit 2, nothing run or written)."""
    from dataclasses import replace

    try:
        import casadi  # noqa: F401
    except ImportError:
        raise UsageError("error: nfgen bench needs CasADi, its peer\n"
                         "    fix: python -m pip install -e '.[peers]' (OpenCV too: '.[peers,vision]')") from None
    errors = []
    for path in args.specs:
        try:
            load_spec(path)
        except NfgenError as exc:
            errors.append(exc.message)
    if args.rounds is not None and args.rounds < 1:
        errors.append("error: --rounds: expected a positive number of rounds\n    fix: --rounds 15")
    if errors:
        raise UsageError("\n".join(errors))
    from nfgen.bench import BenchOptions, run, table, write_report

    options = BenchOptions.quick() if args.quick else BenchOptions()
    if args.rounds is not None:
        options = replace(options, rounds=args.rounds)
    progress = (lambda line: print(line, file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    report = run([Path(p) for p in args.specs], options, progress)
    print(table(report))
    if args.json:
        write_report(report, Path(args.json))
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
                    problem = build_problem(load_spec(path))
                except NfgenError as exc:
                    errors.append(exc.message)
                else:
                    for w in problem.warnings:
                        print(w.format("warning"), file=sys.stderr)
                    print(f"{path}: ok")
            if errors:
                raise UsageError("\n".join(errors))
            return 0
        results = _generate_all(args)
        if args.command == "generate":
            for out_dir, _ in results:       # every destination refused before any is written
                check_destination(out_dir)
            for out_dir, files in results:
                write_tree(out_dir, files)
                print(f"wrote {out_dir}/ ({', '.join(sorted(files))})")
            return 0
        differs = False
        for out_dir, files in results:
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
    except KeyboardInterrupt:
        print("interrupted: the previous output is untouched", file=sys.stderr)
        return 130
