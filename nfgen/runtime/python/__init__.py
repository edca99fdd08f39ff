"""The runtime routines of the scalar Python target, one module per routine, named like the C files
(see nfgen.runtime)."""
