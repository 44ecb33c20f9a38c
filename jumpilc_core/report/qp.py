"""The learners' QP updates in the results: which were not a plain solve, and how long the solves took."""

from __future__ import annotations

import numpy as np

from .manifest import NOTEBOOK_OF
from .format import NOT_RUN, _cell
from .table2 import SURROGATES

_STATUS_GROUPS = (("band relaxed", "band relaxed"), ("other solver", "other solver"),
                  ("almost solved", "almost solved"), ("failed", "failed"))


def qp_note(counts: dict | None, stopped: dict | None = None) -> str:
    """How many of a run's QP updates were not a plain solve, by kind: e.g. "2 of 19 (2 band relaxed)"."""
    if not counts:
        return "—" if not stopped else f"stopped after trial {stopped['after_trial']}"
    total = sum(counts.values())
    kinds = []
    for key, label in _STATUS_GROUPS:
        n = sum(v for k, v in counts.items() if key in k)
        if n:
            kinds.append(f"{n} {label}")
    note = f"{total - counts.get('solved', 0)} of {total}" + (f" ({', '.join(kinds)})" if kinds else "")
    if stopped:
        note += f"; stopped after trial {stopped['after_trial']}"
    return note


def _qp_runs(res: dict) -> list[tuple[str, str, dict]]:
    """Every QP learning run of the results: (method label, run label, its row with qp_solve_s / qp_status)."""
    out = []
    for nb in NOTEBOOK_OF["table1"]:
        for r in res.get(nb, {}).get("table1", []):
            if r.get("method") != "PD-type ILC" and "errors" in r:
                gap = "" if r.get("gap", "none") == "none" else f", {r['gap']} gap"
                where = {"lab": ", lab's reference", "to": ", our TO's reference"}[r.get("start", "to")]
                copy = f", copy {r['copy']}" if r.get("copy") else ""
                out.append((r["method"] + gap, f"Table I, {r['case']}, {r['method']}{where}{gap}{copy}", r))
    for r in res.get("05_simple_to_hard", {}).get("table2", []):
        for kind, label in (("from_scratch", "proposed ILC"), ("from_skill", "proposed ILC, Stage III (skill)")):
            if r.get(kind) and r[kind].get("qp_solve_s") is not None:
                out.append((label, f"Table II (sim), {r['task']}, {kind.replace('_', ' ')}", r[kind]))
    for lvl, key in SURROGATES:
        for r in res.get("06_hardware_logs", {}).get(key, []):
            for kind, label in (("from_scratch", "proposed ILC"), ("from_skill", "proposed ILC, Stage III (skill)")):
                if r.get(kind) and r[kind].get("qp_solve_s") is not None:
                    out.append((label + f" ({lvl} surrogate)",
                                f"Table II ({lvl} surrogate), {r['task']}, {kind.replace('_', ' ')}", r[kind]))
    return out


def qp_time_line(res: dict) -> str:
    """Median, 95th percentile and maximum QP solve time per method over every update in the results."""
    by: dict[str, list] = {}
    for method, _, r in _qp_runs(res):
        by.setdefault(method, []).extend(x for x in r.get("qp_solve_s", []) if x is not None)
    parts = [f"{m}: median {np.median(v):.2f} s, p95 {np.percentile(v, 95):.2f} s, max {np.max(v):.2f} s "
             f"({len(v)} updates)" for m, v in by.items() if v]
    return "; ".join(parts) if parts else NOT_RUN


def _qp_status_section(res: dict) -> list[str]:
    """paper_vs_ours.md: every run with an update that was not a plain solve, and how."""
    L = ["## QP updates that were not a plain solve", "",
         "Every learning update is solved, then fully re-checked by independent code (`jumpilc_core.ilc.check`).",
         "Not a plain solve: band rows relaxed to u_k's own side, solved by the other solver, or a stalled solver's",
         "last iterate (\"almost solved\") accepted after the full check; \"failed\": no solution, the run stopped.", "",
         "| run | updates | not a plain solve |", "|---|---|---|"]
    n_runs = n_plain = 0
    for _, label, r in _qp_runs(res):
        counts = r.get("qp_status_counts") or {}
        total = sum(counts.values())
        n_runs += 1
        if total and counts.get("solved", 0) == total:
            n_plain += 1
            continue
        L.append(f"| {_cell(label)} | {total} | {_cell(qp_note(counts, r.get('stopped')))} |")
    L += ["", f"{n_plain} of {n_runs} runs: every update a plain solve (not listed).", ""]
    return L
