"""The runtime routines of the python-batch target (stacked rows), one module per routine, named\nlike the C files (see nfgen.runtime)."""
