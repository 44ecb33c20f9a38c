"""TODO: docstring of jumpilc_core.io."""
