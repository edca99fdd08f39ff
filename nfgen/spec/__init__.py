"""Stage 1 of the pipeline: the YAML spec, read with positions and validated into a `Spec`."""

from nfgen.spec.model import Spec
from nfgen.spec.validate import load_spec, load_spec_text

__all__ = ["Spec", "load_spec", "load_spec_text"]
