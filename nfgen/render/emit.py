"""Rendering the templates: one template per generated file, Jinja2 in strict mode."""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import jinja2

from nfgen.derivation.functions import Derivation
from nfgen.model_space import ModelSpace
from nfgen.render.context import c_context, manifest, python_context
from nfgen.spec.model import Spec

TEMPLATES = Path(__file__).parent / "templates"
TARGETS = ("python", "c")


def _to_json(value) -> str:
    return json.dumps(value, indent=2, sort_keys=False, ensure_ascii=True, allow_nan=False)


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["to_json"] = _to_json
    return env


def render_files(spec: Spec, derivation: Derivation, model: ModelSpace, targets=TARGETS) -> dict[str, str]:
    """File name -> text for the requested targets, plus the manifest (always)."""
    env = environment()
    files: dict[str, str] = {}
    if "python" in targets:
        ctx = python_context(spec, derivation, model)
        ctx["composite_code"] = [env.get_template(c["template"]).render(c["context"]).rstrip("\n")
                                 for c in ctx["composites"]]
        files[f"{spec.name}.py"] = env.get_template("python/module.py.jinja").render(ctx)
    if "c" in targets:
        ctx = c_context(spec, derivation, model)
        ctx["composite_code"] = [env.get_template(c["template"]).render(c["context"]).rstrip("\n")
                                 for c in ctx["composites"]]
        files[f"{spec.name}.h"] = env.get_template("c/header.h.jinja").render(ctx)
        files[f"{spec.name}.c"] = env.get_template("c/source.c.jinja").render(ctx)
    files[f"{spec.name}.json"] = env.get_template("manifest/manifest.json.jinja").render(
        manifest=manifest(spec, derivation, model))
    return files
