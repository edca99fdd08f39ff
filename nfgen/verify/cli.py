"""The `nfgen verify` command: every spec derived first (an invalid one: exit 2, nothing run or
written), then every check, the table, the JSON; exit 1 if a hypothesis fails."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from nfgen.errors import NfgenError, UsageError


def verify_command(args) -> int:
    from nfgen.output import write_file
    from nfgen.simulate.problem import generate_controller
    from nfgen.verify import finite, table, verify

    if args.samples < 100:
        raise UsageError(f"error: --samples: expected at least 100 samples of D, got {args.samples}\n"
                         f"    fix: --samples 2000")
    if args.json and (Path(args.json).is_dir() or Path(args.json).is_symlink()):
        write_file(Path(args.json), "")                    # refuses with the reason, writes nothing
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
    bar = None
    if sys.stderr.isatty():
        try:
            from tqdm import tqdm
            bar = tqdm(total=6 * len(derived), unit="check", file=sys.stderr, leave=False)
        except ImportError:
            bar = None
    reports = []
    try:
        for data, files in derived:
            reports.append(finite(verify(data, files, args.samples, args.seed, bar.update if bar else None)))
    finally:
        if bar is not None:
            bar.close()
    for r in reports:
        print(table(r))
        print()
    ok = all(r["passed"] for r in reports)
    failed = [f"{r['spec']}: {c['hypothesis']}" for r in reports for c in r["checks"] if not c["passed"]]
    print("all hypotheses hold on the sample" if ok else "FAILED: " + "; ".join(failed))
    if args.json:
        write_file(Path(args.json), json.dumps({"passed": ok, "samples": args.samples, "seed": args.seed,
                                                "specs": reports}, indent=1, allow_nan=False) + "\n")
        print(f"wrote {args.json}")
    return 0 if ok else 1
