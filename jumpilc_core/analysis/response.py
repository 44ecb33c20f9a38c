"""How the plant answered the learner, update by update, and why a run that misses its goal stalls there.

Issue 15 asks, for every goal a run misses, which row, by how much, and the measured cause. This module measures
it from what any run folder holds, simulated or hardware: its ``summary.json`` (trial k's errors at t = N, actual
minus target, the table's numbers) and its ``updates.json`` (the learner's own reports). No trial log is read, so
a pruned run folder or a robot's run diagnoses the same way. Nothing here changes a run.

For each update k that trial k+1 followed (the skill prior's update 0 has no trial 0 and is left out; an update
that stepped from another trial, ``step_from`` != k, is left out), per component (x, z, pitch; cm, cm, deg):

* ``asked``: the move of the body at N the learner's QP predicted for its step (``predicted_final_change``);
* ``answered``: the move trial k+1 measured, E_{k+1} - E_k;
* ``expected``: the error at N the learner's own model expected trial k+1 to leave (``predicted_final_error``; it
  is reckoned from the learner's errors, which continue the flight after an early touch-down, so it can differ
  from the table's error by the landing's first milliseconds).

A run stalls on a component when that component is outside its tolerance in most of the run's last
:data:`LAST` trials before the one that reached the target (all of its last trials if none did), unless most of
those trials landed badly or crashed (then the run ends in unsafe trials, and nothing stalls). Over the updates
that made those trials, in units of the component's tolerance:

* ``residual``: the median |expected|. Above 1, the learner's own step leaves the component outside: its QP,
  under its constraints and weights, finds no step that fixes it ("the learner's step falls short");
* ``gain``: the least-squares gain of answered on asked, sum(asked * answered) / sum(asked^2). 1 is the SRB
  model's prediction; a small gain means the plant gives little of what the learner asks ("the plant answers
  little"), a negative one that it moves against it.

A run that reached its target and then left it (:func:`leaves`) is measured over the updates between reaching and
its first unsafe trial: the same gain per component, and how late its take-off came against the schedule (the
summary rows' ``takeoff_delay_ms``; the one number here read from the trials, by the learner's own summary).

:func:`table_misses` applies issue 15's goals to Table II's rows (from scratch: within the trial cap; from the
simple jump: within the paper's count) and diagnoses each run that misses one; :func:`markdown` writes the table
``figures/goal_misses.md`` (:mod:`jumpilc_core.report`); ``jumpilc diagnose RUN`` prints one run's diagnosis.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import files
from ..ilc import load_reports

LAST = 5
"""Trials at the end of a run over which a stall is measured."""
COMPONENTS = ("x", "z", "pitch")
"""The body's components at N the goals judge, in the summary's units (cm, cm, deg)."""
SI_TO_REPORT = np.array([100.0, 100.0, np.rad2deg(1.0)])
"""m, m, rad -> cm, cm, deg (the update reports are SI, the summary is in the tables' units)."""
SMALL_GAIN = 0.5
"""A plant that answers less than this share of the asked move "answers little"."""
AGAINST = -0.1
"""A gain below this: the plant moves against the learner (between it and :data:`SMALL_GAIN`: "answers little")."""
STARTS = {"from_scratch": "from scratch", "from_skill": "from the simple jump"}
"""Table II's starts that carry a goal (the paper's own transfer, ``from_skill_paper``, is shown, not a goal)."""


def _summary(run: str | Path) -> dict:
    return files.read_json(Path(run) / "summary.json")


def _tolerances(summary: dict) -> np.ndarray:
    t = summary["tolerances"]
    return np.array([t["x_cm"], t["z_cm"], t["theta_deg"]], float)


def _errors(summary: dict) -> dict[int, np.ndarray]:
    return {r["k"]: np.array([r["e_x_cm"], r["e_z_cm"], r["e_theta_deg"]], float) for r in summary["trials"]}


def _unsafe(row: dict) -> bool:
    """Whether a summary row's trial landed badly or crashed."""
    return bool(row.get("bad_landing") or row.get("crashed"))


def moves(run: str | Path) -> list[dict]:
    """Per update k that trial k+1 followed: {"k", "stage", "error" (E_k), "asked", "answered", "expected"} (cm, cm,
    deg; module docstring)."""
    return _moves(_summary(run), load_reports(run))


def _moves(summary: dict, reports: dict) -> list[dict]:
    errors = _errors(summary)
    out = []
    for key, rep in sorted(reports.items(), key=lambda kv: int(kv[0])):
        k = int(key)
        if k < 1 or k + 1 not in errors or "predicted_final_change" not in rep or rep.get("step_from", k) != k:
            continue
        out.append({"k": k, "stage": rep.get("stage"), "error": errors[k].tolist(),
                    "asked": (SI_TO_REPORT * np.asarray(rep["predicted_final_change"], float)[:3]).tolist(),
                    "answered": (errors[k + 1] - errors[k]).tolist(),
                    "expected": (SI_TO_REPORT * np.asarray(rep["predicted_final_error"], float)[:3]).tolist()})
    return out


def gain(asked: np.ndarray, answered: np.ndarray) -> float | None:
    """sum(asked * answered) / sum(asked^2), or None when nothing was asked."""
    a, m = np.asarray(asked, float), np.asarray(answered, float)
    den = float(a @ a)
    return None if den <= 1e-12 else float(a @ m) / den


def stall(run: str | Path, last: int = LAST) -> dict:
    """Why a run ends where it does (module docstring): per component over its last ``last`` trials, how often it is
    outside its tolerance, its median error, and over the updates that made those trials the learner's own expected
    residual and the plant's gain (tolerance units); the stalled components with a verdict each; the unsafe trials.
    """
    summary = _summary(run)
    tol, errors = _tolerances(summary), _errors(summary)
    reached = summary["reached_at_trial"]
    ks = [k for k in sorted(errors) if reached is None or k < reached][-last:]
    if not ks:
        return {"trials": len(summary["trials"]), "reached_at": reached, "last_trials": [], "components": {},
                "stalled": [], "unsafe_trials": [], "max_torque_nm": None, "updates": 0}
    tail = np.array([errors[k] for k in ks])
    made = [m for m in _moves(summary, load_reports(run)) if m["k"] + 1 in ks]
    comps = {}
    for i, c in enumerate(COMPONENTS):
        outside = int(np.sum(np.abs(tail[:, i]) > tol[i]))
        cell = {"outside": outside, "of": len(ks), "median": float(np.median(tail[:, i])), "tolerance": float(tol[i]),
                "residual": None, "gain": None, "asked": None}
        if made:
            asked = np.array([m["asked"][i] for m in made]) / tol[i]
            answered = np.array([m["answered"][i] for m in made]) / tol[i]
            cell.update(residual=float(np.median(np.abs([m["expected"][i] for m in made]))) / tol[i],
                        gain=gain(asked, answered), asked=float(np.median(np.abs(asked))))
        comps[c] = cell
    rows = summary["trials"]
    unsafe_tail = [r["k"] for r in rows if r["k"] in ks and _unsafe(r)]
    for cell in comps.values():
        stalled = 2 * cell["outside"] > len(ks)
        cell["verdict"] = None if not stalled else (
            f"the run ends in unsafe trials ({len(unsafe_tail)} of its last {len(ks)}), no stall to measure"
            if 2 * len(unsafe_tail) > len(ks) else verdict(cell))
    return {"trials": len(rows), "reached_at": reached, "last_trials": ks, "components": comps,
            "stalled": [c for c in COMPONENTS if comps[c]["verdict"]],
            "unsafe_trials": [r["k"] for r in rows if _unsafe(r)],
            "max_torque_nm": [float(min(r["max_abs_torque_nm"] for r in rows)),
                              float(max(r["max_abs_torque_nm"] for r in rows))] if rows else None,
            "updates": len(made)}


def leaves(run: str | Path) -> dict | None:
    """A run that reached the target and then left it (issue 41: the learner diverging after it reached): the trial
    that reached, the first after it outside the tolerances, the first unsafe trial after that, and over the updates
    that made the trials between (reached, first unsafe) the plant's gain per component (module docstring) and the
    measured take-off delays (ms, ``takeoff_delay_ms`` of the summary rows; None where not recorded). None if the run
    did not reach the target or stayed within it."""
    summary = _summary(run)
    tol, errors = _tolerances(summary), _errors(summary)
    reached = summary["reached_at_trial"]
    if reached is None:
        return None
    rows = {r["k"]: r for r in summary["trials"]}
    left = next((k for k in sorted(errors) if k > reached and np.any(np.abs(errors[k]) > tol)), None)
    if left is None:
        return None
    unsafe = next((k for k in sorted(rows) if k > reached and _unsafe(rows[k])), None)
    end = unsafe if unsafe is not None else max(rows) + 1
    made = [m for m in _moves(summary, load_reports(run)) if reached <= m["k"] and m["k"] + 1 < end]
    gains = {c: (gain(np.array([m["asked"][i] for m in made]), np.array([m["answered"][i] for m in made]))
                 if made else None) for i, c in enumerate(COMPONENTS)}
    return {"reached_at": reached, "left_at": left, "first_unsafe": unsafe, "updates": len(made), "gain": gains,
            "takeoff_delay_ms": [rows[k].get("takeoff_delay_ms") for k in sorted(rows) if reached <= k < end]}


def verdict(cell: dict) -> str:
    """A stalled component's cause in words, from its residual and gain (module docstring)."""
    if cell["residual"] is None:
        return "no update to judge"
    if cell["residual"] > 1.0:
        return f"the learner's step falls short (its own model expects {cell['residual']:.1f} tolerances left)"
    g = cell["gain"]
    if g is None:
        return "the learner asks for no move"
    if g < AGAINST:
        return f"the plant moves against the learner (gain {g:+.2f})"
    if g < SMALL_GAIN:
        return f"the plant answers little (gain {g:.2f} of the asked move)"
    return f"the plant answers (gain {g:.2f}) but the steps overshoot or undershoot by turns"


def goal_of(row: dict, start: str) -> int:
    """Issue 15's goal for a Table II row's start: the trial cap from scratch, the paper's count from the simple jump."""
    return row["max_trials"] if start == "from_scratch" else row["paper_from_skill"]


def _goal_runs(rows: list[dict]):
    """(row, start, its label, the run's result) for every run of Table II rows that carries a goal."""
    for r in rows:
        for start, label in STARTS.items():
            run = r.get(start)
            if run and run.get("folder"):
                yield r, start, label, run


def table_misses(rows: list[dict], plant: str, last: int = LAST) -> list[dict]:
    """Every run of Table II rows (``experiments.table2`` / ``table2_exp``) that misses its goal (:func:`goal_of`),
    with its :func:`stall` and its :func:`moves`; ``plant`` names the rows' plant in the table."""
    out = []
    for r, start, label, run in _goal_runs(rows):
        goal, reached = goal_of(r, start), run.get("reached_at")
        if reached is None or reached > goal:
            out.append({"task": r["task"], "start": label, "plant": plant, "goal": goal, "reached_at": reached,
                        "cap": r["max_trials"], "stall": stall(run["folder"], last), "moves": moves(run["folder"])})
    return out


def made_by(rows: list[dict], k: int, reports: dict | None = None) -> str:
    """What made trial k of a run's summary rows: for trial 1 the start's command (from scratch its TO reference,
    from a skill the transferred command), or the skill prior's update when the run's ``reports`` (``updates.json``)
    hold one ("0"); else the update after trial k-1, by its stage ("Stage I".."III"; "the update" without stages)."""
    if k == 1:
        return "the skill prior's update" if "0" in (reports or {}) else "the start's command"
    stage = next((r.get("stage") for r in rows if r["k"] == k - 1), None)
    return f"Stage {'I' * stage}" if stage in (1, 2, 3) else "the update"


def table_unsafe(rows: list[dict], plant: str) -> list[dict]:
    """Every run of Table II rows with a bad-landing or crash trial (issue 15's goal: none): {task, start, plant,
    trials, unsafe_trials, made_by (per unsafe trial, :func:`made_by`)}."""
    out = []
    for r, _, label, run in _goal_runs(rows):
        rows_k = _summary(run["folder"])["trials"]
        unsafe = [t["k"] for t in rows_k if _unsafe(t)]
        if unsafe:
            reports = load_reports(run["folder"])
            out.append({"task": r["task"], "start": label, "plant": plant, "trials": len(rows_k),
                        "unsafe_trials": unsafe, "made_by": [made_by(rows_k, k, reports) for k in unsafe]})
    return out


def saved(res: dict, key: str) -> list[dict] | None:
    """The rows notebooks 05 (a list) and 06 (per surrogate level) saved under ``key`` ("goal_misses", "unsafe") in
    the experiments' results ``res``, in one list; None when neither saved any."""
    sim, sur = res.get("05_simple_to_hard") or {}, res.get("06_hardware_logs") or {}
    if sim.get(key) is None and sur.get(key) is None:
        return None
    return list(sim.get(key) or []) + [m for lvl in (sur.get(key) or {}) for m in sur[key][lvl]]


def _short(m: dict) -> str:
    if m["reached_at"] is None:
        return f"not in {m['cap']}"
    return f"{m['reached_at']} ({m['reached_at'] - m['goal']} more)"


def _component_text(c: str, cell: dict) -> str:
    unit = "deg" if c == "pitch" else "cm"
    return f"{c} {cell['median']:+.1f} {unit} ({cell['outside']} of {cell['of']} outside)"


def _number(v, fmt: str = "{:.2f}") -> str:
    return "—" if v is None else fmt.format(v)


def markdown(misses: list[dict], unsafe: list[dict] | None = None) -> str:
    """``figures/goal_misses.md``: one row per missed goal, the stalled components and their measured cause; then the
    runs with unsafe trials (``unsafe``, :func:`table_unsafe`)."""
    head = ("Issue 15's goals missed in the regenerated tables (simulation; the surrogates are simulation too), one "
            "row per run, diagnosed from its run folder by `jumpilc_core.analysis.response` (`jumpilc diagnose RUN` prints one "
            f"run's). Goal: from scratch, reached within the trial cap; from the simple jump, within the paper's count. "
            f"Over the run's last {LAST} trials: the components outside their tolerance (median error, how often "
            "outside); over the updates that made those trials, in tolerance units: the error the learner's own model "
            "expected its step to leave (residual; above 1, the learner's step itself falls short) and the share of "
            "the asked move the plant gave (gain; 1: as the SRB model predicts).\n\n")
    cols = ["task", "start", "plant", "goal (trials)", "ours", "stalled at the end (last trials)",
            "residual x / z / pitch", "gain x / z / pitch", "cause (per stalled component)", "unsafe trials",
            "largest logged motor torque per trial, least-most (N·m)"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for m in misses:
        s = m["stall"]
        comps = s["components"]
        stalled = "; ".join(_component_text(c, comps[c]) for c in s["stalled"]) or "none (still moving)"
        cause = "; ".join(f"{c}: {comps[c]['verdict']}" for c in s["stalled"]) or "—"
        torque = "—" if not s["max_torque_nm"] else "{:.1f}-{:.1f}".format(*s["max_torque_nm"])
        lines.append("| " + " | ".join([
            m["task"], m["start"], m["plant"], str(m["goal"]), _short(m), stalled,
            " / ".join(_number(comps[c]["residual"]) for c in COMPONENTS),
            " / ".join(_number(comps[c]["gain"], "{:+.2f}") for c in COMPONENTS), cause,
            f"{len(s['unsafe_trials'])} ({', '.join(map(str, s['unsafe_trials'])) or 'none'})", torque]) + " |")
    if not misses:
        lines.append("| every goal of these rows is met |" + " |" * (len(cols) - 1))
    text = head + "\n".join(lines) + "\n"
    if unsafe is not None:
        text += ("\nZero bad landings (issue 15's goal for the proposed method): the runs of these rows with a "
                 "bad-landing or crash trial, and what made each (trial 1: the start's command, before any learning: "
                 "from scratch the TO reference, from the simple jump its transferred command; trial k: the update "
                 "after trial k-1, by its stage).\n\n"
                 "| task | start | plant | unsafe trials | made by | of |\n|---|---|---|---|---|---|\n")
        text += "".join(f"| {u['task']} | {u['start']} | {u['plant']} | {', '.join(map(str, u['unsafe_trials']))} | "
                        f"{_made_by_text(u)} | {u['trials']} |\n" for u in unsafe) or "| none | | | | | |\n"
    return text


def _made_by_text(u: dict) -> str:
    """"the start's command (1), Stage I (2), Stage II (3, 4)": the unsafe trials grouped by what made them."""
    groups: dict[str, list[int]] = {}
    for k, by in zip(u["unsafe_trials"], u.get("made_by") or ["?"] * len(u["unsafe_trials"])):
        groups.setdefault(by, []).append(k)
    return ", ".join(f"{by} ({', '.join(map(str, ks))})" for by, ks in groups.items())


def run_text(run: str | Path, last: int = LAST) -> str:
    """One run's diagnosis as text (``jumpilc diagnose``): its updates' asked and answered moves, then the stall."""
    lines = ["update stage   error at N (cm, cm, deg)     asked move              answered move           "
             "expected error"]
    for m in moves(run):
        f = lambda v: "(" + ", ".join(f"{x:+6.2f}" for x in v) + ")"  # noqa: E731
        lines.append(f"{m['k']:6d} {m['stage'] if m['stage'] is not None else '-':>5} {f(m['error'])} {f(m['asked'])} "
                     f"{f(m['answered'])} {f(m['expected'])}")
    s = stall(run, last)
    lines.append(f"reached at trial {s['reached_at']}" if s["reached_at"] else f"not reached in {s['trials']} trials")
    if not s["components"]:
        lines.append("  no trial before the one that reached: nothing to judge")
    for c in COMPONENTS if s["components"] else ():
        cell = s["components"][c]
        lines.append(f"  {_component_text(c, cell)}: residual {_number(cell['residual'])}, gain "
                     f"{_number(cell['gain'], '{:+.2f}')} (tolerance units, last {len(s['last_trials'])} trials)"
                     + (f" -> {cell['verdict']}" if cell["verdict"] else ""))
    lines.append(f"  unsafe trials: {s['unsafe_trials'] or 'none'}")
    gone = leaves(run)
    if gone is not None:
        g = ", ".join(f"{c} {_number(v, '{:+.2f}')}" for c, v in gone["gain"].items())
        d = [v for v in gone["takeoff_delay_ms"] if v is not None]
        lines.append(f"  left the target at trial {gone['left_at']} after reaching it at {gone['reached_at']}"
                     + (f", first unsafe trial {gone['first_unsafe']}" if gone["first_unsafe"] else "")
                     + f"; the plant's gain over the {gone['updates']} updates between: {g}"
                     + (f"; take-off {d[0]:+.0f} -> {d[-1]:+.0f} ms after the scheduled end of contact" if d else ""))
    return "\n".join(lines)
