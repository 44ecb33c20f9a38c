"""What the report reads: the experiments' result files (the paper's numbers: :mod:`jumpilc_core.experiments.paper`)."""

from __future__ import annotations

import json
from pathlib import Path

from ..experiments.paper import PAPER, TRIALS, numbers as paper_numbers  # noqa: F401  (report.paper_numbers)

ROOT = Path(__file__).resolve().parents[2]


def load_results(results: str | Path) -> dict:
    """``<results>/*.json`` by notebook name (the experiments' saved rows)."""
    results = Path(results)
    return {p.stem: json.loads(p.read_text()) for p in sorted(results.glob("*.json"))} if results.is_dir() else {}
