"""The claims table (issue 41, item 6): verdicts computed from populations by the rows' rules."""

from __future__ import annotations

from jumpilc_core import report
from jumpilc_core.report import claims

LIT = " (paper's method as written)"


def _run(case, method, copy, last, reached=None, bad=()):
    return {"case": case, "method": method, "gap": "none", "start": "lab", "copy": copy, "max_trials": 20,
            "trials_run": 20, "bad_landings": len(bad), "bad_landing_trials": list(bad), "reached_at": reached,
            "all_errors": [[9.0, 9.0, 9.0]] * 19 + [list(last)], "qp_solve_s": [0.01] * 19,
            "qp_status_counts": {"solved": 19}, "stopped": None}


def _res(rows):
    return {"02_ground_uncertainty": {"table1": rows}}


def _verdict(res, claim_start):
    h, rows = claims.claim_rows(res, report.paper_numbers())
    row = next(r for r in rows if r[0].startswith(claim_start))
    return row[h.index("verdict (on the paper's method as written)")]


def test_a_claim_holds_only_when_most_copies_of_every_case_meet_it():
    good, off = (0.3, 0.5, 0.4), (5.0, 0.0, 0.0)
    rows = [_run(c, "proposed ILC" + LIT, i, good, reached=8) for c in claims.CASES for i in range(5)]
    assert _verdict(_res(rows), "The proposed ILC reaches") == "holds"
    rows[0] = _run("soft ground", "proposed ILC" + LIT, 0, off)  # 4 of 5 = 80 %: still holds
    assert _verdict(_res(rows), "The proposed ILC reaches") == "holds"
    rows[1] = _run("soft ground", "proposed ILC" + LIT, 1, off)  # 3 of 5 on soft ground: that case fails
    assert _verdict(_res(rows), "The proposed ILC reaches") == "partly"
    none = [_run(c, "proposed ILC" + LIT, 0, off) for c in claims.CASES]
    assert _verdict(_res(none), "The proposed ILC reaches") == "does not hold"
    ours_only = [_run(c, "proposed ILC", 0, good, reached=3) for c in claims.CASES]  # our learner decides nothing
    assert _verdict(_res(ours_only), "The proposed ILC reaches") == "not judged yet"


def test_pd_short_and_mpc_landings_rules():
    pd = [_run(c, "PD-type ILC", i, (-12.0, 3.0, 5.0)) for c in claims.CASES for i in range(3)]
    assert _verdict(_res(pd), "The PD-type ILC stops") == "holds"
    pd[0] = _run("soft ground", "PD-type ILC", 0, (-1.0, 3.0, 5.0))
    pd[1] = _run("soft ground", "PD-type ILC", 1, (-30.0, 3.0, 5.0))
    assert _verdict(_res(pd), "The PD-type ILC stops") == "partly"
    mpc = [_run(c, "ILC-MPC" + LIT, i, (2.0, 2.0, 2.0), bad=(5,)) for c in claims.CASES for i in range(2)]
    assert _verdict(_res(mpc), "ILC-MPC gets close") == "holds"
    mpc = [_run(c, "ILC-MPC" + LIT, i, (2.0, 2.0, 2.0), bad=(12,)) for c in claims.CASES for i in range(2)]
    assert _verdict(_res(mpc), "ILC-MPC gets close") == "does not hold"  # bad landings, but not in trials 4-7


def test_the_claims_table_has_a_row_per_claim_and_says_what_is_not_judged():
    h, rows = claims.claim_rows({}, report.paper_numbers())
    assert len(rows) >= 8 and all(len(r) == len(h) for r in rows)
    v = h.index("verdict (on the paper's method as written)")
    assert {r[v] for r in rows} == {"not judged yet"}  # nothing ran: nothing is judged
    assert "simulation" in claims.markdown({}, report.paper_numbers())


def test_faster_from_the_simple_jump_is_judged_from_the_copies_medians():
    from jumpilc_core.experiments import regimes

    def pop(ks):
        return regimes.population([{"reached_at": k, "trials_run": k or 20, "bad_landings": 0, "all_errors": []}
                                   for k in ks], 20)

    rows = [{"task": "a", "population": {"from_scratch_paper": pop([12, 12, 14]), "from_skill_paper": pop([4, 5, 6])}},
            {"task": "b", "population": {"from_scratch_paper": pop([None, None, 18]), "from_skill_paper": pop([9, 9, 9])}}]
    res = {"05_simple_to_hard": {"table2": rows}}
    assert _verdict(res, "From the simple jump") == "holds"  # 12 / 5 = 2.4x; 21 / 9 = 2.3x (not reached: cap + 1)
    rows[1]["population"]["from_skill_paper"] = pop([15, 16, 12])  # 21 / 15 = 1.4x
    assert _verdict(res, "From the simple jump") == "partly"
    rows[0]["population"]["from_skill_paper"] = pop([None, None, None])  # from the jump never reached: 12 / 21
    assert _verdict(res, "From the simple jump") == "does not hold"


def test_table2_says_why_the_paper_method_as_written_has_no_run_from_its_table1_copies():
    """Table II's 2-5x row names how many Table I copies the paper's method as written reached (its simple jump)."""
    rows = [_run(c, "proposed ILC" + LIT, i, (5.0, 0.0, 0.0), reached=9 if (c, i) == ("hard ground", 0) else None)
            for c in claims.CASES for i in range(4)]
    h, out = claims.claim_rows(_res(rows), report.paper_numbers())
    row = next(r for r in out if r[0].startswith("From the simple jump"))
    assert "reaches the target in 1 of 12 Table I copies" in row[h.index("the paper's method as written (ours running it)")]
    assert claims.DIVERGENCE in claims.markdown({}, report.paper_numbers())
