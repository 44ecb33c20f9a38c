"""Table II (trials to reach the target) and its per-run detail: position-only reach, first trial on the box, safety."""

from __future__ import annotations

from ..ilc import ILCConfig
from .format import NOT_RUN, _trials_cell

def _count(r: dict | None, cap: int | None) -> str:
    if r is None:
        return NOT_RUN
    if r.get("error"):
        return "QP failed"
    if r.get("reached_at"):
        return str(r["reached_at"])
    if r.get("stopped"):
        return _stopped(r["stopped"])
    return f"not in {r.get('trials') or cap}"


def _stopped(stopped: dict) -> str:
    """Why a run stopped early: its update failed, or (the surrogate) a trial's files failed the plausibility checks."""
    if stopped.get("refused_trial"):
        return f"trial {stopped['refused_trial']}'s files refused"
    return f"QP failed after trial {stopped['after_trial']}"


def _qp_short(r: dict | None) -> str:
    """"not plain / updates" of one run (e.g. "2/19"); "—" if it has none."""
    counts = (r or {}).get("qp_status_counts") or {}
    total = sum(counts.values())
    return f"{total - counts.get('solved', 0)}/{total}" if total else "—"


SURROGATES = (("mild", "table2_exp"), ("paper", "table2_exp_paper"))
"""Notebook 06's surrogate levels and the result keys of their Table II [Exp] rows."""


def _qp_cell(s: dict | None, sur: dict[str, dict | None], exp: bool) -> str:
    """Table II's QP column: not-plain / all updates of each run (sim scratch, skill; each surrogate's)."""
    cell = f"sim {_qp_short(s and s.get('from_scratch'))}, {_qp_short(s and s.get('from_skill'))}"
    if exp:
        for lvl, h in sur.items():
            if h is not None:
                cell += f"; {lvl} surrogate {_qp_short(h.get('from_scratch'))}, {_qp_short(h.get('from_skill'))}"
    return cell


def _table2_sources(res: dict) -> tuple[dict, dict[str, dict]]:
    sim = {r["task"]: r for r in res.get("05_simple_to_hard", {}).get("table2", [])}
    nb = res.get("06_hardware_logs", {})
    return sim, {lvl: {r["task"]: r for r in nb.get(key, [])} for lvl, key in SURROGATES}


def _population_text(pop: dict) -> str:
    """"median 11 [IQR 10-12], 9 of 10 reached" of a :func:`jumpilc_core.experiments.regimes.population`."""
    med = "" if pop["median"] is None else f"median {pop['median']:g} [IQR {pop['iqr'][0]:g}-{pop['iqr'][1]:g}], "
    return f"{med}{pop['reached']} of {pop['copies']} reached"


def _population_cell(row: dict | None, key: str) -> str:
    """" (median 11 [IQR 10-12], 9 of 10 reached)" of a start's copies; "" for a single plant."""
    pop = ((row or {}).get("population") or {}).get(key)
    if not pop or pop["copies"] < 2:
        return ""
    return f" ({_population_text(pop)})"


SIM_COLUMNS = {"from_scratch": (("from_scratch_paper", "ours (sim), the paper's stages 5 / 5"),
                                ("from_scratch", f"ours (sim), our stages {ILCConfig().stage1_trials} / {ILCConfig().stage2_trials}")),
               "from_skill": (("from_skill_paper", "ours (sim), the paper's protocol: the skill's own command"),
                              ("from_skill", "ours (sim) + a new TO, the skill's correction, the skill prior"))}
"""Table II's simulation columns per start: (row key, header). The first is the paper's protocol run by our learner;
the next adds what its header says (issue 41, item 5)."""


def _skill_header(sim: dict) -> str:
    """The ``from_skill`` column's header from what its runs did: a new TO with the correction, or (a skill on the lab's
    1 ms grid) the skill's own command with the skill prior."""
    runs = [r["from_skill"] for r in sim.values() if r.get("from_skill")]
    kinds = {(r.get("transfer") or {}).get("transfer", "correction") for r in runs}
    if kinds == {"skill"}:
        return ("ours (sim) + the skill prior (the skill's own command: the lab's skills are on a 1 ms grid, where "
                "our TO plans no new target)")
    return SIM_COLUMNS["from_skill"][1][1]


def table2_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Table II as (header, rows): trials to the target from scratch / from the simple jump, the paper's and ours:
    per start copy 0's count with the population of plant copies in brackets (where the run had copies), the
    paper's protocol first; the surrogates' [Exp] rows (notebook 06)."""
    sim, sur = _table2_sources(res)
    regime = {r["task"]: r for r in res.get("06_hardware_logs", {}).get("table2_exp_regime") or []}
    have = {key for r in sim.values() for key, v in r.items() if v and key.startswith("from_")}
    header = ["task", "tag"]
    columns = {}
    for kind, start in (("from_scratch", "from scratch"), ("from_skill", "from the simple jump")):
        columns[kind] = [(key, _skill_header(sim) if key == "from_skill" else h) for key, h in SIM_COLUMNS[kind]
                         if key in have or key == kind]
        header += [f"{start}: paper"] + [f"{start}: {h}" for _, h in columns[kind]]
        header += [f"{start}: ours ({lvl} surrogate)" for lvl in sur]
        if regime:
            header.append(f"{start}: ours (hardware regime, {REGIME_COLUMNS[kind][1]})")
    header.append("QP updates not a plain solve (from scratch, from the simple jump)")
    rows = []
    for p in paper["table2"]:
        s, exp = sim.get(p["task"]), p["tag"] == "Exp"
        hs = {lvl: by.get(p["task"]) for lvl, by in sur.items()}
        row = [p["task"], p["tag"]]
        for kind, paper_n in (("from_scratch", p["from_scratch"]), ("from_skill", p["from_skill"])):
            row.append(paper_n)
            row += [_count(s and s.get(key), s and s.get("max_trials")) + _population_cell(s, key)
                    for key, _ in columns[kind]]
            row += [_count(h and h.get(kind), h and h.get("max_trials")) if exp else "—" for h in hs.values()]
            if regime:
                row.append(_regime_cell(regime.get(p["task"]), REGIME_COLUMNS[kind][0]) if exp else "—")
        rows.append(row + [_qp_cell(s, hs, exp)])
    return header, rows


REGIME_COLUMNS = {"from_scratch": ("scratch_paper", "the paper's stages 5 / 5"),
                  "from_skill": ("skill_paper", "the paper's protocol, from the 40 cm jump learned on each copy")}
"""Table II's hardware-regime columns per start: (notebook 06's ``table2_exp_regime`` kind, header)."""


def _regime_cell(row: dict | None, kind: str) -> str:
    """"median 9 [IQR 8-10], 9 of 10 reached" of a [Exp] task's hardware-regime copies (surrogate, simulation)."""
    pop = ((row or {}).get("population") or {}).get(kind)
    return _population_text(pop) if pop else "—"


