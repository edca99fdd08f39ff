"""Stage 3 of the pipeline: the model space Z, the change of coordinates g: I -> Z and the
navigation function phi~ on Z (Section 4, Appendix A)."""

from nfgen.model_space.base import ModelSpace, build_model_space

__all__ = ["ModelSpace", "build_model_space"]
