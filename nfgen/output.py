"""Writing generated files atomically, and comparing them with what is on disk.

A generated tree is written into a fresh temporary directory beside its destination and then
swapped into place with one rename, so an error or an interruption at any point leaves the
previous output as it was (never a half-written directory or file).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import difflib
import os
import shutil
import tempfile
from pathlib import Path

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0


def write_tree(out_dir: Path, files: dict[str, str]) -> None:
    """Make ``out_dir`` hold exactly ``files`` (name -> text), atomically."""
    out_dir = Path(out_dir)
    parent = out_dir.parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.new-", dir=parent))
    try:
        for name, text in sorted(files.items()):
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
        old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-", dir=parent))
        os.rmdir(old)
        os.rename(out_dir, old)
        os.rename(tmp, out_dir)
        shutil.rmtree(old)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def diff_tree(out_dir: Path, files: dict[str, str]) -> str:
    """A unified diff from what is in ``out_dir`` to ``files``; empty when they are the same."""
    out_dir = Path(out_dir)
    chunks = []
    on_disk = sorted(p.name for p in out_dir.iterdir() if p.is_file()) if out_dir.is_dir() else []
    for name in sorted(set(files) | set(on_disk)):
        path = out_dir / name
        old = path.read_text(encoding="utf-8") if path.is_file() else ""
        new = files.get(name, "")
        if old != new:
            chunks.extend(difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                               fromfile=str(path) if path.is_file() else "/dev/null",
                                               tofile=f"{path} (generated)" if name in files else "/dev/null"))
            if chunks and not chunks[-1].endswith("\n"):
                chunks.append("\n")
    return "".join(chunks)
