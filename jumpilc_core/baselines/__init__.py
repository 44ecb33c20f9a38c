"""TODO: docstring of jumpilc_core.ilc.pd_type."""
