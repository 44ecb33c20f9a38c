"""The paper's claims, one row each, judged in the regime it makes them in (``figures/claims.md``; issue 41, item 6).

Each row gives the claim, the paper's number, the regime we judge it in, what the paper's method as written does
there (``ILCConfig.paper_literal`` with the paper's controller), what our learner does, and a verdict computed from
those numbers by a rule stated in the row's text (:data:`SHARE_HOLDS` and the rules below). A verdict comes from a
population of seeded plant copies (:mod:`jumpilc_core.experiments.regimes`), never from one run: a claim whose
rows have no population yet is "not judged yet" and says what is missing. All our numbers are simulation.

Verdicts: "holds" (the rule met in every case the claim covers), "partly" (in some), "does not hold" (in none),
"not judged yet" (no population, or the regime it needs is not built; the row says which).
"""

from __future__ import annotations

import numpy as np

from .format import _md
from .table1 import LITERAL, _population, _rows_of

SHARE_HOLDS = 0.8
"""A case holds when at least this share of its copies meets the claim's rule."""
PD_SHORT_MARGIN_CM = 2.5
"""The PD-type ILC's "10-15 cm short" holds for a copy whose last-trial |e_x| is within the paper's range widened by
this much on each side ("about")."""
BAD_TRIALS = (4, 7)
"""The trials in which the paper's ILC-MPC "lands badly" (its Results on Table I)."""
QP_BUDGET_S = 1.0
"""The paper: the QP is "typically solved within a second for each trial"."""
CASES = ("soft ground", "hard ground", "2 kg payload")


def _copies(res: dict, case: str, method: str) -> list[dict]:
    """Every copy of a Table I row in the paper's sim regime."""
    from ..experiments.table1 import copies_of

    return copies_of(_rows_of(res), case, method)


def _lab_runs(res: dict, method: str) -> list[dict]:
    """Every Table I run of ``method`` in the paper's sim regime (every case and copy)."""
    from ..experiments.table1 import in_regime

    return [r for r in _rows_of(res) if r["method"] == method and in_regime(r)]


def _verdict(per_case: list[bool]) -> str:
    if not per_case:
        return "not judged yet"
    return "holds" if all(per_case) else "partly" if any(per_case) else "does not hold"


def _share(copies: list[dict], rule) -> float:
    runs = [r for r in copies if "all_errors" in r]
    return sum(bool(rule(r)) for r in runs) / len(copies) if copies else 0.0


def _reaches_and_stays(res: dict, method: str) -> tuple[str, list[bool]]:
    """(text, per-case holds) of "reaches about 1 cm / 1 deg within 20 trials and stays"."""
    cells, holds = [], []
    for case in CASES:
        pop = _population(res, case, method)
        if pop is None:
            continue
        cells.append(f"{case}: reached in {pop['reached']} of {pop['copies']}, last trial within tolerance in "
                     f"{pop['ends_within']} of {pop['copies']}")
        holds.append(pop["ends_within"] >= SHARE_HOLDS * pop["copies"])
    return "; ".join(cells) or "not run", holds


def _pd_short(res: dict, paper: dict) -> tuple[str, list[bool]]:
    lo, hi = paper["pd_ilc"]["short_of_target_cm"]
    cells, holds = [], []
    for case in CASES:
        cp = _copies(res, case, "PD-type ILC")
        ex = [abs(r["all_errors"][-1][0]) for r in cp if r.get("all_errors")]
        if not ex:
            continue
        share = _share(cp, lambda r: lo - PD_SHORT_MARGIN_CM <= -r["all_errors"][-1][0] <= hi + PD_SHORT_MARGIN_CM)
        cells.append(f"{case}: |e_x| at the last trial median {np.median(ex):.1f} cm "
                     f"({100 * share:.0f} % of {len(cp)} copies {lo - PD_SHORT_MARGIN_CM:g}-{hi + PD_SHORT_MARGIN_CM:g} "
                     "cm short)")
        holds.append(share >= SHARE_HOLDS)
    return "; ".join(cells) or "not run", holds


