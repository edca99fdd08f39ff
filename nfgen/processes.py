"""Worker processes and tools that an interruption stops at once: every command that runs a pool
(a multi-spec `generate`, `simulate --workers`) or a tool (`bench`'s compilers) takes it from here.

The workers ignore SIGINT, so that Ctrl-C reaches the command alone (no traceback from each
worker); the command then calls `stop`, which terminates the workers instead of waiting for
their tasks, and exits 130 (`nfgen.cli`).
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
from concurrent.futures import ProcessPoolExecutor

_SIGNALS = {signal.SIGINT, signal.SIGTERM}
#: Set by the first Ctrl-C or SIGTERM: a KeyboardInterrupt that Python swallows (raised inside a
#: weakref callback or a destructor, "Exception ignored in ...") still stops the command at its
#: next write (`check_interrupted`) and its exit (`nfgen.cli.main`).
INTERRUPTED = threading.Event()


def interrupt(signum, frame):
    """The handler of SIGINT and SIGTERM while a command runs: remember, then interrupt."""
    INTERRUPTED.set()
    raise KeyboardInterrupt


def check_interrupted() -> None:
    """Raise KeyboardInterrupt if an interruption was asked for, even one Python swallowed."""
    if INTERRUPTED.is_set():
        raise KeyboardInterrupt


def _ignore_interrupts() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)


def worker_pool(workers: int) -> ProcessPoolExecutor:
    """A pool whose workers are started now, with SIGINT and SIGTERM blocked while they fork: a
    Ctrl-C then reaches the command once it can act on it, never a half-started worker (which
    would run the command's own handler as a copy of it)."""
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_interrupts)
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    try:
        pool.submit(int).result()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
    return pool


def stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started, terminate the workers now, and reap them."""
    processes = list(getattr(pool, "_processes", {}).values())   # no public handle on the workers
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=1.0)
        if p.is_alive():
            p.kill()



def run(command, *, capture_output: bool = False, text: bool = False, check: bool = False,
        timeout: float | None = None, **options) -> subprocess.CompletedProcess:
    """`subprocess.run` of a tool (a compiler, a timing program) in a process group of its own,
    which an interruption (or the timeout) kills whole: ``subprocess.run`` alone kills gcc but not
    the cc1 it started, which would outlive the command by seconds."""
    pipe = subprocess.PIPE if capture_output else None
    process = subprocess.Popen(command, stdout=pipe, stderr=pipe, text=text, process_group=0, **options)
    try:
        out, err = process.communicate(timeout=timeout)
    except BaseException:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.wait()
        raise
    result = subprocess.CompletedProcess(command, process.returncode, out, err)
    if check:
        result.check_returncode()
    return result


def live_processes(session: int) -> list[str]:
    """"PID NAME" of every live process (zombies aside) of a session, from /proc (Linux): what a
    command, its workers and its tools leave running (`tests/test_cli_signals.py`,
    `benchmarks/signal_stress.py`)."""
    from pathlib import Path

    alive = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        name, fields = text[text.index("(") + 1:text.rindex(")")], text[text.rindex(")") + 2:].split()
        if int(fields[3]) == session and fields[0] != "Z":
            alive.append(f"{stat.parent.name} {name}")
    return alive
