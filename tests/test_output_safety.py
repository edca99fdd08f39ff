"""nfgen never deletes a file it did not write, refuses odd destinations with exit 2 and no
traceback, cleans up after interruptions, and `check` sees every byte (issue 9)."""

import os
import signal
import subprocess
import sys
import time

import pytest

from nfgen.cli import main
from support import ROOT

PLANAR = ROOT / "specs" / "planar.yaml"


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "nfgen", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def snapshot(directory):
    return {p.relative_to(directory): (p.read_bytes() if p.is_file() and not p.is_symlink() else os.readlink(p)
                                       if p.is_symlink() else None)
            for p in sorted(directory.rglob("*"))}


def test_out_on_a_directory_of_user_files_deletes_nothing(tmp_path, capsys):
    """`--out specs` used to delete specs/planar.yaml and an unrelated notes.txt."""
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "planar.yaml").write_bytes(PLANAR.read_bytes())
    (specs / "notes.txt").write_text("mine\n")
    before = snapshot(tmp_path)
    assert main(["generate", str(specs / "planar.yaml"), "--out", str(specs)]) == 2
    err = capsys.readouterr().err
    assert "planar.yaml" in err and "input" in err and "fix:" in err       # the spec itself is an input
    assert snapshot(tmp_path) == before
    (specs / "planar.yaml").rename(tmp_path / "planar.yaml")
    before = snapshot(tmp_path)
    assert main(["generate", str(tmp_path / "planar.yaml"), "--out", str(specs)]) == 2
    err = capsys.readouterr().err
    assert "notes.txt" in err and "nfgen did not write" in err and "fix:" in err
    assert snapshot(tmp_path) == before


def test_a_stale_file_beside_an_earlier_output_is_not_deleted(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["generate", str(PLANAR), "--out", str(out)]) == 0
    (out / "stale.txt").write_text("mine\n")
    before = snapshot(tmp_path)
    assert main(["generate", str(PLANAR), "--out", str(out)]) == 2
    assert "stale.txt" in capsys.readouterr().err
    assert snapshot(tmp_path) == before
    (out / "stale.txt").unlink()
    (out / "planar.py").write_text("# an old generation\n")
    assert main(["generate", str(PLANAR), "--out", str(out), "--target", "python"]) == 0   # nfgen's own files
    assert sorted(p.name for p in out.iterdir()) == ["planar.json", "planar.py"]


@pytest.mark.parametrize("kind", ["file", "symlink to a directory", "dangling symlink", "dot", "empty", "under a file",
                                  "too long", "proc"])
def test_odd_destinations_are_refused_cleanly(tmp_path, kind):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "keep.txt").write_text("mine\n")
    (tmp_path / "file").write_text("mine\n")
    os.symlink("data", tmp_path / "link")
    os.symlink("nowhere", tmp_path / "dangling")
    out = {"file": "file", "symlink to a directory": "link", "dangling symlink": "dangling", "dot": ".", "empty": "",
           "under a file": "file/sub", "too long": "a" * 300, "proc": "/proc/nfgen-out"}[kind]
    before = snapshot(tmp_path)
    result = run("generate", str(PLANAR), "--out", out, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and "error: --out" in result.stderr and "fix:" in result.stderr
    assert snapshot(tmp_path) == before


def test_sigterm_during_generation_leaves_the_old_output_and_no_temporary(tmp_path):
    out = tmp_path / "out"
    assert main(["generate", str(PLANAR), "--out", str(out)]) == 0
    before = snapshot(tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "nfgen", "generate", str(ROOT / "specs" / "puma560.yaml"),
                             str(PLANAR), "--out", str(tmp_path / "both")], stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert snapshot(tmp_path) == before


def test_a_later_run_removes_the_temporaries_of_a_killed_one(tmp_path):
    parent = tmp_path / "gen"
    parent.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = parent / f".planar.new-{dead.pid}-abc123"
    stale.mkdir()
    (stale / "planar.py").write_text("half")
    alive = parent / f".planar.new-{os.getppid()}-def456"       # a live owner: left alone
    alive.mkdir()
    assert main(["generate", str(PLANAR), "--out", str(parent / "planar")]) == 0
    assert not stale.exists() and alive.exists()


def test_check_sees_line_ends_and_invalid_bytes(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["generate", str(PLANAR), "--out", str(out)]) == 0
    assert main(["check", str(PLANAR), "--out", str(out)]) == 0
    header = out / "planar.h"
    text = header.read_bytes()
    for damaged in (text.replace(b"\n", b"\r", 1), text.replace(b"\n", b"\r\n"), text[:100] + b"\xff" + text[101:]):
        header.write_bytes(damaged)
        capsys.readouterr()
        assert main(["check", str(PLANAR), "--out", str(out)]) == 1
        captured = capsys.readouterr()
        assert "out of date" in captured.err and "Traceback" not in captured.err
    header.write_bytes(text)
    assert main(["check", str(PLANAR), "--out", str(out)]) == 0
