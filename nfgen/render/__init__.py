"""Stage 5 of the pipeline: a pure-data render context per target, and the templates that
turn it into files.  Templates compute nothing; everything they print is in the context."""

from nfgen.render.emit import render_files

__all__ = ["render_files"]
