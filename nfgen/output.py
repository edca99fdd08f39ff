"""Writing generated files atomically, and comparing them with what is on disk.

A generated tree is written into a fresh temporary directory beside its destination and then
swapped into place with one rename, so an error or an interruption at any point leaves the
previous output as it was (never a half-written directory or file).

nfgen never deletes a file it did not write: it replaces a directory only if the directory is
empty or holds nothing but the files of one earlier nfgen output (recognised by its manifest),
and refuses anything else (a directory of the user's, a regular file, a symbolic link) with a
`UsageError` naming what it would have removed.  Temporaries carry the writer's process id, so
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


def _ours(directory: Path) -> tuple[set[str], list[str]]:
    """(names nfgen wrote in ``directory``, names it did not): nfgen's are those of the one
    manifest NAME.json found there (an object with nfgen's keys) and NAME's other outputs."""
    entries = sorted(os.listdir(directory))
    plots = _plots_index(directory)
    if plots is not None:
        mine = {e for e in entries if e in plots and (directory / e).is_file() and not (directory / e).is_symlink()}
        return mine, [e for e in entries if e not in mine]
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
        return set(), entries
    name = manifests[0]
    ours = {name + suffix for suffix in OUTPUT_SUFFIXES}
    mine = {e for e in entries if e in ours and (directory / e).is_file() and not (directory / e).is_symlink()}
    return mine, [e for e in entries if e not in mine]


def _plots_index(directory: Path) -> set[str] | None:
    """The names an earlier `nfgen simulate --plot` wrote in ``directory`` (its index and the
    figures the index lists), or None where there is no such index."""
    index = directory / PLOTS_INDEX
    if not index.is_file() or index.is_symlink():
        return None
    try:
        data = json.loads(index.read_bytes()[:1_000_000])
    except (ValueError, OSError):
        return None
    if not (isinstance(data, dict) and "nfgen_version" in data and isinstance(data.get("plots"), list)):
        return None
    return {PLOTS_INDEX} | {n for n in data["plots"] if isinstance(n, str) and "/" not in n and n.endswith(".png")}


def check_file(path: Path, what: str = "--json") -> None:
    """Refuse (UsageError) a file destination that is a directory or a symbolic link: called
    before any work, so that a command fails before it runs, not after."""
    path = Path(path)
    if path.is_symlink() or path.is_dir():
        raise UsageError(f"error: {what} {path}: is a {'symbolic link' if path.is_symlink() else 'directory'}; "
                         f"nfgen writes a regular file there and will not replace it\n"
                         f"    fix: give the name of a file (e.g. {what} results.json)")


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
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def check_destination(out_dir: Path, option: str = "--out") -> None:
    """Refuse (UsageError, nothing written) a destination that nfgen may not replace."""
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
    for parent in out_dir.parents:
        if parent.exists() or parent.is_symlink():
            if not parent.is_dir():
                raise UsageError(f"error: {option} {text}: {parent} is not a directory\n    fix: give a path under a directory")
            break
    if out_dir.is_dir():
        try:
            _, foreign = _ours(out_dir)
        except OSError as exc:
            raise UsageError(f"error: {option} {text}: cannot read it ({exc.strerror})\n    fix: check its permissions") from None
        if foreign:
            shown = ", ".join(foreign[:8]) + (f" and {len(foreign) - 8} more" if len(foreign) > 8 else "")
            raise UsageError(f"error: {option} {text}: the directory holds files nfgen did not write ({shown}); "
                             f"replacing it would delete them\n    fix: give a new or empty directory, or the directory "
                             f"of an earlier nfgen output of this spec")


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


def write_tree(out_dir: Path, files: dict[str, str | bytes], option: str = "--out") -> None:
    """Make ``out_dir`` hold exactly ``files`` (name -> text, or bytes for a figure), atomically
    (see the module doc)."""
    out_dir = Path(out_dir)
    check_destination(out_dir, option)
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
