"""`nfgen verify` attacked (issue 32): its report, its options, a seeded fuzz of its command line.
(tests/README.md lists what is attacked where.)"""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_sandbox import PATHS, Sandbox, cache_derivations, command_lines, fuzz, refused, run

PLANAR, BUEHLER = "specs/planar.yaml", "specs/buehler.yaml"


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    return Sandbox.build(tmp_path_factory.mktemp("verify") / "box")


@pytest.fixture(autouse=True)
def cached(monkeypatch):
    cache_derivations(monkeypatch)


@pytest.mark.parametrize("argv, words", [
    ([PLANAR, "--json", PLANAR], ["input"]),                       # overwrote the spec with JSON
    ([PLANAR, BUEHLER, "--json", BUEHLER], ["input"]),
    ([PLANAR, "--json", "link.json"], ["symbolic link"]),
    ([PLANAR, "--json", "notes"], ["directory"]),
    ([PLANAR, "--seed", "-1"], ["--seed"]),
    ([PLANAR, "--seed", str(2 ** 64)], ["--seed"]),
    ([PLANAR, "--samples", "100000000000"], ["--samples"]),
    ([PLANAR, "--samples", "10"], ["--samples"]),
    (["specs/missing.yaml", PLANAR, "--json", "new.json"], ["missing.yaml"]),
])
def test_the_issues_reproductions_are_refused(box, capsys, argv, words):
    refused(box, capsys, ["verify", *argv], words)


def test_a_report_over_an_earlier_one(box, capsys):
    outcome = run(box, ["verify", PLANAR, "--samples", "100", "--json", "existing.json"], capsys)
    assert outcome.code == 0, outcome.err
    report = json.loads((box.root / "existing.json").read_text())
    assert report["samples"] == 100 and report["passed"] is True
    assert (box.root / "victim.txt").read_text().startswith("a file of the user's")
    box.reset()


POOLS = {             # option: (good values, bad values)
    "SPEC": ([[PLANAR]] * 3 + [[BUEHLER]], [["specs/missing.yaml"], ["victim.txt"], [PLANAR, "gen"], ["notes"]]),
    "--samples": ([100, 120], [99, 0, -5, 10 ** 12, "x", 1_000_001, "1e3"]),
    "--seed": ([0, 3], [-1, 2 ** 63, "q", "1.5"]),
    "--json": PATHS,
}


@pytest.mark.parametrize("chunk", range(4))
def test_fuzz_of_the_command_line(box, capsys, chunk):
    """200 seeded command lines (4 x 50): each answers (0, 1 or 2), within 60 s, with no
    traceback and no file lost outside its named output."""
    rng = np.random.default_rng([32, 2, chunk])
    lines = command_lines(rng, POOLS, 50, always=("--samples",), p=0.5, clean=0.15)
    failures, ran = fuzz(box, "verify", lines, capsys, worked=(0, 1))
    assert not failures, failures[:5]
    assert ran >= 2, f"only {ran} of 50 command lines reached the checks"