def _mpc_lands_badly(res: dict, method: str) -> tuple[str, list[bool]]:
    a, b = BAD_TRIALS
    cells, holds = [], []
    for case in CASES:
        cp = _copies(res, case, method)
        if not cp:
            continue
        share = _share(cp, lambda r: any(a <= k <= b for k in (r.get("bad_landing_trials") or [])
                                         + (r.get("bad_landing_angle_trials") or [])))
        never = _share(cp, lambda r: not r.get("reached_at"))
        cells.append(f"{case}: a bad landing (tipped over, or landing angle above 70°) in trials {a}-{b} in "
                     f"{100 * share:.0f} %, not reached in "
                     f"{100 * never:.0f} % of {len(cp)} copies")
        holds.append(share >= SHARE_HOLDS and never >= SHARE_HOLDS)
    return "; ".join(cells) or "not run", holds


DIVERGENCE = "studies/results/literal_divergence.md"
"""Where the paper's method as written's drift is measured (on the tuning set)."""


def _no_table2_literal(res: dict) -> str:
    """Why Table II has no run of the paper's method as written: the simple jump it would transfer, counted on Table I."""
    pops = [p for p in (_population(res, case, "proposed ILC" + LITERAL) for case in CASES) if p is not None]
    if not pops:
        return "the paper's method as written has no Table II run"
    return (f"the paper's method as written has no Table II run: from the lab's 60 cm reference it reaches the target "
            f"in {sum(p['reached'] for p in pops)} of {sum(p['copies'] for p in pops)} Table I copies, so it learns no "
            f"simple jump of its own to transfer (why: {DIVERGENCE})")


def _qp_time(res: dict, method: str) -> tuple[str, list[bool]]:
    times = [t for r in _lab_runs(res, method) for t in (r.get("qp_solve_s") or []) if t is not None]
    if not times:
        return "not run", []
    return (f"{len(times)} updates, median {1e3 * np.median(times):.0f} ms, the longest {max(times):.2f} s",
            [max(times) <= QP_BUDGET_S])


def _limits(res: dict, method: str) -> tuple[str, list[bool]]:
    """Every update of the method's Table I runs passed the independent check (friction, torque, voltage at every
    1 ms sample); a failed one stops its run with the reason, so a stopped run counts against it."""
    runs = _lab_runs(res, method)
    if not runs:
        return "not run", []
    n = sum(sum((r.get("qp_status_counts") or {}).values()) for r in runs)
    stopped = sum(1 for r in runs if r.get("stopped") or "error" in r)
    return (f"{n} updates in {len(runs)} runs passed the independent check; {stopped} runs stopped at a failed one",
            [stopped == 0])


NOT_YET = "not judged yet"
FASTER = 2.0
"""The least ratio of trials (from scratch / from the simple jump) the paper's "2-5x faster" allows."""


def _faster(res: dict, scratch: str, skill: str) -> tuple[str, list[bool]]:
    """Per Table II simulated task, the ratio of the copies' median trials to target from scratch and from the
    simple jump (a copy that did not reach counts as the cap + 1)."""
    rows = (res.get("05_simple_to_hard") or {}).get("table2") or []
    cells, holds = [], []
    for r in rows:
        pops = r.get("population") or {}
        a, b = pops.get(scratch), pops.get(skill)
        if not a or not b or a["copies"] < 2:
            continue
        med = [float(np.median([k or (p["max_trials"] + 1) for k in p["reached_at"]])) for p in (a, b)]
        ratio = med[0] / med[1]
        cells.append(f"{r['task']}: {med[0]:g} / {med[1]:g} = {ratio:.1f}x")
        holds.append(ratio >= FASTER)
    return "; ".join(cells) or "no population", holds