ON_BOX_CLEARANCE = 0.15
"""A box trial ended on the box if its CoM ends at least this high (m) above the box top, without a crash."""


def _first(rows_errs: list, pred) -> str:
    return next((str(k + 1) for k, e in enumerate(rows_errs) if pred(k, e)), "no")


def _detail(task: dict, run: dict | None, plant: str, start: str, tol_cm: tuple[float, float]) -> list:
    """One row of the Table II detail: full reach, position-only reach (|e_x|, |e_z| within ``tol_cm``), first
    trial on the box, safety."""
    if run is None or run.get("errors") is None:
        return [task["task"], start, plant, _count(run, None), "—", "—", "—", "—", "—"]
    errs, box_z = run["errors"], task["z"]
    pos = _first(errs, lambda k, e: abs(e[0]) <= tol_cm[0] and abs(e[1]) <= tol_cm[1])
    if box_z > 0 and run.get("end_z_m"):
        crash = set(run.get("crash_trials") or ())
        on_box = _first(errs, lambda k, e: (run["end_z_m"][k] or 0.0) - box_z >= ON_BOX_CLEARANCE and k + 1 not in crash)
    else:
        on_box = "—"
    crashes = run.get("crash_trials")
    return [task["task"], start, plant, _count(run, None), pos, on_box, run.get("bad_landings"),
            _trials_cell(run.get("bad_landing_angle_trials")),
            "—" if crashes is None else (", ".join(map(str, crashes)) or "none")]


def table2_detail_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Per Table II run: trials to the full target, to the position only (pitch ignored), first on the box, safety."""
    from ..experiments import TABLE2_TASKS
    from ..ilc import ILCConfig

    z_of = {t.name: t.z for t in TABLE2_TASKS}
    cfg = ILCConfig()  # the learner's own tolerances (the runs use the defaults)
    tol_cm = (100 * cfg.tol_x, 100 * cfg.tol_z)
    sim, sur = _table2_sources(res)
    header = ["task", "start", "plant", "reached (x, z, θ)", "position only (x, z)", "first trial on the box",
              "bad landings (tipped over after touch-down)", "landing angle above 70° (the paper's count)",
              "crash trials (knee or trunk contact)"]
    rows = []
    for p in paper["table2"]:
        task = {"task": p["task"], "z": z_of.get(p["task"], 0.0)}
        for kind, start in (("from_scratch_paper", "from scratch, the paper's stages"), ("from_scratch", "from scratch"),
                            ("from_skill_paper", "from the simple jump, the paper's protocol"),
                            ("from_skill", "from the simple jump")):
            plants = [("simulation", sim.get(p["task"]))]
            if p["tag"] == "Exp" and kind in ("from_scratch", "from_skill"):
                plants += [(f"{lvl} surrogate (simulation)", by.get(p["task"])) for lvl, by in sur.items()]
            rows += [_detail(task, (r or {}).get(kind), plant, start, tol_cm) for plant, r in plants
                     if r is not None and (kind in ("from_scratch", "from_skill") or r.get(kind))]
    return header, rows


def skills_note(res: dict) -> str:
    """Table II's sentence on the simple jumps its "from the simple jump" columns start from: whether each was reached
    (a run that reached none gives its best trial: :func:`jumpilc_core.ilc.start.skill_trial`), from the runs'
    results (notebooks 05 and 06); "" when none ran."""
    def said(reached_at, trials) -> str:
        return f"reached at trial {reached_at}" if reached_at else f"not reached in {trials} trials (its best trial)"

    parts = []
    for name, s in sorted((res.get("05_simple_to_hard", {}).get("skills") or {}).items()):
        parts.append(f"sim {name}: {said(s.get('reached_at'), s.get('max_trials'))}")
    nb6 = res.get("06_hardware_logs", {})
    for key, lvl in (("story", "mild"), ("story_paper", "paper")):
        s = (nb6.get(key) or {}).get("surrogate")
        if s:
            parts.append(f"{lvl} surrogate's forward 40 cm: {said(s.get('reached_at'), s.get('trials'))}")
    hw = [r for r in nb6.get("hardware_regime") or [] if r.get("kind") == "sim_skill"]
    if hw:
        n = sum(r.get("reached_at") is not None for r in hw)
        parts.append(f"the hardware regime's forward 40 cm from the simulation skill: reached on {n} of {len(hw)} "
                     "copies (the others' skills: their best trials)")
    return ("The simple jumps the 'from the simple jump' columns start from (a run that reached none gives its best "
            "trial, jumpilc_core.ilc.start.skill_trial): " + "; ".join(parts) + ".") if parts else ""
