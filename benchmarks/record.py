"""The benchmarks' one output: a JSON line, printed and appended to ``build/benchmarks.jsonl``.

Every benchmark ends with :func:`record`: its figures plus the benchmark's name, the machine, the code version
(:func:`jumpilc_core.io.files.code_version`) and the UTC time, as one JSON object on one line. The file is at the
repository root found from this file's path (``build/`` is made if missing); each call appends one line, so the
file is the history of every run on this checkout.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
"""The repository root (this file is ``ROOT/benchmarks/record.py``)."""
JSONL = ROOT / "build" / "benchmarks.jsonl"


def _cpu_name() -> str | None:
    """The CPU's model name (``/proc/cpuinfo`` on Linux, else :func:`platform.processor`), or None."""
    try:
        for row in Path("/proc/cpuinfo").read_text().splitlines():
            if row.startswith("model name"):
                return row.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def machine() -> dict:
    """What the figures were measured on: OS, CPU architecture and name, cores, Python."""
    return {"system": platform.system(), "release": platform.release(), "arch": platform.machine(),
            "processor": _cpu_name(), "cpus": os.cpu_count(), "python": platform.python_version()}


def line(benchmark: str, figures: dict) -> dict:
    """The record of one run: ``{"benchmark": ..., **figures, "machine": ..., "code_version": ..., "utc": ...}``."""
    from jumpilc_core.io import files

    clash = {"benchmark", "machine", "code_version", "utc"} & set(figures)
    if clash:
        raise ValueError(f"benchmark figures may not use the record's own keys {sorted(clash)}")
    utc = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")
    return {"benchmark": benchmark, **figures, "machine": machine(), "code_version": files.code_version(), "utc": utc}


def record(benchmark: str, figures: dict, path: str | os.PathLike | None = None) -> dict:
    """Print the record of ``figures`` as one JSON line and append that line to ``path`` (default
    ``build/benchmarks.jsonl`` at the repository root); return the record."""
    from jumpilc_core.io import files

    rec = line(benchmark, figures)
    text = json.dumps(rec, default=files.json_default)
    print(text, flush=True)
    path = Path(path) if path is not None else JSONL
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a", encoding="utf-8") as f:  # one write of one line: appends from several runs do not interleave
        f.write(text + "\n")
    return rec