def _hardware_rows(res: dict, paper: dict) -> list[list]:
    """The claims judged in the hardware regime (notebook 06's ``hardware_regime`` runs): on our learner, as the
    rules say (the paper's method as written is not run there)."""
    rows = []
    hw = paper["sim_to_hardware"]
    hw_rows = res.get("06_hardware_logs", {}).get("hardware_regime")
    regime = "hardware regime (surrogate, simulation), calibrated on the first trial's distance and landing angle"
    if hw_rows:
        from .calibration import held_out

        h = held_out(hw_rows, hw)
        s, sp, sc = h["sim_skill"], h["scratch_paper"], h["scratch"]
        firsts = [x for x in s["first_landing_m"] if x is not None]
        reach_ok = s["reached"] >= SHARE_HOLDS * s["copies"]
        more = None if s["median_reached_at"] is None else s["median_reached_at"] - 1
        few_ok = reach_ok and more is not None and more <= hw["more_trials"]
        small_ok = s["all_landings_small"] >= SHARE_HOLDS * s["copies"]
        text = (f"first jump {100 * min(firsts):.1f}-{100 * max(firsts):.1f} cm (calibrated); {s['reached']} of "
                f"{s['copies']} copies reach 40 cm, median {more:g} more trials; {s['all_landings_small']} of "
                f"{s['copies']} land under {hw['landing_angle_below_deg']:g}° in every trial" if firsts and more is not None
                else f"{s['reached']} of {s['copies']} copies reach 40 cm")
        rows.append(["Sim-to-hardware: the 40 cm jump learned in simulation first lands at 19 cm, then reaches 40 cm in 9 "
                     "more trials, with a landing angle under 10° for all jumps",
                     f"{hw['first_jump_cm']:g} cm, {hw['more_trials']} more, under {hw['landing_angle_below_deg']:g}°",
                     regime, "not run in this regime (the verdict is on our learner)",
                     text, _verdict([few_ok, small_ok]),
                     f"on our learner (Stage III from the skill's own command: a lab reference has no TO to transfer "
                     f"to); the 19 cm is the calibration's (not judged); \"9 more\" holds when at least {SHARE_HOLDS:.0%} of "
                     "the copies reach 40 cm within 20 trials with a median of at most 9 more; \"under 10° for all "
                     f"jumps\" when at least {SHARE_HOLDS:.0%} of the copies land under 10° in every trial"])
        fast_ok = (reach_ok and sp["reached"] >= SHARE_HOLDS * sp["copies"] and s["median_reached_at"] is not None
                   and sp["median_reached_at"] is not None and s["median_reached_at"] < sp["median_reached_at"])
        med = lambda v: "—" if v is None else f"{v:g}"  # noqa: E731
        rows.append(["On hardware, learning the 40 cm jump from scratch takes 15 trials, more than from the jump "
                     "learned in simulation (1 + 9)", f"{hw['hardware_from_scratch_trials']} from scratch, "
                     f"{1 + hw['more_trials']} from the simulation skill", regime,
                     f"not run in this regime; our learner with the paper's stages (5 / 5): {sp['reached']} of "
                     f"{sp['copies']} reach, median {med(sp['median_reached_at'])}",
                     f"from scratch with our stages: {sc['reached']} of {sc['copies']} reach, median "
                     f"{med(sc['median_reached_at'])}; from the simulation skill: median {med(s['median_reached_at'])}",
                     _verdict([fast_ok]),
                     f"on our learner: holds when at least {SHARE_HOLDS:.0%} of the copies reach 40 cm both ways and the "
                     "median from the simulation skill is below the median from scratch with the paper's stages"])
    else:
        rows.append(["Sim-to-hardware: the 40 cm jump learned in simulation first lands at 19 cm, then reaches 40 cm "
                     "in 9 more trials, with a landing angle under 10° for all jumps",
                     f"{hw['first_jump_cm']:g} cm, {hw['more_trials']} more, under {hw['landing_angle_below_deg']:g}°",
                     regime, "no hardware-regime runs in the results", "—", NOT_YET, "needs notebook 06"])
    rows.append(_small_landing_row(res, paper, regime))
    return rows


