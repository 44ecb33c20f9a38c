"""The paper's numbers, read from ``data/paper/paper.json`` (the one place they live; ``tests/test_paper.py`` checks the
file against the paper's text, ``data/paper/TARGETS.md``). No paper number is typed in code."""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

PAPER = Path(__file__).resolve().parents[2] / "data" / "paper" / "paper.json"
"""The paper's numbers as data."""
TRIALS = (1, 5, 10, 15, 20)
"""The trials Table I reports."""


@lru_cache(maxsize=4)
def _load(path: str) -> dict:
    return json.loads(Path(path).read_text())


def numbers(path: str | Path = PAPER) -> dict:
    """The paper's numbers: ``table1`` (rows: case, method, ``errors`` {trial: [|e_x| cm, |e_z| cm, |e_theta| deg]},
    bad landings, reached), ``table2`` (task, tag, trials from scratch and from the simple jump), the quoted settings
    (``fixed``), results (``other``, ``also``) and the numbers of the paper's text (the other keys of the file)."""
    d = _load(str(Path(path).resolve()))
    table1 = [{"case": r["case"], "method": r["method"],
               "errors": {int(k): [float(v) for v in e] for k, e in r["errors_cm_cm_deg"].items()},
               "bad_landings": int(r["bad_landings"]), "reached": bool(r["reached"])} for r in d["table1"]]
    return {**{k: v for k, v in d.items() if not k.startswith("_")}, "table1": table1,
            "table2": [dict(r) for r in d["table2"]]}


def table2_counts(task: str) -> tuple[int, int]:
    """The paper's Table II trials to ``task``'s target: (from scratch, from the simple jump)."""
    row = next((r for r in numbers()["table2"] if r["task"] == task), None)
    if row is None:
        raise KeyError(f"{PAPER}: no Table II row {task!r}")
    return row["from_scratch"], row["from_skill"]


def value(*keys: str):
    """One number of the paper's text, e.g. ``value("sim_to_hardware", "first_jump_cm")`` (a KeyError names the key)."""
    v = numbers()
    for k in keys:
        if k not in v:
            raise KeyError(f"{PAPER}: no {'.'.join(keys)}")
        v = v[k]
    return v
