"""Ctrl-C and SIGTERM at seeded moments of every command that writes (issue 32): exit 130, one
line and no traceback, no process of the command left behind (its session is empty), no
file changed and no temporary left.  (tests/README.md lists what is attacked where.)"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from nfgen.processes import live_processes
from support import ROOT

#: After the signal, the command must be gone within this: the issue asks one second, and where
#: measured it takes well under it (CHANGELOG); the margin is for a loaded CI machine.
ANSWER_SECONDS = 3.0

COMMANDS = {
    "generate": ["generate", "specs/spatial.yaml", "specs/buehler.yaml", "--out", "out"],
    "simulate": ["simulate", "specs/buehler.yaml", "--trials", "40", "--workers", "2", "--json", "out/r.json",
                 "--plot", "out/plots"],
    "verify": ["verify", "specs/buehler.yaml", "--samples", "20000", "--json", "out/v.json"],
    "bench": ["bench", "specs/buehler.yaml", "--quick", "--rounds", "30", "--json", "out/b.json"],
}


def _tree(root):
    return {p.relative_to(root).as_posix(): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


CASES = [(command, sig, float(t)) for command in COMMANDS for sig, t in
         zip(("SIGINT", "SIGTERM"), np.random.default_rng([32, 5, len(command)]).uniform(0.3, 3.0, 2))]


@pytest.mark.parametrize("command, sig, delay", CASES, ids=[f"{c}-{s}-{d:.2f}s" for c, s, d in CASES])
def test_an_interruption_at_any_moment(tmp_path, command, sig, delay):
    if command == "bench":
        pytest.importorskip("casadi")
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "keep.txt").write_text("the user's\n")
    before = _tree(tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "nfgen", *COMMANDS[command]], cwd=tmp_path, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    time.sleep(delay)
    if proc.poll() is not None:
        pytest.fail(f"{command} ended before the signal at {delay:.2f} s: {proc.stderr.read()}")
    sent = time.monotonic()
    proc.send_signal(getattr(signal, sig))
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail(f"{command} did not end within 60 s of {sig}")
    answered = time.monotonic() - sent
    deadline = time.monotonic() + ANSWER_SECONDS
    while live_processes(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = live_processes(proc.pid)
    for entry in left:
        os.kill(int(entry.split()[0]), signal.SIGKILL)
    assert proc.returncode == 130, (proc.returncode, err)
    assert "Traceback" not in err and "interrupted" in err, err
    assert answered < ANSWER_SECONDS, f"{command} took {answered:.2f} s to answer {sig}"
    assert not left, f"processes of {command} outlived it: {left}"
    assert _tree(tmp_path) == before, "an interrupted command changed or left files"
