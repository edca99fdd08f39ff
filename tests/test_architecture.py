"""The house rules a newcomer can rely on (docs/extending.md): files of one job (no module of nfgen/
over 450 lines, no template over 120), no import cycle, numerics as source files that lint on
their own, and a render stage that reads nothing of the spec but its header."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from collections import defaultdict

import pytest

from support import ROOT

PACKAGE = ROOT / "nfgen"


def test_no_module_over_450_lines_and_no_template_over_120():
    long = {str(p.relative_to(ROOT)): n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > 450}
    assert long == {}
    templates = {str(p.relative_to(ROOT)): n for p in PACKAGE.rglob("*.jinja")
                 if (n := len(p.read_text().splitlines())) > 120}
    assert templates == {}


def _imports() -> dict[str, set[str]]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
        modules[name.removesuffix(".__init__")] = path
    graph = defaultdict(set)
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 and node.module.startswith("nfgen"):
                for alias in node.names:
                    target = f"{node.module}.{alias.name}"
                    graph[name].add(target if target in modules else node.module)
            elif isinstance(node, ast.Import):
                graph[name].update(a.name for a in node.names if a.name in modules)
    return {k: {v for v in vs if v in modules and v != k} for k, vs in graph.items()}


def test_the_import_graph_has_no_cycle():
    graph, state, cycles = _imports(), {}, []

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycles.append(path[path.index(nxt):] + [nxt] if nxt in path else [node, nxt])
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert cycles == []


def test_no_private_name_crosses_a_module_of_the_pipeline():
    """`from nfgen.x import _name` only where the runtime's Python files import what a generated
    module defines (their names are the generated code's)."""
    crossing = []
    for path in PACKAGE.rglob("*.py"):
        if "runtime" in path.parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("nfgen"):
                crossing += [f"{path.relative_to(ROOT)}: {node.module}.{a.name}" for a in node.names
                             if a.name.startswith("_") and not a.name.startswith("__")]
    assert crossing == []


def test_render_reads_only_the_header_and_the_derivation():
    for name in ("context.py", "emit.py", "targets.py"):
        text = (PACKAGE / "render" / name).read_text()
        assert "model_space" not in {n.module.split(".")[1] for n in ast.walk(ast.parse(text))
                                     if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("nfgen.")}
        assert "spec.model import Spec\n" not in text and "import numpy" not in text, name


@pytest.mark.skipif(shutil.which("ruff") is None and subprocess.run([sys.executable, "-m", "ruff", "--version"],
                                                                     capture_output=True).returncode != 0,
                    reason="ruff is not installed (the test extra installs it)")
def test_the_runtime_python_sources_lint_clean():
    result = subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "F,E9", "--no-cache",
                             str(PACKAGE / "runtime")], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
