"""Table I (forward 60 cm, errors over trials): the paper's rows and ours, in both regimes."""

from __future__ import annotations

from .manifest import NOTEBOOK_OF
from .format import NOT_RUN, _err3, _trials_cell
from .inputs import TRIALS
from .qp import qp_note

def _table1_ours(res: dict, gap: str = "none") -> dict:
    """Our Table I rows (notebooks 02 and 03) of one regime (``gap``: "none" or a surrogate level) by (case, method)."""
    return {(r["case"], r["method"]): r for nb in NOTEBOOK_OF["table1"] for r in res.get(nb, {}).get("table1", [])
            if r.get("gap", "none") == gap}


GAP_SOURCE = "ours, sim + paper gap"
"""Table I's source label of the runs on the plant with the ``paper`` surrogate's robot-side gap (simulation)."""


LITERAL = " (paper's QP as written)"
"""Our extra Table I rows: the method with the paper's QP as written (``ILCConfig.paper_literal``)."""


def _table1_row(case: str, method: str, source: str, o: dict | None) -> list:
    """One of our Table I rows (simulation): errors at the reported trials, bad landings, reached, QP statuses."""
    if o is None or "errors" not in o:
        why = NOT_RUN if o is None else f"failed: {o.get('error', '')[:60]}"
        return [case, method, source] + [why] * len(TRIALS) + ["—", "—", "—", "—"]
    errs = {int(k): v for k, v in o["errors"].items()}
    stop = (o.get("stopped") or {}).get("after_trial")
    cells = [_err3(errs[k]) if k in errs else ("stopped" if stop and k > stop else NOT_RUN) for k in TRIALS]
    reached = f"yes (trial {o['reached_at']})" if o.get("reached_at") else "no"
    return [case, method, source] + cells + [o["bad_landings"], _trials_cell(o.get("bad_landing_angle_trials")), reached,
                                             qp_note(o.get("qp_status_counts"), o.get("stopped"))]


def _angle_diff(o: dict, p: dict) -> str:
    """Ours minus the paper's count of landing angles above 70 degrees (like for like), or "—"."""
    trials = o.get("bad_landing_angle_trials")
    return "—" if trials is None else f"{len(trials) - p['bad_landings']:+d}"


def table1_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Table I as (header, rows): per case and method the paper's row, ours, and (QP learners) ours with the paper's QP."""
    ours, gapped = _table1_ours(res), _table1_ours(res, "paper")
    header = (["case", "method", "source"] + [f"trial {k}" for k in TRIALS]
              + ["bad landings (ours: tipped over after touch-down)", "landing angle above 70° (the paper's count)",
                 "reached", "QP updates not a plain solve"])
    rows = []
    for p in paper["table1"]:
        rows.append([p["case"], p["method"], "paper"] + [_err3(p["errors"][k]) for k in TRIALS]
                    + ["—", p["bad_landings"], "yes" if p["reached"] else "no", "—"])
        rows.append(_table1_row(p["case"], p["method"], "ours (MuJoCo sim)", ours.get((p["case"], p["method"]))))
        if gapped:
            rows.append(_table1_row(p["case"], p["method"], GAP_SOURCE, gapped.get((p["case"], p["method"]))))
        if p["method"] != "PD-type ILC":
            rows.append(_table1_row(p["case"], p["method"], "ours, paper's QP as written (sim)",
                                    ours.get((p["case"], p["method"] + LITERAL))))
    return header, rows