def _small_landing_row(res: dict, paper: dict, regime: str) -> list:
    """"Learning from the 40 cm jump keeps a small landing angle during the whole learning progress" (Task II on
    hardware) over the hardware regime's copies (notebook 06, ``table2_exp_regime``): a run holds when every trial lands
    under the paper's Task I bound (10°; the paper gives no number for "small")."""
    from .calibration import landings_under

    bound = float(paper["sim_to_hardware"]["landing_angle_below_deg"])
    claim = ("On hardware, learning Table II's [Exp] tasks from the 40 cm jump keeps a small landing angle during the "
             "whole learning progress")
    rows = res.get("06_hardware_logs", {}).get("table2_exp_regime")
    if not rows:
        return [claim, "small landing angle", regime, "—", "no [Exp] runs over the regime's copies in the results",
                NOT_YET, "needs notebook 06, section 2c"]
    per_task, parts = [], []
    for r in rows:
        runs = [a for a in r["landings_deg"]["skill_paper"] if a]
        small = [landings_under(a, bound) for a in runs]
        worst = [max(abs(x) for x in a if x is not None) for a in runs]
        share = sum(small) / len(r["landings_deg"]["skill_paper"]) if r["landings_deg"]["skill_paper"] else 0.0
        per_task.append(share >= SHARE_HOLDS)
        parts.append(f"{r['task']}: {sum(small)} of {len(r['landings_deg']['skill_paper'])} copies"
                     + (f" (largest angle per copy {min(worst):.1f}-{max(worst):.1f}°)" if worst else ""))
    return [claim, "small landing angle", regime, "not run in this regime (the verdict is on our learner)",
            "our learner with the paper's protocol (the skill's own command, no new TO): every trial under "
            f"{bound:g}° in " + "; ".join(parts), _verdict(per_task),
            f"a task holds when at least {SHARE_HOLDS:.0%} of its copies land under {bound:g}° (the paper's Task I bound) "
            "in every trial from the 40 cm jump"]


def claim_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """The claims table as (header, rows)."""
    header = ["claim (paper)", "paper's number", "regime", "the paper's method as written (ours running it)",
              "our learner", "verdict (on the paper's method as written)", "rule"]
    rows = []
    sim = "paper's sim regime: the lab's forward 60 cm reference on the URDF A1, seeded copies (simulation)"
    lit_text, lit_holds = _reaches_and_stays(res, "proposed ILC" + LITERAL)
    ours_text, _ = _reaches_and_stays(res, "proposed ILC")
    p1 = [p for p in paper["table1"] if p["method"] == "proposed ILC"]
    rows.append(["The proposed ILC reaches the target (about 1 cm, 1°) within 15-20 trials under unknown ground and "
                 "payload (Table I)",
                 "; ".join(f"{p['case']}: trial 20 {', '.join(f'{v:g}' for v in p['errors'][20])}" for p in p1), sim,
                 lit_text, ours_text, _verdict(lit_holds),
                 f"a case holds when at least {100 * SHARE_HOLDS:.0f} % of its copies end (trial 20) within "
                 "1 cm, 2 cm, 2°"])
    pd_text, pd_holds = _pd_short(res, paper)
    lo, hi = paper["pd_ilc"]["short_of_target_cm"]
    rows.append(["The PD-type ILC stops 10-15 cm short of the target", f"{lo:g}-{hi:g} cm short", sim, pd_text,
                 "(a baseline: the same)", _verdict(pd_holds),
                 f"a copy holds when it ends {lo - PD_SHORT_MARGIN_CM:g}-{hi + PD_SHORT_MARGIN_CM:g} cm short"])
    mpc_lit, mpc_lit_holds = _mpc_lands_badly(res, "ILC-MPC" + LITERAL)
    mpc_ours, _ = _mpc_lands_badly(res, "ILC-MPC")
    mp = [p for p in paper["table1"] if p["method"] == "ILC-MPC"]
    rows.append([f"ILC-MPC gets close but lands badly in trials {BAD_TRIALS[0]}-{BAD_TRIALS[1]} and does not reach the "
                 "target in 20 trials",
                 "; ".join(f"{p['case']}: {p['bad_landings']} landings above 70°, reached {'yes' if p['reached'] else 'no'}"
                           for p in mp), sim, mpc_lit, mpc_ours, _verdict(mpc_lit_holds),
                 f"a case holds when at least {100 * SHARE_HOLDS:.0f} % of its copies land badly in those trials and "
                 "as many do not reach"])
    qp_lit, qp_lit_holds = _qp_time(res, "proposed ILC" + LITERAL)
    qp_ours, _ = _qp_time(res, "proposed ILC")
    rows.append(["The QP is solved within a second for each trial", "typically within 1 s", sim, qp_lit, qp_ours,
                 _verdict(qp_lit_holds), f"every update of the runs within {QP_BUDGET_S:g} s (this machine)"])
    lim_lit, lim_lit_holds = _limits(res, "proposed ILC" + LITERAL)
    lim_ours, _ = _limits(res, "proposed ILC")
    rows.append(["The learned forces keep the friction, torque and voltage limits", "μ = 0.6, 33.5 N·m, 21.5 V", sim,
                 lim_lit, lim_ours, _verdict(lim_lit_holds),
                 "every update's solution passes the independent check at every 1 ms sample"])
    fast_lit, fast_holds = _faster(res, "from_scratch_paper", "from_skill_paper")
    fast_ours, _ = _faster(res, "from_scratch", "from_skill")
    rows.append(["From the simple jump, learning is 2-5x faster than from scratch (Table II)",
                 "; ".join(f"{r['task']}: {r['from_scratch']} / {r['from_skill']}" for r in paper["table2"]),
                 "the paper's simulation regime: the lab's file or our TO on the lab's fitted model, the lab's simple "
                 "jumps learned in simulation, on seeded copies of the URDF's A1 (simulation)",
                 f"({_no_table2_literal(res)}; our learner with the paper's protocol) " + fast_lit,
                 "(ours: our stages; from the jump the skill prior, a new TO and the skill's correction where the skill's "
                 "grid allows: figures/table2.md's header) " + fast_ours,
                 _verdict(fast_holds),
                 f"a task holds when its copies' median trials from scratch are at least {FASTER:g}x those from the "
                 f"simple jump (not reached: counted as the cap + 1); the paper's protocol: its stages from scratch, the "
                 "skill's own command from the jump"])
    rows += _hardware_rows(res, paper)
    mpc = paper["srb_mpc_box_50_20"]
    mpc_text, mpc_holds = _srb_mpc_short(res, mpc["falls_short_at_cm"])
    rows.append(["SRB-MPC falls short on the box (50, 20) cm, at about 40 cm", f"at {mpc['falls_short_at_cm']:g} cm",
                 "the paper's simulation regime (notebook 04): our TO on the lab's fitted model, seeded copies of the "
                 "URDF's A1 (simulation)", mpc_text, "(a baseline: the same)", mpc_holds,
                 f"holds when at least {100 * SHARE_HOLDS:.0f} % of the copies land within {SRB_MPC_BAND_CM:g} cm of "
                 f"{mpc['falls_short_at_cm']:g} cm; partly when as many fall short of 50 cm by more than the 1 cm "
                 "tolerance"])
    return header, rows


