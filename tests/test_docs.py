"""The documentation says what the code does: the README's spec is valid and its code runs, the
README stays a front door, docs/performance.md is the one benchmarks/performance_doc.py writes
from benchmarks/results/, and docs/generated-api.md names every function the specs generate."""

from __future__ import annotations

import json
import re
import subprocess
import sys

from support import ROOT, ALL_SPECS

README = (ROOT / "README.md").read_text()


def test_the_readme_is_a_front_door():
    assert len(README.splitlines()) <= 150
    for needed in ("python -m pip install . && nfgen generate specs/*.yaml && nfgen verify specs/*.yaml",
                   "python -m pip install -e '.[test]' && python -m pytest -q"):
        assert needed in README
    for link in re.findall(r"\]\(((?:docs|benchmarks)/[^)#]+|[A-Z]+\.md|LICENSE)", README):
        assert (ROOT / link).exists(), link


def test_the_readme_spec_generates_what_the_committed_spec_does(tmp_path):
    """The short spec of the README is Example 1 without comments and dynamics: its camera map
    and NF are those of specs/planar.yaml (the sha256 differs: no dynamics block)."""
    text = re.search(r"```yaml\n(.*?)```", README, re.S).group(1)
    spec = tmp_path / "readme.yaml"
    spec.write_text(text)
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "nfgen", "generate", str(spec), "--out", str(out)],
                            capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    ours = json.loads((out / "planar.json").read_text())
    committed = json.loads((ROOT / "generated" / "planar" / "planar.json").read_text())
    assert ours["paper"] == committed["paper"]


def test_the_readme_python_example_runs():
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr


def test_performance_page_is_written_from_the_results():
    result = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "performance_doc.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_generated_api_names_every_generated_function():
    page = (ROOT / "docs" / "generated-api.md").read_text()
    for spec in ALL_SPECS:
        manifest = json.loads((ROOT / "generated" / spec.stem / f"{spec.stem}.json").read_text())
        for f in manifest["functions"]:
            assert f"`{f['name']}(" in page, (spec.stem, f["name"])
        for code in (*manifest["errors"], *manifest.get("statuses", {})):
            assert f"NAME_{code}" in page or f"NAME_ERR_{code}" in page, code
