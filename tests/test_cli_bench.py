"""`nfgen bench` attacked (issue 32): its report file, its options, a seeded fuzz of its command
line.  (tests/README.md lists what is attacked where; test_bench.py runs the benchmark itself.)"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest

from cli_sandbox import PATHS, Sandbox, command_lines, fuzz, refused, run

pytest.importorskip("casadi")

PLANAR, BUEHLER = "specs/planar.yaml", "specs/buehler.yaml"


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    return Sandbox.build(tmp_path_factory.mktemp("bench") / "box")


@functools.lru_cache(maxsize=None)
def _measured(texts: tuple):
    """One real quick run per list of specs (by their text) for this process: the fuzz attacks
    the command line and the report file; what a run measures is test_bench.py's."""
    import tempfile
    from dataclasses import replace

    import nfgen.bench

    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for i, text in enumerate(texts):
            paths.append(Path(tmp) / f"{i}.yaml")
            paths[-1].write_bytes(text)
        return json.dumps(_REAL_RUN(paths, replace(nfgen.bench.BenchOptions.quick(), rounds=1)))


_REAL_RUN = None


@pytest.fixture(autouse=True)
def measured_once(monkeypatch):
    global _REAL_RUN
    import nfgen.bench

    _REAL_RUN = _REAL_RUN or nfgen.bench.run
    monkeypatch.setattr(nfgen.bench, "run",
                        lambda specs, options, progress=None: json.loads(_measured(tuple(Path(p).read_bytes()
                                                                                         for p in specs))))


@pytest.mark.parametrize("argv, words", [
    ([PLANAR, "--quick", "--json", "link.json"], ["symbolic link"]),        # wrote through to victim.txt
    ([PLANAR, "--quick", "--json", "notes"], ["directory"]),                # a traceback after the run
    ([PLANAR, "--quick", "--json", PLANAR], ["input"]),
    ([PLANAR, "--rounds", "0"], ["--rounds"]),
    ([PLANAR, "--rounds", "100000"], ["--rounds"]),
    (["specs/missing.yaml", "--json", "new.json"], ["missing.yaml"]),
])
def test_the_issues_reproductions_are_refused(box, capsys, argv, words):
    refused(box, capsys, ["bench", *argv], words)


def test_a_report_in_a_directory_yet_to_be_made(box, capsys):
    """`--json missing/dir/r.json` ran the whole benchmark and then died with a traceback."""
    outcome = run(box, ["bench", PLANAR, "--quick", "--json", "missing/dir/r.json"], capsys)
    assert outcome.code == 0, outcome.err
    assert "results" in json.loads((box.root / "missing" / "dir" / "r.json").read_text())
    box.reset()


def test_a_report_replaces_an_earlier_one_atomically(box, capsys):
    outcome = run(box, ["bench", PLANAR, "--quick", "--json", "existing.json"], capsys)
    assert outcome.code == 0, outcome.err
    assert set(json.loads((box.root / "existing.json").read_text())) == {"machine", "results", "codegen_seconds"}
    assert not [p for p in box.root.iterdir() if p.name.startswith(".existing.json")]      # no temporary
    box.reset()


POOLS = {             # option: (good values, bad values)
    "SPEC": ([[PLANAR]] * 3 + [[BUEHLER]], [["specs/missing.yaml"], ["victim.txt"], [PLANAR, "notes"]]),
    "--rounds": ([1, 3], [0, -1, 1001, "x", "2.5"]),
    "--quick": ([None], []),
    "--json": PATHS,
}


@pytest.mark.parametrize("chunk", range(4))
def test_fuzz_of_the_command_line(box, capsys, chunk):
    """200 seeded command lines (4 x 50): each answers (0 or 2), within 60 s, with no traceback
    and no file lost outside its named output."""
    rng = np.random.default_rng([32, 3, chunk])
    lines = command_lines(rng, POOLS, 50, p=0.5, clean=0.3)
    failures, ran = fuzz(box, "bench", lines, capsys)
    assert not failures, failures[:5]
    assert ran >= 2, f"only {ran} of 50 command lines reached the benchmark"
