"""TODO: docstring of jumpilc_core.analysis."""