SRB_MPC_BAND_CM = 5.0
"""cm either side of the paper's "about 40 cm" a copy's SRB-MPC landing counts as that."""


def _srb_mpc_short(res: dict, short_at_cm: float) -> tuple[str, str]:
    """(text, verdict) of "SRB-MPC falls short at about 40 cm" over notebook 04's copies."""
    pop = (res.get("04_mpc_vs_ilc") or {}).get("mpc_population")
    if not pop:
        return "not run over copies", NOT_YET
    x = np.array([50.0 + r["e_x_cm"] for r in pop])
    band = float(np.mean(np.abs(x - short_at_cm) <= SRB_MPC_BAND_CM))
    short = float(np.mean(x < 49.0))
    verdict = "holds" if band >= SHARE_HOLDS else "partly" if short >= SHARE_HOLDS else "does not hold"
    return (f"lands at median {np.median(x):.1f} cm of 50 (range {x.min():.1f}-{x.max():.1f}) over {len(x)} copies; "
            f"{100 * band:.0f} % within {SRB_MPC_BAND_CM:g} cm of {short_at_cm:g} cm, {100 * short:.0f} % short of 49 "
            f"cm; {sum(r['crashed'] for r in pop)} crashed", verdict)


def markdown(res: dict, paper: dict) -> str:
    """``figures/claims.md``."""
    h, rows = claim_rows(res, paper)
    return ("# The paper's claims, judged\n\nGenerated by `jumpilc report` from the results of `make figures` "
            "(jumpilc_core.report.claims). **All our numbers are simulation.** A verdict is computed from a population "
            "of seeded plant copies by the row's rule; \"not judged yet\" says what is missing. The verdict is on the "
            "paper's method as written (its QP, stages, weights, controller; `jumpilc learn --paper-literal`); our "
            "learner's numbers sit beside it. Where a regime runs our learner only (the hardware regime's rows), the "
            "verdict is on our learner, and the rule says so. Why the paper's method as written does not reach the "
            f"target here (measured on the tuning set): `{DIVERGENCE}` and the README's \"the paper's method as "
            "written\".\n\n" + _md(h, rows))
