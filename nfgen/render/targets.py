"""The target registry: one small description per generated language.

A `Target` names its printer, the templates it renders with the file name of each, the folder
of its composite bodies and the function that builds its context.  `render_files` and the
CLI's ``--target`` choices read `TARGETS`; adding a language is one entry here, its printer
under nfgen/printing, its templates and its context function (docs/extending.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from nfgen.printing import CPrinter, PythonPrinter
from nfgen.printing.batch import BatchPrinter
from nfgen.render.context import c_context, python_batch_context, python_context


@dataclass(frozen=True)
class Target:
    """``files``: (template, file name with {name} for the spec's name); ``context(header,
    derivation, printer)`` builds the template context; ``default``: generated when no
    --target is given (the committed generated/ holds the default targets)."""

    name: str
    printer: type
    context: Callable
    files: tuple[tuple[str, str], ...]
    default: bool = True
    doc: str = ""


TARGETS: dict[str, Target] = {t.name: t for t in (
    Target("python", PythonPrinter, python_context, (("python/module.py.jinja", "{name}.py"),),
           doc="standalone numpy module, one point per call"),
    Target("c", CPrinter, c_context, (("c/header.h.jinja", "{name}.h"), ("c/source.c.jinja", "{name}.c")),
           doc="C99 with math.h only, allocation-free"),
    Target("python-batch", BatchPrinter, python_batch_context, (("python_batch/module.py.jinja", "{name}_batch.py"),),
           default=False, doc="numpy module on stacked (N, ...) inputs, for sweeps"),
)}

#: The targets generated when none is named.
DEFAULT_TARGETS = tuple(name for name, t in TARGETS.items() if t.default)
