"""nfgen: symbolic code generation for visual servoing via navigation functions.

The pipeline follows Cowan, Weingarten and Koditschek, *Visual Servoing via Navigation
Functions*: spec -> geometry (camera map c) -> model space (g, navigation function) ->
derivation -> render context -> templates -> files.

The public Python API is what the command line uses::

    import nfgen

    spec = nfgen.load_spec("specs/planar.yaml")      # nfgen.SpecError if it is not a valid spec
    files = nfgen.generate(spec)                     # file name -> text: planar.py, .c, .h, .json
    files = nfgen.generate(spec, targets=("python", "python-batch"))
    for name, text in sorted(files.items()):
        print(name, len(text))

``generate`` returns the same bytes as ``nfgen generate`` writes, on every machine
(docs/spec.md, "Reproducible output"); ``nfgen.write(directory, files)`` writes them atomically
under the command's rules (it refuses to replace a directory that holds anything but an earlier
output).  Every error a user can cause is an ``nfgen.NfgenError`` whose ``message`` names the
file, line, key and fix; a spec's errors are a ``SpecError`` with its ``diagnostics``.
"""

__version__ = "0.1.0"

import os as _os

# SymPy keeps each cached constructor's last 1000 results by default; a six-joint chain's
# derivation builds the same products and sums again in every kernel, far more than 1000 apart,
# and with an unbounded cache the four committed specs generate a fifth to a quarter faster (peak
# memory of one process generating all four: 124 MB, against 101 MB with the default).  It must
# be set before SymPy is first imported; a caller's own setting wins.
_os.environ.setdefault("SYMPY_CACHE_SIZE", "none")

#: The public names and the modules that define them, imported on first use (PEP 562), so that
#: ``import nfgen`` stays cheap and SymPy is loaded only by what needs it.
_PUBLIC = {
    "generate": "nfgen.pipeline",
    "load_spec": "nfgen.spec",
    "Spec": "nfgen.spec",
    "NfgenError": "nfgen.errors",
    "SpecError": "nfgen.errors",
    "UsageError": "nfgen.errors",
    "DerivationError": "nfgen.errors",
    "Diagnostic": "nfgen.errors",
}


def write(directory, files) -> None:
    """Write ``files`` (name -> text, as `generate` returns) into ``directory`` atomically, as
    ``nfgen generate --out`` does: refused (`UsageError`) where that would replace anything but
    an empty directory or an earlier nfgen output."""
    from pathlib import Path

    from nfgen.output import check_destination, write_tree

    manifests = [name[:-5] for name in files if name.endswith(".json")]
    owner = ("generate", manifests[0]) if len(manifests) == 1 else None
    check_destination(Path(directory), owner=owner)
    write_tree(Path(directory), files, owner=owner)


def __getattr__(name):
    if name in _PUBLIC:
        import importlib

        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'nfgen' has no attribute {name!r}")


__all__ = ["__version__", "write", *_PUBLIC]
