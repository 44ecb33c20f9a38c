"""Table I (forward 60 cm, errors over trials): the paper's rows and ours, in both regimes."""

from __future__ import annotations

from .manifest import NOTEBOOK_OF
from .format import NOT_RUN, _err3, _trials_cell
from .inputs import TRIALS
from .qp import qp_note

def _rows_of(res: dict) -> list[dict]:
    """Every Table I row of the results (notebooks 02 and 03), every copy."""
    return [r for nb in NOTEBOOK_OF["table1"] for r in res.get(nb, {}).get("table1", [])]


def _table1_ours(res: dict, gap: str = "none", start: str | None = None) -> dict:
    """Our Table I rows (notebooks 02 and 03) of one regime by (case, method), copy 0 (the story): ``gap`` "none" or
    a surrogate level; ``start`` "lab" (the paper's simulation regime) or "to" (our TO's reference); default: "lab"
    without a gap, "to" with one."""
    from ..experiments.table1 import in_regime

    start = start or ("lab" if gap == "none" else "to")
    return {(r["case"], r["method"]): r for r in _rows_of(res) if in_regime(r, gap, start) and r.get("copy", 0) == 0}


def _population(res: dict, case: str, method: str, gap: str = "none", start: str = "lab") -> dict | None:
    """The population figures of one row (:func:`jumpilc_core.experiments.table1.population_of`), None if not run."""
    from ..experiments.table1 import population_of

    return population_of(_rows_of(res), case, method, gap, start)


def _population_cells(pop: dict | None) -> list:
    """Reached (of N), median [IQR] of the trials to target, ending within the tolerances (of N), bad-landing share."""
    if pop is None:
        return ["—"] * 4
    n = pop["copies"]
    med = "—" if pop["median"] is None else (f"{pop['median']:g} [{pop['iqr'][0]:g}-{pop['iqr'][1]:g}]")
    share = "—" if pop["bad_landing_share"] is None else f"{100 * pop['bad_landing_share']:.0f} %"
    return [f"{pop['reached']} of {n}", med, f"{pop['ends_within']} of {n}", share]


LAB_SOURCE = "ours, paper's sim regime (lab's reference)"
"""Table I's source label of the runs in the paper's simulation regime (the lab's reference on the URDF plant)."""
TO_SOURCE = "ours, our TO's reference (sim)"
"""Table I's source label of the runs from our TO's reference on the nominal plant (the regime before issue 41)."""
GAP_SOURCE = "ours, our TO's reference + paper gap (sim)"
"""Table I's source label of the runs on the plant with the ``paper`` surrogate's robot-side gap (simulation)."""


LITERAL = " (paper's method as written)"
"""Our extra Table I rows: the method with the paper's method as written (``ILCConfig.paper_literal``)."""


def _table1_row(case: str, method: str, source: str, o: dict | None, pop: dict | None = None) -> list:
    """One of our Table I rows (simulation): errors at the reported trials (copy 0), bad landings, reached, QP
    statuses, and the population's figures (``pop``; "—" for a single plant)."""
    if o is None or "errors" not in o:
        why = NOT_RUN if o is None else f"failed: {o.get('error', '')[:60]}"
        return [case, method, source] + [why] * len(TRIALS) + ["—", "—", "—", "—"] + _population_cells(pop)
    errs = {int(k): v for k, v in o["errors"].items()}
    stop = (o.get("stopped") or {}).get("after_trial")
    cells = [_err3(errs[k]) if k in errs else ("stopped" if stop and k > stop else NOT_RUN) for k in TRIALS]
    reached = f"yes (trial {o['reached_at']})" if o.get("reached_at") else "no"
    return [case, method, source] + cells + [o["bad_landings"], _trials_cell(o.get("bad_landing_angle_trials")), reached,
                                             qp_note(o.get("qp_status_counts"), o.get("stopped"))] + _population_cells(pop)


def _angle_diff(o: dict, p: dict) -> str:
    """Ours minus the paper's count of landing angles above 70 degrees (like for like), or "—"."""
    trials = o.get("bad_landing_angle_trials")
    return "—" if trials is None else f"{len(trials) - p['bad_landings']:+d}"


POPULATION_HEADER = ["population: reached", "population: trials to target, median [IQR]",
                     "population: last trial within tolerance", "population: trials landing badly"]
"""Table I's population columns (:func:`_population_cells`)."""


def table1_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Table I as (header, rows): per case and method the paper's row, then ours in the paper's simulation regime
    (copy 0's errors and the population's figures), from our TO's reference, with the paper gap, and (QP learners)
    with the paper's method as written."""
    lab, to, gapped = _table1_ours(res), _table1_ours(res, start="to"), _table1_ours(res, "paper")
    header = (["case", "method", "source"] + [f"trial {k}" for k in TRIALS]
              + ["bad landings (ours: tipped over after touch-down)", "landing angle above 70° (the paper's count)",
                 "reached", "QP updates not a plain solve"] + POPULATION_HEADER)
    rows = []
    for p in paper["table1"]:
        c, m = p["case"], p["method"]
        rows.append([c, m, "paper"] + [_err3(p["errors"][k]) for k in TRIALS]
                    + ["—", p["bad_landings"], "yes" if p["reached"] else "no", "—"] + ["—"] * 4)
        rows.append(_table1_row(c, m, LAB_SOURCE, lab.get((c, m)), _population(res, c, m)))
        if m != "PD-type ILC":
            rows.append(_table1_row(c, m, "ours, paper's method as written, paper's sim regime", lab.get((c, m + LITERAL)),
                                    _population(res, c, m + LITERAL)))
        if to:
            rows.append(_table1_row(c, m, TO_SOURCE, to.get((c, m))))
        if gapped:
            rows.append(_table1_row(c, m, GAP_SOURCE, gapped.get((c, m))))
    return header, rows
