"""``python -m jumpilc_core.report.progress NAME start|done NB1 NB2 ...``: ``make figures``' line per notebook
(:func:`jumpilc_core.report.manifest.progress_line`: last time's duration as the estimate, then the elapsed time)."""

from __future__ import annotations

import sys

from .manifest import progress_line

if __name__ == "__main__":
    _name, _phase, *_order = sys.argv[1:]
    print(progress_line(_name, _phase, _order), flush=True)
