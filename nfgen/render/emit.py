"""Rendering the templates: one template per generated file, Jinja2 in strict mode, for the
targets of the registry (`nfgen.render.targets`)."""

from __future__ import annotations

import json
from functools import lru_cache

import jinja2

from nfgen.derivation.functions import Derivation
from nfgen.render.context import manifest
from nfgen.render.targets import DEFAULT_TARGETS, TARGETS as REGISTRY
from nfgen.spec.model import SpecHeader


def _to_json(value) -> str:
    return json.dumps(value, indent=2, sort_keys=False, ensure_ascii=True, allow_nan=False)


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        # package data (a wheel ships them: pyproject's package-data), never a path of the checkout
        loader=jinja2.PackageLoader("nfgen.render", "templates"),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["to_json"] = _to_json
    return env


def render_files(spec: SpecHeader, derivation: Derivation, targets=DEFAULT_TARGETS) -> dict[str, str]:
    """File name -> text for the requested targets, plus the manifest (always): from the spec's
    header and the derivation alone (render prints, it does not compute)."""
    env = environment()
    files: dict[str, str] = {}
    for name in targets:
        target = REGISTRY[name]
        ctx = target.context(spec, derivation, target.printer())
        # each composite's body sees only what its entry declares it calls
        ctx["composite_code"] = [env.get_template(c["template"]).render(c["context"]).rstrip("\n")
                                 for c in ctx.get("composites", ()) if "template" in c]
        for template, file_name in target.files:
            files[file_name.format(name=spec.name)] = env.get_template(template).render(ctx)
    files[f"{spec.name}.json"] = env.get_template("manifest/manifest.json.jinja").render(
        manifest=manifest(spec, derivation))
    return files
