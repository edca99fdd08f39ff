"""The `nfgen verify` command: every spec derived first (an invalid one: exit 2, nothing run or
written), then every check, the table, the JSON; exit 1 if a hypothesis fails."""

from __future__ import annotations

import sys
from pathlib import Path

from nfgen.errors import NfgenError, UsageError


#: The sample of D: at least this many configurations for the checks to mean anything, at most
#: this many (each holds a few NQ x NQ matrices; 10^6 of a six-joint arm is about 2 GB).
MIN_SAMPLES, MAX_SAMPLES = 100, 1_000_000


def verify_command(args) -> int:
    from nfgen.output import check_file, write_json
    from nfgen.simulate.cli import progress_bar
    from nfgen.simulate.problem import generate_controller
    from nfgen.verify import table, verify

    from nfgen.simulate.cli import check_seed

    if not MIN_SAMPLES <= args.samples <= MAX_SAMPLES:
        raise UsageError(f"error: --samples: expected between {MIN_SAMPLES} and {MAX_SAMPLES:,} samples of D, got "
                         f"{args.samples}\n    fix: --samples 2000")
    check_seed(args.seed)
    if args.json:
        check_file(Path(args.json), inputs=args.specs)
    derived, errors = [], []
    for path in args.specs:
        if sys.stderr.isatty():
            print(f"deriving {path} ...", file=sys.stderr, flush=True)
        try:
            derived.append(generate_controller(path))
        except NfgenError as exc:
            errors.append(exc.message)
    if errors:
        raise UsageError("\n".join(errors))
    for data, _ in derived:
        import yaml
        if yaml.safe_load(data["text"])["configuration"]["kind"] == "joint_space":
            raise UsageError(f"error: {data['path']}: a `joint_space` spec has no camera map to verify\n"
                             f"    fix: verify a spec with `camera:` and `features:` (se2, se3 or chain)")
    update, close = progress_bar(6 * len(derived), "check")
    reports = []
    try:
        for data, files in derived:
            reports.append(verify(data, files, args.samples, args.seed, update))
    finally:
        close()
    for r in reports:
        print(table(r))
        print()
    ok = all(r["passed"] for r in reports)
    failed = [f"{r['spec']}: {c['hypothesis']}" for r in reports for c in r["checks"] if not c["passed"]]
    print("all hypotheses hold on the sample" if ok else "FAILED: " + "; ".join(failed))
    if args.json:
        write_json(Path(args.json), {"passed": ok, "samples": args.samples, "seed": args.seed, "specs": reports})
        print(f"wrote {args.json}")
    return 0 if ok else 1
