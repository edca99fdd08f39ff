"""A sandbox to attack the command line in (issue 32): a directory of things a user may lose,
the command run in-process with a wall-time limit, and a check that nothing was lost.

The sandbox holds the specs (the commands' inputs), a file behind a symbolic link, a directory of
the user's notes, planar's generated output, buehler's generated output, planar's figures, an
earlier report, an empty directory.  After a command, `Sandbox.damage` lists every file that
changed or vanished although the rule of `nfgen.output` protects it, stated here on its own:
a named ``--json FILE`` may be replaced (a regular file, never an input, never through a link);
a named directory only when it held this command's own output for this spec; nothing else, ever.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import shutil
import signal
from dataclasses import dataclass
from pathlib import Path

from support import ROOT

#: A command that has not returned after this long is a hang (the issue's bar).
HANG_SECONDS = 60
SPECS = ("planar", "buehler")


class Hang(Exception):
    pass


@dataclass(frozen=True)
class Outcome:
    code: int
    out: str
    err: str


class Sandbox:
    """Built once per test module (``build``); `reset` puts it back between commands."""

    def __init__(self, root: Path):
        self.root = root
        self.pristine = root.parent / (root.name + ".pristine")

    @classmethod
    def build(cls, root: Path) -> "Sandbox":
        box = cls(root)
        root.mkdir(parents=True, exist_ok=True)
        (root / "specs").mkdir()
        for name in SPECS:
            shutil.copy(ROOT / "specs" / f"{name}.yaml", root / "specs" / f"{name}.yaml")
        (root / "victim.txt").write_text("a file of the user's, behind link.json\n")
        os.symlink("victim.txt", root / "link.json")
        (root / "notes").mkdir()
        (root / "notes" / "todo.txt").write_text("the user's notes\n")
        shutil.copytree(ROOT / "generated" / "planar", root / "gen")
        shutil.copytree(ROOT / "generated" / "buehler", root / "other")
        (root / "plots").mkdir()
        (root / "plots" / "summary.png").write_bytes(b"\x89PNG not really")
        (root / "plots" / "plots.json").write_text(json.dumps({"nfgen_version": "0", "spec": "planar",
                                                                "plots": ["summary.png"]}))
        (root / "existing.json").write_text('{"an": "earlier report"}\n')
        (root / "empty").mkdir()
        shutil.copytree(root, box.pristine, symlinks=True)
        return box

    def reset(self) -> None:
        shutil.rmtree(self.root)
        shutil.copytree(self.pristine, self.root, symlinks=True)

    def snapshot(self) -> dict[str, bytes]:
        files = {}
        for path in sorted(self.root.rglob("*")):
            rel = path.relative_to(self.root).as_posix()
            if path.is_symlink():
                files[rel] = b"-> " + os.fsencode(os.readlink(path))
            elif path.is_file():
                files[rel] = path.read_bytes()
        return files

    def damage(self, before: dict[str, bytes], command: str, argv: list[str]) -> list[str]:
        """The protected files that changed or vanished, and temporaries left behind."""
        after = self.snapshot()
        allowed = self._allowed(command, argv)
        lost = [f for f, data in before.items() if after.get(f) != data and not any(_under(f, a) for a in allowed)]
        left = [f for f in after if f not in before and Path(f).name.startswith(".") and "-" in Path(f).name]
        return lost + [f"temporary left: {f}" for f in left]

    def _allowed(self, command: str, argv: list[str]) -> list[str]:
        """The sandbox entries this command line may legitimately replace."""
        leading = []
        for a in argv[1:]:
            if a.startswith("-"):
                break
            leading.append(a)
        specs = [Path(a).stem for a in leading]
        inputs = [(self.root / a).resolve() for a in leading]
        owners = {"gen": ("generate", "planar"), "other": ("generate", "buehler"), "plots": ("plot", "planar")}
        allowed = []
        for option, value in zip(argv, argv[1:]):
            value = value.rstrip("/")
            path = self.root / value
            if option == "--json" and value and path.is_file() and not path.is_symlink() \
                    and path.resolve() not in inputs:
                allowed.append(value)
            if option in ("--out", "--plot") and value in owners:
                kind, name = owners[value]
                mine = ("generate" if option == "--out" else "plot") == kind
                if mine and specs == [name]:
                    allowed.append(value)
        return allowed


def _under(path: str, entry: str) -> bool:
    return path == entry or path.startswith(entry + "/")


@contextlib.contextmanager
def _alarm(seconds: int):
    def ring(signum, frame):
        raise Hang(f"no answer after {seconds} s")

    previous = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run(box: Sandbox, argv: list[str], capsys) -> Outcome:
    """``nfgen ARGV`` in the sandbox, in-process; a hang raises `Hang`."""
    from nfgen.cli import main

    cwd = os.getcwd()
    os.chdir(box.root)
    try:
        with _alarm(HANG_SECONDS):
            try:
                code = main(argv)
            except SystemExit as exc:          # argparse's own refusals (a choice not offered)
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        os.chdir(cwd)
    captured = capsys.readouterr()
    return Outcome(code, captured.out, captured.err)


@functools.lru_cache(maxsize=None)
def _derived(path: str, text: bytes, targets: tuple):
    warnings: list = []
    spec, files = _REAL_GENERATE_FILE[0](path, targets, warnings)
    return spec, files, tuple(warnings)


_REAL_GENERATE_FILE: list = []


def cache_derivations(monkeypatch) -> None:
    """One derivation per spec and targets per test process: the fuzz attacks the command line,
    not SymPy (every other test derives the specs for real)."""
    import nfgen.pipeline

    if not _REAL_GENERATE_FILE:
        _REAL_GENERATE_FILE.append(nfgen.pipeline.generate_file)
    real = _REAL_GENERATE_FILE[0]

    def generate_file(path, targets=nfgen.pipeline.DEFAULT_TARGETS, warnings=None):
        resolved = Path(path).resolve()
        if not resolved.is_file():
            return real(path, targets, warnings)
        spec, files, found = _derived(str(resolved), resolved.read_bytes(), tuple(targets))
        if warnings is not None:
            warnings.extend(found)
        return spec, dict(files)

    monkeypatch.setattr(nfgen.pipeline, "generate_file", generate_file)


#: Destinations a fuzzed command line names: (places a command may write, the sandbox's entries
#: it may not or only sometimes, odd places).
PATHS = (["new.json", "newdir", "empty", "existing.json", "empty/r.json"],
         ["gen", "plots", "other", "notes", "link.json", "specs/planar.yaml", "victim.txt", "missing/dir/r.json",
          ".", "gen/planar.json", "notes/todo.txt", "", "plots/r.json", "/dev/null", "gen/"])


def command_lines(rng, pools: dict, n: int, *, always=(), p=0.35, clean=0.5) -> list[list[str]]:
    """``n`` seeded command lines.  ``pools`` maps an option to (good values, bad values); each
    option is present with probability ``p`` (those in ``always`` every time).  A share ``clean``
    of the lines draws good values only (they still combine into lines that must be refused, and
    they reach the work); the others draw from both."""
    lines = []
    for _ in range(n):
        tidy = rng.random() < clean
        argv = []
        for option, (good, bad) in pools.items():
            if option == "SPEC":
                continue
            if option in always or rng.random() < p:
                values = list(good) if tidy else list(good) + list(bad)
                if not values:
                    continue
                value = values[rng.integers(len(values))]
                argv += [option] if value is None else [option, str(value)]
        good, bad = pools["SPEC"]
        specs = list(good) if tidy else list(good) + list(bad)
        lines.append(list(specs[rng.integers(len(specs))]) + argv)
    return lines


def attack(box: Sandbox, command: str, argv: list[str], capsys) -> tuple[str | None, int | None]:
    """(what went wrong with one command line, None if it answered properly; its exit code): a
    traceback, an exit code other than 0, 1, 2, a file lost, a hang."""
    before = box.snapshot()
    try:
        outcome = run(box, argv, capsys)
    except Hang as exc:
        box.reset()
        return f"hang: {exc}", None
    except Exception as exc:                    # noqa: BLE001 -- the point is to catch everything
        box.reset()
        return f"exception {type(exc).__name__}: {exc}", None
    problems = []
    if "Traceback" in outcome.err or "Traceback" in outcome.out:
        problems.append("a traceback:\n" + outcome.err[-2000:])
    if outcome.code not in (0, 1, 2):
        problems.append(f"exit code {outcome.code}")
    if outcome.code == 2 and "error" not in outcome.err:
        problems.append(f"exit 2 without a message: {outcome.err!r}")
    lost = box.damage(before, command, argv)
    if lost:
        problems.append(f"files lost or overwritten: {lost}")
    if outcome.code != 2 or lost or before != box.snapshot():
        box.reset()
    return "; ".join(problems) or None, outcome.code


def fuzz(box: Sandbox, command: str, lines, capsys, worked=(0,)) -> tuple[list, int]:
    """Every command line attacked: (the failures with their lines, how many reached the work,
    i.e. exited with a code in ``worked``)."""
    failures, reached = [], 0
    for argv in lines:
        problem, code = attack(box, command, [command, *argv], capsys)
        reached += code in worked
        if problem:
            failures.append((argv, problem))
    return failures, reached


def refused(box: Sandbox, capsys, argv: list[str], words) -> str:
    """``nfgen ARGV`` exits 2 with a fix, every one of ``words`` and no traceback, and changes
    nothing in the sandbox; its message."""
    before = box.snapshot()
    outcome = run(box, argv, capsys)
    assert outcome.code == 2, (argv, outcome)
    assert "fix:" in outcome.err and "Traceback" not in outcome.err, outcome.err
    assert all(w in outcome.err for w in words), (words, outcome.err)
    assert box.snapshot() == before, "a refused command changed the sandbox"
    return outcome.err
