"""Writing generated files atomically, and comparing them with what is on disk.

A generated tree is written into a fresh temporary directory beside its destination and then
swapped into place with one rename, so an error or an interruption at any point leaves the
previous output as it was (never a half-written directory or file).

This module is the one output policy of every command that writes (`generate --out`,
`simulate --plot/--json`, `verify --json`, `bench --json`), and each command checks its
destinations here before any work starts:

- a file (`check_file`) is written atomically, never through a symbolic link, never over one of
  the command's inputs, and only where its directory exists or can be made;
- a directory (`check_destination`) is replaced only when it is empty or holds nothing but this
  command's own earlier output for this spec: a generated output recognised by its manifest
  (`generate`), a figure set by its `plots.json` index (`simulate --plot`);

anything else -- a directory of the user's, another spec's output, the other command's output, a
regular file, a symbolic link -- is refused with a `UsageError` (exit 2) naming what would have
been lost.  Temporaries carry the writer's process id, so
a later run removes the ones whose writer is gone (a SIGKILL leaves them behind).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import difflib
import json
import os
import re
import shutil
import tempfile
from pathlib import Path

from nfgen.errors import UsageError
from nfgen.processes import check_interrupted

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100
#: What nfgen writes for a spec named NAME (the targets' files and the manifest).
OUTPUT_SUFFIXES = (".py", "_batch.py", ".h", ".c", ".json")
#: The index `nfgen simulate --plot DIR` writes beside its figures: {"nfgen_version", "plots": [names]}.
PLOTS_INDEX = "plots.json"
_TEMPORARY = re.compile(r"\A\.(?P<name>.+)\.(?:new|old)-(?P<pid>\d+)-[A-Za-z0-9_]+\Z")


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0


def _contents(directory: Path) -> tuple[str | None, str | None, set[str], list[str]]:
    """(kind, spec, names nfgen wrote, names it did not) of ``directory``: kind "generate" where
    it holds one manifest NAME.json (an object with nfgen's keys) and spec NAME, "plot" where it
    holds a `plots.json` index (spec as the index names it), None where neither."""
    entries = sorted(os.listdir(directory))
    plots = _plots_index(directory)
    if plots is not None:
        names, spec = plots
        mine = {e for e in entries if e in names and (directory / e).is_file() and not (directory / e).is_symlink()}
        return "plot", spec, mine, [e for e in entries if e not in mine]
    manifests = []
    for entry in entries:
        if entry.endswith(".json") and (directory / entry).is_file() and not (directory / entry).is_symlink():
            try:
                data = json.loads((directory / entry).read_bytes()[:4_000_000])
            except (ValueError, OSError):
                continue
            if isinstance(data, dict) and {"name", "spec_sha256", "nfgen_version"} <= set(data) \
                    and f"{data['name']}.json" == entry:
                manifests.append(data["name"])
    if len(manifests) != 1:
        return None, None, set(), entries
    name = manifests[0]
    ours = {name + suffix for suffix in OUTPUT_SUFFIXES}
    mine = {e for e in entries if e in ours and (directory / e).is_file() and not (directory / e).is_symlink()}
    return "generate", name, mine, [e for e in entries if e not in mine]


def _plots_index(directory: Path) -> tuple[set[str], str | None] | None:
    """(the names an earlier `nfgen simulate --plot` wrote in ``directory``: its index and the
    figures the index lists; the spec the index names), or None where there is no such index."""
    index = directory / PLOTS_INDEX
    if not index.is_file() or index.is_symlink():
        return None
    try:
        data = json.loads(index.read_bytes()[:1_000_000])
    except (ValueError, OSError):
        return None
    if not (isinstance(data, dict) and "nfgen_version" in data and isinstance(data.get("plots"), list)):
        return None
    names = {PLOTS_INDEX} | {n for n in data["plots"] if isinstance(n, str) and "/" not in n and n.endswith(".png")}
    return names, data.get("spec") if isinstance(data.get("spec"), str) else None


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def _within(path: Path, directory: Path) -> bool:
    try:
        return path.resolve().is_relative_to(directory.resolve())
    except OSError:
        return False


def check_file(path: Path, what: str = "--json", inputs=()) -> None:
    """Refuse (UsageError) a file destination nfgen may not write: a directory, a symbolic link,
    one of the command's ``inputs``, or a place whose directory cannot be made.  Called before any
    work, so that a command fails before it runs, not after."""
    path = Path(path)
    if str(path) in ("", "."):
        raise UsageError(f"error: {what} {str(path)!r}: expected the name of a file\n    fix: e.g. {what} results.json")
    if any(len(part.encode()) > 255 for part in path.parts):
        raise UsageError(f"error: {what} {path}: a path component is longer than the file system allows (255 bytes)\n"
                         f"    fix: choose a shorter name")
    if path.is_symlink() or path.is_dir():
        raise UsageError(f"error: {what} {path}: is a {'symbolic link' if path.is_symlink() else 'directory'}; "
                         f"nfgen writes a regular file there and will not replace it\n"
                         f"    fix: give the name of a file (e.g. {what} results.json)")
    if path.exists() and not path.is_file():
        raise UsageError(f"error: {what} {path}: is not a regular file; nfgen will not replace it\n"
                         f"    fix: give the name of a new or regular file")
    for source in inputs:
        if _same_file(path, Path(source)):
            raise UsageError(f"error: {what} {path}: is the input {source}; writing the report there would destroy "
                             f"it\n    fix: give another file name, e.g. {what} report.json")
    for parent in path.parents:
        if parent.exists() or parent.is_symlink():
            if not parent.is_dir():
                raise UsageError(f"error: {what} {path}: {parent} is not a directory\n"
                                 f"    fix: give a path under a directory")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise UsageError(f"error: {what} {path}: cannot write under {parent} (permission denied)\n"
                                 f"    fix: choose a directory you can write to")
            break


def json_ready(x):
    """x for json.dumps: numpy scalars and arrays as Python numbers and lists, every non-finite
    number (a margin of -inf once a feature is behind the camera) as None."""
    import math

    import numpy as np

    if isinstance(x, dict):
        return {k: json_ready(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_ready(v) for v in x]
    if isinstance(x, np.ndarray):
        return json_ready(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def write_json(path: Path, data, what: str = "--json") -> None:
    """``data`` as indented JSON (`json_ready`), written atomically (`write_file`)."""
    write_file(path, json.dumps(json_ready(data), indent=1, allow_nan=False) + "\n", what)


def write_file(path: Path, text: str, what: str = "--json") -> None:
    """Write ``text`` to ``path`` atomically (a temporary beside it, then one rename): an error or
    an interruption leaves the previous file as it was.  Refuses a directory or a symbolic link."""
    path = Path(path)
    check_file(path, what)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.new-{os.getpid()}-", dir=path.parent)
    except OSError as exc:
        raise UsageError(f"error: {what} {path}: cannot write there ({exc.strerror or exc})\n"
                         f"    fix: choose a file you can write") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        check_interrupted()
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def check_destination(out_dir: Path, option: str = "--out", owner: tuple[str, str] | None = None,
                      inputs=()) -> None:
    """Refuse (UsageError, nothing written) a destination that nfgen may not replace.  ``owner``
    is (kind, spec name) of what the command writes there: ("generate", NAME) or ("plot", NAME);
    a directory is then replaced only when empty or holding that command's earlier output of that
    spec.  ``inputs`` (the command's input files) must not lie inside it."""
    out_dir = Path(out_dir)
    text = str(out_dir)
    if text in ("", "."):
        raise UsageError(f"error: {option} {text!r}: nfgen replaces its output directory as a whole, so it needs a "
                         f"directory of its own, not the current one\n    fix: give a new or empty directory, "
                         f"e.g. --out generated/NAME")
    if any(len(part.encode()) > 255 for part in out_dir.parts):
        raise UsageError(f"error: {option} {text}: a path component is longer than the file system allows (255 bytes)\n"
                         f"    fix: choose a shorter name")
    if out_dir.is_symlink():
        raise UsageError(f"error: {option} {text}: is a symbolic link; nfgen would replace it by a directory\n"
                         f"    fix: give the directory the link points to, or a new path")
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError(f"error: {option} {text}: is an existing file, not a directory; nfgen will not replace it\n"
                         f"    fix: give a new or empty directory")
    for source in inputs:
        if _within(Path(source), out_dir):
            raise UsageError(f"error: {option} {text}: holds the input {source}; replacing the directory would delete "
                             f"it\n    fix: write the output somewhere else")
    for parent in out_dir.parents:
        if parent.exists() or parent.is_symlink():
            if not parent.is_dir():
                raise UsageError(f"error: {option} {text}: {parent} is not a directory\n    fix: give a path under a directory")
            break
    if not out_dir.is_dir():
        return
    try:
        kind, spec, mine, foreign = _contents(out_dir)
    except OSError as exc:
        raise UsageError(f"error: {option} {text}: cannot read it ({exc.strerror})\n    fix: check its permissions") from None
    if foreign:
        shown = ", ".join(foreign[:8]) + (f" and {len(foreign) - 8} more" if len(foreign) > 8 else "")
        raise UsageError(f"error: {option} {text}: the directory holds files nfgen did not write ({shown}); "
                         f"replacing it would delete them\n    fix: give a new or empty directory, or the directory "
                         f"of an earlier nfgen output of this spec")
    if owner is None or not mine:
        return
    want_kind, want_spec = owner
    what = {"generate": "the generated code", "plot": "the figures of nfgen simulate --plot"}
    if kind != want_kind:
        raise UsageError(f"error: {option} {text}: holds {what[kind]} of {spec} ({', '.join(sorted(mine)[:4])}"
                         f"{' ...' if len(mine) > 4 else ''}); writing {what[want_kind]} there would delete them\n"
                         f"    fix: give a new or empty directory")
    if spec is not None and spec != want_spec:
        raise UsageError(f"error: {option} {text}: holds {what[kind]} of another spec, {spec!r}, not of "
                         f"{want_spec!r}; replacing it would delete them\n"
                         f"    fix: give a new or empty directory, or that spec's own (e.g. {option} {out_dir.parent / want_spec})")


def remove_stale_temporaries(parent: Path, name: str) -> None:
    """Remove `.NAME.new-PID-*` / `.NAME.old-PID-*` left in ``parent`` by a writer that is gone."""
    try:
        entries = os.listdir(parent)
    except OSError:
        return
    for entry in entries:
        m = _TEMPORARY.match(entry)
        if not m or m.group("name") != name:
            continue
        pid = int(m.group("pid"))
        if pid == os.getpid() or _alive(pid):
            continue
        path = parent / entry
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_tree(out_dir: Path, files: dict[str, str | bytes], option: str = "--out",
               owner: tuple[str, str] | None = None) -> None:
    """Make ``out_dir`` hold exactly ``files`` (name -> text, or bytes for a figure), atomically
    (see the module doc)."""
    out_dir = Path(out_dir)
    check_destination(out_dir, option, owner)
    parent = out_dir.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(parent, out_dir.name)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.new-{os.getpid()}-", dir=parent))
    except OSError as exc:
        raise UsageError(f"error: {option} {out_dir}: cannot write there ({exc.strerror or exc})\n"
                         f"    fix: choose a directory you can write to") from None
    try:
        for name, text in sorted(files.items()):
            if isinstance(text, bytes):
                (tmp / name).write_bytes(text)
                continue
            with open(tmp / name, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o755)
        check_interrupted()
        if not out_dir.exists():
            os.rename(tmp, out_dir)
            return
        if _exchange(tmp, out_dir):
            shutil.rmtree(tmp)  # tmp now holds the previous output
            return
        # fallback: two renames; the old tree is kept until the new one is in place
        old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-{os.getpid()}-", dir=parent))
        os.rmdir(old)
        os.rename(out_dir, old)
        os.rename(tmp, out_dir)
        shutil.rmtree(old)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise UsageError(f"error: {option} {out_dir}: cannot write there ({exc.strerror or exc})\n"
                         f"    fix: choose a directory you can write to") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def diff_tree(out_dir: Path, files: dict[str, str]) -> str:
    """A unified diff from what is in ``out_dir`` to ``files``; empty when they are byte for byte
    the same (a carriage return or an undecodable byte on disk is a difference)."""
    out_dir = Path(out_dir)
    chunks = []
    on_disk = sorted(p.name for p in out_dir.iterdir() if p.is_file()) if out_dir.is_dir() else []
    for name in sorted(set(files) | set(on_disk)):
        path = out_dir / name
        old_bytes = path.read_bytes() if path.is_file() else b""
        new = files.get(name, "")
        if old_bytes == new.encode("utf-8"):
            continue
        old = old_bytes.decode("utf-8", errors="replace")
        before = chunks[:]
        chunks.extend(difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                           fromfile=str(path) if path.is_file() else "/dev/null",
                                           tofile=f"{path} (generated)" if name in files else "/dev/null"))
        if chunks == before:   # the lines agree as text: the bytes differ in line ends or encoding
            chunks.append(f"--- {path}\n+++ {path} (generated)\n@@ bytes differ: line endings or an invalid byte @@\n")
        if chunks and not chunks[-1].endswith("\n"):
            chunks.append("\n")
    return "".join(chunks)
