"""Specs an attacker would write (issue 9): each is refused with exit 2, a position, the key and a
fix, without a traceback, a hang or a file written."""

import os
import re
import subprocess
import sys

import pytest

from nfgen.cli import main
from support import ROOT, without_dynamics

PLANAR = (ROOT / "specs" / "planar.yaml").read_text()
BUEHLER = (ROOT / "specs" / "buehler.yaml").read_text()
SPATIAL = (ROOT / "specs" / "spatial.yaml").read_text()


def refused(tmp_path, capsys, text=None, *, path=None, where=None, key=None, words=()):
    spec = path or tmp_path / "bad.yaml"
    if text is not None:
        spec.write_bytes(text if isinstance(text, bytes) else text.encode())
    out = tmp_path / "out"
    rc = main(["generate", str(spec), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert not out.exists() and "Traceback" not in err and "fix:" in err
    if where is not None:
        assert f":{where[0]}:{where[1]}: error:" in err or re.search(rf":{where[0]}:\d+: error:", err), err
    if key is not None:
        assert f"error: {key}:" in err, err
    for w in words:
        assert w in err, err
    return err


@pytest.mark.parametrize("flow", [False, True])
def test_deep_nesting_is_refused_with_a_position(tmp_path, capsys, flow):
    depth = 900
    body = ("[" * depth + "]" * depth) if flow else "\n" + "".join("  " * i + "a:\n" for i in range(1, depth))
    refused(tmp_path, capsys, f"name: x\nconfiguration: {body}\n", words=["nested more than 64 levels"])


def test_a_self_referential_alias_is_refused_at_the_alias(tmp_path, capsys):
    refused(tmp_path, capsys, "name: x\nconfiguration: &a [*a]\n", where=(2, 16), words=["a cycle"])


def test_a_tagged_key_is_refused(tmp_path, capsys):
    refused(tmp_path, capsys, PLANAR.replace("  k: 5", "  !!python/str k: 5"), words=["not allowed on a key"])


def test_a_control_character_is_reported_where_it_is(tmp_path, capsys):
    text = PLANAR.replace("  k: 5", "  k: 5\x01")
    line = text[:text.index("\x01")].count("\n") + 1
    err = refused(tmp_path, capsys, text, where=(line, None), words=["U+0001"])
    assert "<unicode string>" not in err


def test_invalid_utf8_is_reported_on_its_line(tmp_path, capsys):
    data = PLANAR.encode().replace(b"kind: se2", b"kind: se\xff2")
    line = data[:data.index(b"\xff")].count(b"\n") + 1
    refused(tmp_path, capsys, data, where=(line, None), words=["not UTF-8", "0xff"])


def test_a_byte_order_mark_inside_a_key_is_shown(tmp_path, capsys):
    text = PLANAR.replace("collars:", "coll\ufeffars:")
    line = text[:text.index("\ufeff")].count("\n") + 1
    refused(tmp_path, capsys, text, where=(line, None), words=["byte-order mark"])


def test_an_upper_case_key_gets_a_suggestion(tmp_path, capsys):
    refused(tmp_path, capsys, PLANAR.replace("  collars:", "  COLLARS:"), key="model_space.COLLARS",
            words=["did you mean `collars`?"])


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "fifo", "directory"])
def test_devices_pipes_and_directories_are_refused_at_once(tmp_path, device):
    if device == "fifo":
        os.mkfifo(tmp_path / "fifo")          # no writer: reading it would block forever
        device = str(tmp_path / "fifo")
    elif device == "directory":
        device = str(tmp_path)
    result = subprocess.run([sys.executable, "-m", "nfgen", "validate", device], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2 and "not a regular file" in result.stderr and "Traceback" not in result.stderr


def test_a_large_file_is_refused_without_reading_it_all(tmp_path, capsys):
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:
        fh.write(b"name: x\n" + b"#" * 5_000_000 + b"\n")
    refused(tmp_path, capsys, path=big, words=["larger than 1000000 bytes"])


@pytest.mark.parametrize("value,words", [("q1+.", ["expected a number, a parameter or joint name"]),
                                         ("q1 + ..1", ["expected a number, a parameter or joint name"]),
                                         ("q1 + 1e999", ["not a finite number"]),
                                         ("q1 - 5e7", ["magnitude at most"])])
def test_bad_kinematic_values_are_refused_where_written(tmp_path, capsys, value, words):
    text = BUEHLER.replace("    - rot_z: q1", f"    - rot_z: {value}")
    line = text[:text.index(value)].count("\n") + 1
    refused(tmp_path, capsys, text, where=(line, None), key="configuration.transforms[0].rot_z", words=words)


def test_a_non_finite_parameter_sum_is_refused_where_written(tmp_path, capsys):
    text = BUEHLER.replace("    - trans_x: delta", "    - trans_x: delta + 1e999")
    refused(tmp_path, capsys, text, key="configuration.transforms[1].trans_x", words=["not a finite number"])


@pytest.mark.parametrize("old,new,key,words", [
    ("  q: [0.0, 2.0, 0.0]", "  q: [2.0, 0.0, 0.0]", "goal.q", ["not inside the safe set D"]),        # complex margins
    ("collars: [20.0, 20.0]", "collars: [264, 264]", "model_space.collars[0]", ["leaves nothing of a box 528 wide"]),
])
def test_goals_and_collars_that_made_complex_numbers_are_refused(tmp_path, capsys, old, new, key, words):
    text = (PLANAR if "2.0, 0.0" in old else BUEHLER).replace(old, new)
    refused(tmp_path, capsys, text, key=key, words=words)


def test_a_degenerate_field_of_view_is_refused(tmp_path, capsys):
    refused(tmp_path, capsys, SPATIAL.replace("y_max: [640.0, 480.0]", "y_max: [640.0, 4.8e-298]"), key="camera.fov",
            words=["field of view spans 0 rad along y"])


def test_names_of_nfgens_own_symbols_and_tiny_steps_are_refused(tmp_path, capsys):
    refused(tmp_path, capsys, BUEHLER.replace("  varrho: 0.5 ", "  y0: 0.1\n  varrho: 0.5 "), key="parameters.y0",
            words=["named like one of nfgen's own symbols"])
    refused(tmp_path, capsys, SPATIAL.replace("  Kd: 1.0", "  Kd: 1.0\n  step: 5.0e-324"), key="controller.step",
            words=[">= 1e-06"])


def test_long_chains_are_bounded(tmp_path, capsys):
    """Many copies of the Buehler transforms: refused at once beyond the cap, and below it the work
    stays bounded (the frame before each joint is a named intermediate)."""
    block = "    - rot_z: q1\n    - trans_x: delta\n    - rot_x: q2\n"
    refused(tmp_path, capsys, BUEHLER.replace(block, block * 17), key="configuration.transforms",
            words=["more than 48 elementary transforms"])
    spec = tmp_path / "long.yaml"
    spec.write_text(without_dynamics(BUEHLER).replace(block, block * 12))
    result = subprocess.run([sys.executable, "-m", "nfgen", "validate", str(spec)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode in (0, 2) and "Traceback" not in result.stderr
    # a valid chain at the cap (the waist written as 45 rotations: 48 transforms) generates; it took
    # 161 s at 12 transforms before the frames' derivatives were taken in closed form (8 s here)
    spec.write_text(without_dynamics(BUEHLER).replace("    - rot_z: q1\n", "    - rot_z: q1\n" * 45))
    result = subprocess.run([sys.executable, "-m", "nfgen", "generate", str(spec), "--out", str(tmp_path / "long")],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
