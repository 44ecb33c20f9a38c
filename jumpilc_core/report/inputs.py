"""What the report reads: the paper's numbers (``data/paper/TARGETS.md``) and the experiments' result files."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "data" / "paper" / "TARGETS.md"
TRIALS = (1, 5, 10, 15, 20)
"""The trials Table I reports."""

def _md_tables(text: str) -> dict[str, list[list[str]]]:
    """Markdown tables under each ``## `` heading: heading -> rows of cells (header and rule removed)."""
    out: dict[str, list[list[str]]] = {}
    head = None
    for line in text.splitlines():
        if line.startswith("## "):
            head = line[3:].strip()
        elif line.startswith("|") and head is not None:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if all(set(c) <= set("-: ") for c in cells):
                continue
            out.setdefault(head, []).append(cells)
    return {h: rows[1:] for h, rows in out.items()}  # first row: the header


def _triple(cell: str) -> list[float]:
    return [float(v) for v in cell.split(",")]


def paper_numbers(path: str | Path = PAPER) -> dict:
    """The paper's Table I, Table II, fixed settings and other results, parsed from TARGETS.md."""
    text = Path(path).read_text()
    tables = _md_tables(text)
    t1 = next(v for k, v in tables.items() if k.startswith("Table I "))
    t2 = next(v for k, v in tables.items() if k.startswith("Table II"))
    fixed = next(v for k, v in tables.items() if k.startswith("Fixed settings"))
    table1 = [{"case": r[0], "method": r[1], "errors": {k: _triple(c) for k, c in zip(TRIALS, r[2:7])},
               "bad_landings": int(r[7]), "reached": r[8] == "yes"} for r in t1]
    table2 = []
    for r in t2:
        m = re.match(r"(.*?)\s*\[(Exp|Sim)\]$", r[0])
        table2.append({"task": m.group(1).replace("box (x, z) = ", "box "), "tag": m.group(2),
                       "from_scratch": int(r[1]), "from_skill": int(r[2])})
    other = text.split("## Other reported results", 1)[1]
    bullets = [b.strip().replace("\n  ", " ") for b in re.split(r"\n- ", "\n" + other.strip()) if b.strip()]
    also = re.search(r"Also reported: (.*?)\n\n", text, re.S)
    return {"table1": table1, "table2": table2, "fixed": {r[0]: r[1] for r in fixed}, "other": bullets,
            "also": also.group(1).replace("\n", " ") if also else ""}



def load_results(results: str | Path) -> dict:
    """``<results>/*.json`` by notebook name (the experiments' saved rows)."""
    results = Path(results)
    return {p.stem: json.loads(p.read_text()) for p in sorted(results.glob("*.json"))} if results.is_dir() else {}
