"""``make figures``' line per notebook: ``python jumpilc_core/report/progress.py NAME start|done NB1 NB2 ...``.

:func:`progress_line`: last time's duration as the estimate (``figures/timings.md``), then the elapsed time. The
standard library only, and run as a file, not as ``-m jumpilc_core.report.progress``: importing the package (numpy,
SciPy, numba, MuJoCo) took 2.3 s a line here, 37 s of a ``make figures`` for its 16 lines.
"""

from __future__ import annotations

import sys
from datetime import datetime, timezone
from pathlib import Path


def last_durations(timings: str | Path = "figures/timings.md") -> dict[str, float]:
    """Notebook stem -> minutes in the last ``make figures`` (``figures/timings.md``; empty if absent)."""
    path = Path(timings)
    if not path.exists():
        return {}
    rows = (line.split("|") for line in path.read_text().splitlines() if line.startswith("| notebooks/0"))
    return {Path(r[1].strip()).stem: float(r[2]) for r in rows}


LOW_DISK_GB = 8.0
"""Free space (GB) under which a notebook's start line warns: notebook 06's run folders alone took 6-7 GB, a whole
``make figures`` about 17 GB (a clean clone's ``build/`` on 2026-12-24); a full disk fails its writes mid-run."""


def disk_note(folder: str | Path, low_gb: float = LOW_DISK_GB) -> str:
    """"" or, when the disk holding ``folder`` (or its nearest existing parent) has under ``low_gb`` GB free, a
    warning that names the free space and what frees it."""
    import shutil

    path = Path(folder).resolve()
    while not path.exists():
        path = path.parent
    free = shutil.disk_usage(path).free / 1e9
    if free >= low_gb:
        return ""
    return (f"; LOW DISK: {free:.1f} GB free under {path} (make figures writes about 17 GB of run folders; "
            "make clean-runs removes older code versions' ones)")


def progress_line(name: str, phase: str, order: list[str], marks: str | Path = "build/notebooks",
                  timings: str | Path = "figures/timings.md") -> str:
    """One line of ``make figures``' progress for notebook ``name``: ``phase`` "start" (its estimate from the
    last run and what is left after it, the later notebooks of ``order`` counted as if they all rerun; a warning when
    the disk is nearly full, :func:`disk_note`) or "done" (its elapsed time, from the mark "start" left in
    ``marks``)."""
    est = last_durations(timings)
    mark = Path(marks) / f".{name}.started"
    if phase == "start":
        mark.parent.mkdir(parents=True, exist_ok=True)
        mark.write_text(datetime.now(timezone.utc).isoformat())
        later = order[order.index(name) + 1:] if name in order else []
        left = est.get(name, 0.0) + sum(est.get(n, 0.0) for n in later)
        mine = f"about {est[name]:.1f} min" if name in est else "no estimate"
        return (f"[make figures] {name}: started ({mine} last time; at most about {left:.1f} min left with the later "
                f"ones{disk_note(marks)})")
    started = datetime.fromisoformat(mark.read_text()) if mark.exists() else None
    took = f"{(datetime.now(timezone.utc) - started).total_seconds() / 60:.1f} min" if started else "unknown time"
    return f"[make figures] {name}: done in {took}"


if __name__ == "__main__":
    _name, _phase, *_order = sys.argv[1:]
    print(progress_line(_name, _phase, _order), flush=True)
