"""`nfgen generate` attacked (issue 32): what `--out` may replace, and a seeded fuzz of its command
line.  (tests/README.md lists what is attacked where; test_output_safety.py and
test_reliability.py hold the atomic writes and the hostile specs.)"""

from __future__ import annotations

import numpy as np
import pytest

from cli_sandbox import PATHS, Sandbox, cache_derivations, command_lines, fuzz, refused, run

PLANAR, BUEHLER = "specs/planar.yaml", "specs/buehler.yaml"


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    return Sandbox.build(tmp_path_factory.mktemp("generate") / "box")


@pytest.fixture(autouse=True)
def cached(monkeypatch):
    cache_derivations(monkeypatch)


@pytest.mark.parametrize("argv, words", [
    ([PLANAR, "--out", "plots"], ["plots", "summary.png"]),          # deleted the figures
    ([PLANAR, "--out", "other"], ["buehler"]),                      # another spec's output
    ([PLANAR, "--out", "notes"], ["todo.txt"]),
    ([PLANAR, "--out", "link.json"], ["symbolic link"]),
    ([PLANAR, "--out", "victim.txt"], ["victim.txt"]),
    ([PLANAR, "--out", "specs"], ["input"]),
])
def test_out_replaces_only_its_own_output(box, capsys, argv, words):
    refused(box, capsys, ["generate", *argv], words)


def test_out_over_its_own_earlier_output(box, capsys):
    (box.root / "gen" / "planar.c").write_text("/* stale */\n")
    outcome = run(box, ["generate", PLANAR, "--out", "gen"], capsys)
    assert outcome.code == 0, outcome.err
    assert (box.root / "gen" / "planar.c").read_text() != "/* stale */\n"
    box.reset()


POOLS = {             # option: (good values, bad values)
    "SPEC": ([[PLANAR]] * 4 + [[BUEHLER]] * 2, [["specs/missing.yaml"], ["victim.txt"], [PLANAR, PLANAR],
                                                [PLANAR, BUEHLER], ["notes"], ["link.json"]]),
    "--out": (PATHS[0] + ["gen", "other"], PATHS[1]),
    "--target": (["python", "c", "python-batch"], ["fortran", ""]),
}


@pytest.mark.parametrize("chunk", range(4))
def test_fuzz_of_the_command_line(box, capsys, chunk):
    """200 seeded command lines (4 x 50): each answers (0 or 2), within 60 s, with no traceback
    and no file lost outside its named output."""
    rng = np.random.default_rng([32, 4, chunk])
    lines = command_lines(rng, POOLS, 50, p=0.6, clean=0.4)
    failures, ran = fuzz(box, "generate", lines, capsys)
    assert not failures, failures[:5]
    assert ran >= 2, f"only {ran} of 50 command lines reached a generation"


def test_an_interruption_python_swallowed_still_stops_before_the_write(box, capsys, monkeypatch):
    """A KeyboardInterrupt raised inside a weakref callback is printed as "Exception ignored" and
    lost (seen under SIGTERM at 0.6 s: the command went on and wrote its output, exit 0); the
    flag it leaves stops the write and the exit says 130."""
    import nfgen.pipeline
    from nfgen import processes

    real = nfgen.pipeline.generate_file

    def swallowed(*args, **kwargs):
        result = real(*args, **kwargs)
        processes.INTERRUPTED.set()                 # as `processes.interrupt` does before raising
        return result

    monkeypatch.setattr(nfgen.pipeline, "generate_file", swallowed)
    before = box.snapshot()
    outcome = run(box, ["generate", PLANAR, "--out", "newdir"], capsys)
    assert outcome.code == 130 and "interrupted" in outcome.err
    assert box.snapshot() == before
