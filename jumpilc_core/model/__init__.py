"""TODO: docstring of jumpilc_core.model."""
