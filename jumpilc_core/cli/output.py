"""What the ``jumpilc`` sub-commands print: one JSON summary line, rounded numbers."""

from __future__ import annotations


def print_json(obj: dict) -> None:
    """Print ``obj`` as one JSON line on stdout."""
    from .. import files

    print(files.to_json(obj), flush=True)


def rnd(v, nd: int = 3):
    """Round a float (None passes through) for reports."""
    return None if v is None else round(float(v), nd)
