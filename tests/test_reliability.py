"""Hostile specs: injection attempts, atomic output under failure, and a fuzz test of the loader."""

import random
import re

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nfgen.output as output
from nfgen.cli import main
from support import ROOT, SPECS

PLANAR = (ROOT / "specs" / "planar.yaml").read_text()


# -- names and free text cannot reach code ------------------------------------------------------

@pytest.mark.parametrize("name", ["a*/b", "x\ny", "planar; system(1)", "__import__", "x" * 33, "int", "return",
                                  "while", "main", "Planar", "name with space", "'quoted'", "é"])
def test_hostile_spec_names_are_refused(tmp_path, capsys, name):
    spec = tmp_path / "s.yaml"
    spec.write_text(PLANAR.replace("name: planar", f"name: {yaml.safe_dump(name).splitlines()[0]}"))
    assert main(["generate", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "s.yaml:" in err and "name" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("coordinate", ["T*/x", "x\n", "def", "1x", "a-b", "y" * 40])
def test_hostile_coordinate_names_are_refused(tmp_path, capsys, coordinate):
    spec = tmp_path / "s.yaml"
    spec.write_text(PLANAR.replace("coordinates: [T_x, T_y, theta]", f"coordinates: [{coordinate!r}, T_y, theta]"))
    assert main(["validate", str(spec)]) == 2
    assert "configuration.coordinates[0]" in capsys.readouterr().err


def test_free_text_stays_out_of_code(tmp_path):
    """A description and a file name that try to close a comment never reach code unescaped."""
    spec = tmp_path / "evil*_.yaml"
    spec.write_text(PLANAR.replace("description: Planar body, 1-D camera (Section 4.1)",
                                   'description: "*/ int evil = 1; /* \\n import os"'))
    # a file name that tries to end the header comment or start a line of code
    target = tmp_path / "x*\nint evil;\nimport os #.yaml"
    target.write_text(spec.read_text())
    out = tmp_path / "out"
    assert main(["generate", str(target), "--out", str(out)]) == 0
    described = set()
    for path in out.iterdir():
        text = path.read_text()
        for line in text.splitlines():
            if "Description: " in line and "int evil = 1" in line:
                described.add(path.suffix)
            if "evil" in line or "import os" in line:
                # only inside a one-line comment that it does not close early
                if path.suffix in (".c", ".h"):
                    assert line.startswith("/* ") and line.endswith(" */") and line.count("*/") == 1, line
                elif path.suffix == ".py":
                    assert line.startswith("# "), line
                else:
                    raise AssertionError(f"{path.name}: {line}")
    assert described == {".c", ".h", ".py"}      # the description is emitted, as docs/spec.md says


# -- atomic output --------------------------------------------------------------------------------

def snapshot(directory):
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.mark.parametrize("fail_at", [0, 1, 3])
@pytest.mark.parametrize("exc", [OSError("disk full"), KeyboardInterrupt()])
def test_interrupted_write_leaves_previous_output(tmp_path, monkeypatch, fail_at, exc):
    spec = tmp_path / "planar.yaml"
    spec.write_text(PLANAR)
    out = tmp_path / "out"
    assert main(["generate", str(spec), "--out", str(out)]) == 0
    before = snapshot(out)
    spec.write_text(PLANAR.replace("k: 5", "k: 6"))
    real_open, count = open, {"n": 0}

    def failing_open(path, mode="r", *args, **kwargs):
        if "w" in mode and ".new-" in str(path):
            if count["n"] == fail_at:
                raise exc
            count["n"] += 1
        return real_open(path, mode, *args, **kwargs)

    monkeypatch.setattr("builtins.open", failing_open)
    # an interruption exits 130; a write error (disk full) is a clean exit 2 naming the directory
    assert main(["generate", str(spec), "--out", str(out)]) == (130 if isinstance(exc, KeyboardInterrupt) else 2)
    monkeypatch.undo()
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "planar.yaml"]  # no temporary left


def test_failed_swap_leaves_previous_output(tmp_path, monkeypatch):
    spec = tmp_path / "planar.yaml"
    spec.write_text(PLANAR)
    out = tmp_path / "out"
    assert main(["generate", str(spec), "--out", str(out)]) == 0
    before = snapshot(out)
    spec.write_text(PLANAR.replace("k: 5", "k: 6"))
    monkeypatch.setattr(output, "_exchange", lambda a, b: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert main(["generate", str(spec), "--out", str(out)]) == 130
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "planar.yaml"]


def test_regeneration_replaces_nfgens_files_and_keeps_the_users(tmp_path):
    """Earlier nfgen output is replaced whole; a file nfgen did not write stops it (issue 9)."""
    spec = tmp_path / "planar.yaml"
    spec.write_text(PLANAR)
    out = tmp_path / "out"
    assert main(["generate", str(spec), "--out", str(out), "--target", "c"]) == 0
    assert main(["generate", str(spec), "--out", str(out), "--target", "python"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["planar.json", "planar.py"]
    (out / "stale.txt").write_text("old")
    assert main(["generate", str(spec), "--out", str(out)]) == 2
    assert (out / "stale.txt").read_text() == "old"


def test_fallback_without_renameat2(tmp_path, monkeypatch):
    spec = tmp_path / "planar.yaml"
    spec.write_text(PLANAR)
    out = tmp_path / "out"
    assert main(["generate", str(spec), "--out", str(out)]) == 0
    spec.write_text(PLANAR.replace("k: 5", "k: 6"))
    monkeypatch.setattr(output, "_exchange", lambda a, b: False)
    assert main(["generate", str(spec), "--out", str(out)]) == 0
    assert main(["check", str(spec), "--out", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "planar.yaml"]


# -- fuzzing the loader ---------------------------------------------------------------------------

WRONG = [None, True, "text", "", [], {}, [1, 2], {"a": 1}, 0, -1, 1e308, -1e308, float("nan"), float("inf"),
         5e-324, 10**30, "q1", "!!python/object:os.system", [[1, 2], [3]], 3.5]


def paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from paths(v, prefix + (i,))


def mutate(data, choice, path, value):
    import copy

    data = copy.deepcopy(data)
    if not path:
        return value if choice == "replace" else data
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if choice == "replace":
        parent[key] = value
    elif choice == "delete":
        del parent[key]
    elif choice == "add" and isinstance(parent, dict):
        parent[f"extra_{key}"] = value
    elif choice == "add" and isinstance(parent, list):
        parent.append(value)
    return data


#: Specs whose valid mutants are also generated (the PUMA's derivation alone takes seconds; its
#: mutants go through the loader and build_problem, where the refusals are made).
GENERATE_MUTANTS = ("planar", "buehler", "joints_n3_m2")


def run_main(tmp_path, text, generate=False, capsys=None):
    """validate (the loader and build_problem) exits 0 or 2; a valid mutant of a cheap spec is
    also generated, and a refused one writes nothing and says where: file:line:column: error:
    key: message, then a fix (docs/contract.md)."""
    spec = tmp_path / "fuzz.yaml"
    spec.write_text(text)
    out = tmp_path / "out"
    try:
        rc = main(["validate", str(spec)])
        if rc == 0 and generate:
            rc = main(["generate", str(spec), "--out", str(out)])
    except SystemExit as exc:  # argparse only
        rc = exc.code
    assert rc in (0, 2), rc
    assert out.exists() == (rc == 0 and generate)
    if capsys is not None and rc == 2:
        err = capsys.readouterr().err
        assert re.search(r"fuzz\.yaml:\d+:\d+: error: ", err) and "\n    fix: " in err, err
    if out.exists():
        import shutil

        shutil.rmtree(out)
    return rc


FUZZ_SPECS = SPECS + sorted((ROOT / "tests" / "specs").glob("*.yaml"))


@pytest.mark.parametrize("spec", FUZZ_SPECS, ids=[p.stem for p in FUZZ_SPECS])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_mutated_specs_generate_or_refuse(tmp_path, capsys, spec, data):
    original = yaml.safe_load(spec.read_text())
    all_paths = list(paths(original))
    path = data.draw(st.sampled_from(all_paths))
    choice = data.draw(st.sampled_from(["replace", "delete", "add"]))
    value = data.draw(st.sampled_from(WRONG))
    mutated = mutate(original, choice, path, value)
    run_main(tmp_path, yaml.safe_dump(mutated, sort_keys=False, allow_unicode=True), spec.stem in GENERATE_MUTANTS,
             capsys)
    capsys.readouterr()


@pytest.mark.parametrize("spec", FUZZ_SPECS, ids=[p.stem for p in FUZZ_SPECS])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**32 - 1), edit=st.sampled_from(["duplicate", "delete", "swap", "truncate", "garble"]))
def test_fuzz_edited_text_generates_or_refuses(tmp_path, capsys, spec, seed, edit):
    lines = spec.read_text().splitlines()
    r = random.Random(seed)
    i = r.randrange(len(lines))
    if edit == "duplicate":
        lines.insert(i, lines[i])
    elif edit == "delete":
        del lines[i]
    elif edit == "swap":
        j = r.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    elif edit == "truncate":
        lines = lines[:i]
    else:
        line = lines[i]
        k = r.randrange(len(line) + 1)
        lines[i] = line[:k] + r.choice([":", "[", "]", "{", "'", '"', "!", "&a", "*a", "\t", "-", "#", "%"]) + line[k:]
    run_main(tmp_path, "\n".join(lines) + "\n", spec.stem in GENERATE_MUTANTS, capsys)
    capsys.readouterr()


def test_a_reader_that_goes_away_is_not_an_error_of_nfgen(tmp_path):
    """`nfgen check ... | head`: the pipe closes while the diff (larger than a pipe's buffer) is
    written; no traceback, and the exit code still says "differs"."""
    import subprocess
    import sys

    empty = tmp_path / "empty"
    empty.mkdir()
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from nfgen.cli import main; sys.exit(main())", "check",
                             str(ROOT / "specs" / "buehler.yaml"), "--out", str(empty)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdout.read(100)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 1
    assert "Traceback" not in err and "BrokenPipe" not in err, err


def test_generated_python_turns_only_math_domain_errors_into_nan(planar_py):
    """sqrt of a negative (a math domain error) is NaN; any other ValueError is a bug and surfaces."""
    assert planar_py._math_domain_error(ValueError("math domain error")) is None
    with pytest.raises(ValueError, match="something else"):
        planar_py._math_domain_error(ValueError("something else"))
    assert "except (ArithmeticError, ValueError)" not in (ROOT / "generated" / "planar" / "planar.py").read_text()


def test_generation_gives_the_cycle_collector_back(tmp_path):
    """`pipeline.symbolic_work` pauses Python's cycle collector for the derivation only: after a
    generation (and after one refused midway) it runs again, and a caller that had paused it
    keeps it paused."""
    import gc

    from nfgen.pipeline import symbolic_work

    assert gc.isenabled()
    assert main(["generate", str(ROOT / "specs" / "planar.yaml"), "--out", str(tmp_path / "out")]) == 0
    assert gc.isenabled()
    with pytest.raises(RuntimeError):
        with symbolic_work():
            assert not gc.isenabled()
            with symbolic_work():
                assert not gc.isenabled()
            assert not gc.isenabled()          # the inner use leaves it to the outer
            raise RuntimeError
    assert gc.isenabled()
    gc.disable()
    try:
        with symbolic_work():
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()
