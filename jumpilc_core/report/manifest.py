"""Where every output of ``make figures`` came from: ``figures/manifest.json`` and ``figures/timings.md``.

For every file in ``figures/``: the notebook that made it (by its ``NN_`` prefix, or
:data:`NOTEBOOK_OF` for the report's tables), that notebook's Papermill parameters, the code
version and the time; and each executed notebook's duration. Written by ``jumpilc report``
(:func:`jumpilc_core.report.write_all`); it reads the executed notebooks only.
"""

from __future__ import annotations

import json
from datetime import datetime, timezone
from pathlib import Path

from ..io import files

NOTEBOOK_OF = {"table1": ("02_ground_uncertainty", "03_unknown_payload"), "table2": ("05_simple_to_hard", "06_hardware_logs"),
               "table1_hard_ground": ("02_ground_uncertainty",), "tuning": ("00_tuning",), "tuning_qu": ("00_tuning",),
               "generalisation_map": ("07_generalisation_map",), "table2_detail": ("05_simple_to_hard", "06_hardware_logs"),
               "surrogate_sources": ("06_hardware_logs",), "lab_references": ("01_references",),
               "other_robots": ("08_other_robots",), "goal_misses": ("05_simple_to_hard", "06_hardware_logs")}
"""Output stem -> the notebooks whose results it is made from (the others: their ``NN_`` prefix)."""
OTHER_SOURCES = {"demo_jump.png": "jumpilc demo (make figures)"}
TUNING_FILES = ("tuning", "tuning_qu", "00_tuning_ilc")
"""Outputs of ``make tuning`` (notebook 00_tuning), kept in figures/ when make figures does not rerun it."""


def _notebook_record(executed: Path) -> dict:
    """An executed notebook: its file, Papermill parameters, start, end, duration and exception."""
    nb = json.loads(executed.read_text())
    params: dict = {}
    for cell in nb["cells"]:
        tags = cell.get("metadata", {}).get("tags", [])
        if cell["cell_type"] == "code" and ("parameters" in tags or "injected-parameters" in tags):
            exec("".join(cell["source"]), {}, params)  # noqa: S102 - our own notebooks' parameter cells
    pm = nb.get("metadata", {}).get("papermill", {})
    return {"notebook": f"notebooks/{executed.name}", "executed": str(executed), "parameters": params,
            "started": pm.get("start_time"), "finished": pm.get("end_time"),
            "duration_s": pm.get("duration"), "exception": pm.get("exception")}


def _unix(iso: str) -> float:
    """Unix time of an ISO time stamp (Papermill's are UTC without a zone)."""
    t = datetime.fromisoformat(iso.replace("Z", "+00:00"))
    return (t if t.tzinfo else t.replace(tzinfo=timezone.utc)).timestamp()


def timings_md(notebooks: str | Path, started: float | None = None, setup_stamp: str | Path | None = None,
               now: float | None = None) -> str:
    """``figures/timings.md``: each executed notebook's Papermill duration and their sum; with ``started`` (the Unix
    time ``make figures`` began, which the Makefile passes) the whole run up to this report too, and whether it was
    a clean build: the environment made in this run (``setup_stamp``, ``.venv/.stamp``, holds the seconds its making
    took; its making began after ``started``) and every notebook executed in it."""
    recs = [_notebook_record(p) for p in sorted(Path(notebooks).glob("[0-9][0-9]_*.ipynb"))]
    L = ["| step | duration (min) |", "|---|---|"]
    L += [f"| {r['notebook']} | {r['duration_s'] / 60:.1f} |" for r in recs if r.get("duration_s") is not None]
    total = sum(r["duration_s"] or 0 for r in recs)
    L.append(f"| notebooks, all | {total / 60:.1f} |")
    head = "Durations of the last `make figures` (this machine): Papermill's for each notebook"
    if started is None:
        return head + " (the environment, references and skills not included).\n\n" + "\n".join(L) + "\n"
    now = datetime.now(timezone.utc).timestamp() if now is None else now
    stamp = Path(setup_stamp) if setup_stamp is not None else None
    setup_s = None
    if stamp is not None and stamp.is_file():
        try:
            setup_s = float(stamp.read_text().split()[0])
        except (ValueError, IndexError):
            setup_s = None
        # made in this run only if it began after this make did (to the second): a `make setup` just before
        # `make figures` writes its stamp in the second the next make begins
        if setup_s is not None and stamp.stat().st_mtime - setup_s < started - 1.0:
            setup_s = None
    ran_here = bool(recs) and all(r["started"] and _unix(r["started"]) >= started for r in recs)
    whole = now - started
    if setup_s is not None:
        L.append(f"| environment (`make setup`: packages, kernel, numba cache) | {setup_s / 60:.1f} |")
    rest = whole - total - (setup_s or 0.0)
    if ran_here:
        L.append(f"| the rest (references, skills, demo, this report) | {rest / 60:.1f} |")
    L.append(f"| **`make figures`, start to this report** | **{whole / 60:.1f}** |")
    missing = (["the environment was made earlier"] if setup_s is None else []) + \
        (["some notebooks were executed in an earlier run"] if not ran_here else [])
    kind = ("not a clean build: " + " and ".join(missing) if missing else
            "a clean build: the environment made and every notebook executed in this run (as from a clean clone)")
    return head + f", then the whole run ({kind}).\n\n" + "\n".join(L) + "\n"


def manifest(fig_dir: str | Path, notebooks: str | Path) -> dict:
    """For every file in ``fig_dir`` and its subfolders (keyed by its path there, e.g. ``videos/04_x.mp4``): the
    notebook that made it (by its ``NN_`` prefix), parameters, code, time."""
    fig_dir, notebooks = Path(fig_dir), Path(notebooks)
    nbs = {p.name[:2]: _notebook_record(p) for p in sorted(notebooks.glob("[0-9][0-9]_*.ipynb"))}
    entries = {}
    for f in sorted(fig_dir.rglob("*")):  # figures/videos/ too, named by their path under fig_dir
        rel = f.relative_to(fig_dir).as_posix()
        if rel == "manifest.json" or not f.is_file() or any(part.startswith(".") for part in f.relative_to(fig_dir).parts):
            continue
        src = [nbs[n[:2]] for n in NOTEBOOK_OF.get(f.stem, ()) if n[:2] in nbs]
        if not src and f.name[:2] in nbs:
            src = [nbs[f.name[:2]]]
        if f.stem in ("paper_vs_ours", "findings", "timings", "reproduce"):
            src = list(nbs.values())
        by_report = f.suffix in (".csv", ".md", ".tex") or f.name == "tuning.json"
        made_by = [s["notebook"] for s in src] + (["jumpilc report"] if by_report else [])
        if f.stem in TUNING_FILES and "00" not in nbs:  # written by make tuning, not by this make figures
            made_by = ["make tuning (notebooks/00_tuning.ipynb, then jumpilc report)"]
        entries[rel] = {"made_by": made_by or [OTHER_SOURCES.get(f.name, "unknown: not made by make figures")],
                           "parameters": {s["notebook"]: s["parameters"] for s in src},
                           "notebook_finished": {s["notebook"]: s["finished"] for s in src},
                           "sha256": files.content_digest(f),
                           "written": datetime.fromtimestamp(f.stat().st_mtime, timezone.utc).isoformat()}
    return {"code_version": files.code_version(), "generated": datetime.now(timezone.utc).isoformat(),
            "notebooks": list(nbs.values()), "outputs": entries}
