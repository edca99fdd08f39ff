"""How fast every command answers Ctrl-C and SIGTERM (issue 32): N seeded signals, each into one
of generate, simulate, verify and bench at a random moment, and for each the time to exit, the
exit code, a traceback, processes left in its session, files written.

    python benchmarks/signal_stress.py --cases 60 --seed 7
"""

from __future__ import annotations

import argparse
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from nfgen.processes import live_processes

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {
    "generate": ["generate", "specs/spatial.yaml", "specs/buehler.yaml", "--out", "out"],
    "simulate": ["simulate", "specs/buehler.yaml", "--trials", "40", "--workers", "2", "--json", "out/r.json"],
    "verify": ["verify", "specs/buehler.yaml", "--samples", "20000", "--json", "out/v.json"],
    "bench": ["bench", "specs/buehler.yaml", "--quick", "--rounds", "30", "--json", "out/b.json"],
}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=60)
    p.add_argument("--seed", type=int, default=7)
    args = p.parse_args()
    rng = np.random.default_rng(args.seed)
    worst, bad = 0.0, []
    for i in range(args.cases):
        command = list(COMMANDS)[i % len(COMMANDS)]
        sig = (signal.SIGINT, signal.SIGTERM)[rng.integers(2)]
        delay = float(rng.uniform(0.15, 3.0))
        tmp = Path(tempfile.mkdtemp())
        shutil.copytree(ROOT / "specs", tmp / "specs")
        (tmp / "out").mkdir()
        proc = subprocess.Popen([sys.executable, "-m", "nfgen", *COMMANDS[command]], cwd=tmp, text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        time.sleep(delay)
        if proc.poll() is not None:
            print(f"{command}: ended before the signal at {delay:.2f} s")
            continue
        sent = time.monotonic()
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        answered = time.monotonic() - sent
        time.sleep(0.2)
        left = live_processes(proc.pid)
        worst = max(worst, answered)
        if proc.returncode != 130 or "Traceback" in err or left or any((tmp / "out").iterdir()):
            bad.append((command, sig.name, round(delay, 2), proc.returncode, left, err[-300:]))
        shutil.rmtree(tmp)
    print(f"{args.cases} signals: worst answer {worst:.3f} s; {len(bad)} bad")
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
