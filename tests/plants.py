"""The trusted rigid-body models of the tests: nfgen.simulate.rigid_body (Pinocchio, from each
spec's YAML), re-exported here."""

from nfgen.simulate.rigid_body import TruthPlant as Plant  # noqa: F401
