"""Table I (simulation): forward 60 cm under ground and payload uncertainty, each learner for 20 trials.

Rows come in three regimes (issue 41): ``start="lab"``, the paper's simulation regime (:mod:`.regimes`, ``sim``: the
lab's own forward 60 cm reference on the URDF plant), run on every copy of its population; ``start="to"``, our TO's
reference on the nominal plant (the tables' regime until issue 41), copy 0 only; and ``gap="paper"``, our TO's
reference on the plant with the ``paper`` surrogate's robot-side gap, copy 0 only.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from .. import control, ilc, sim
from ..io import files
from ..sim import surrogate as surrogates
from . import regimes
from .cache import REFERENCES
from .results import _slug
from .runner import _job_logging, _trial_line, run_tasks
from .tasks import CONDITIONS, LITERAL, METHODS, REPORT_TRIALS, TABLE1_METHODS

STARTS = {"lab": "lab_fwd60.npz", "to": "fwd60.npz"}
"""Table I's starts: the lab's forward 60 cm reference (the paper's simulation regime) and our TO's."""


def table1_plant(case: str, gap: str = "none", copy: int = 0):
    """Table I's plant of ``case`` (forward 60 cm on its ground, with its payload), with the ``gap`` level's
    robot-side sources (plant only) unless ``gap`` is "none"; ``copy`` > 0: that copy of the ``sim`` regime
    (:func:`.regimes.sim_copy`; only without a gap)."""
    from ..model import world

    ground, payload = CONDITIONS[case]
    plant = sim.plant_for(ilc.Target(0.6), ground=world.Ground.named(ground), payload_kg=payload)
    if gap != "none":  # the case's ground and payload, plus the level's robot-side sources
        if copy:
            raise ValueError("a surrogate gap's Table I rows run on copy 0 only")
        return dataclasses.replace(plant, **surrogates.level(gap).robot_changes())
    return regimes.sim_copy(plant, copy) if copy else plant


def _folder(out, case: str, method: str, gap: str, start: str, copy: int) -> Path:
    literal = method.endswith(LITERAL)
    name = METHODS[method.removesuffix(LITERAL)]
    prefix = ("" if gap == "none" else f"gap-{gap}_") + ("" if start == "to" else f"{start}_")
    return Path(out) / f"{prefix}{_slug(case)}_{name}{'_paper_literal' if literal else ''}{f'_copy{copy}' if copy else ''}"


def _table1_job(args) -> tuple[str, str, dict]:
    out, case, method, max_trials, gap, start, copy = args
    _job_logging()
    target = ilc.Target(0.6)
    plant = table1_plant(case, gap, copy)
    literal = method.endswith(LITERAL)
    name = METHODS[method.removesuffix(LITERAL)]
    folder = _folder(out, case, method, gap, start, copy)
    cfg = ilc.ILCConfig().paper_literal() if literal else None
    controller = control.ControllerConfig().paper_literal() if literal else None
    try:
        s = sim.learn(ilc.Start.from_reference(REFERENCES / STARTS[start]), target, folder, plant, cfg, controller,
                      method=name, max_trials=max_trials, stop_when_reached=False,
                      on_trial=_trial_line(folder.name))
    except ilc.ILCError as exc:  # reported in the table; the run folder keeps the trials done
        return case, method, {"error": str(exc)}
    return case, method, {"reached_at": s["reached_at_trial"], "trials": s["trials"], "folder": str(folder),
                          "stopped": s["stopped"], "qp_status_counts": s["qp_status_counts"], "gap": gap}


def table1_jobs(out, max_trials: int = 20, cases=tuple(CONDITIONS), methods=TABLE1_METHODS,
                gaps: tuple[str, ...] = ("none",), gap_methods: tuple[str, ...] = tuple(METHODS),
                starts: tuple[str, ...] = tuple(STARTS), copies: int = regimes.DEFAULT_COPIES) -> list[tuple]:
    """Table I's jobs (out, case, method, max_trials, gap, start, copy): the lab start over ``copies`` copies, our TO's
    start and every gap on copy 0."""
    if copies < 1:
        raise ValueError(f"copies must be >= 1, got {copies}")
    jobs = []
    for g in gaps:
        for st in (starts if g == "none" else ("to",)):
            for c in cases:
                for m in (methods if g == "none" else gap_methods):
                    for i in range(copies if (g == "none" and st == "lab") else 1):
                        jobs.append((out, c, m, max_trials, g, st, i))
    return jobs


def table1(out: str | Path, max_trials: int = 20, cases=tuple(CONDITIONS), methods=TABLE1_METHODS,
           workers: int = 2, scheduler: str | None = None, gaps: tuple[str, ...] = ("none",),
           gap_methods: tuple[str, ...] = tuple(METHODS), starts: tuple[str, ...] = tuple(STARTS),
           copies: int = regimes.DEFAULT_COPIES) -> list[dict]:
    """Table I (simulation): forward 60 cm, each case x method, ``max_trials`` trials, in the regimes of the module
    docstring (:func:`table1_jobs`).

    ``gaps``: "none" runs ``methods`` from each of ``starts`` (the lab start on ``copies`` copies of the ``sim``
    regime, :mod:`.regimes`); a surrogate level (e.g. "paper") runs ``gap_methods`` from our TO's reference on the
    case's plant with the level's robot-side sources added (:meth:`Surrogate.robot_changes`), simulation state without
    MoCap. Rows carry ``gap``, ``start`` and ``copy``.

    Every run goes on to ``max_trials`` (it does not stop at the target). Rows: case, method,
    (|e_x|, |e_z|, |e_theta|) at trials 1, 5, 10, 15, 20 (cm, cm, deg; only trials that ran), the
    number of bad landings, the first trial within the tolerances, and the PD-type ILC's
    tracking criterion at trials 1 and 20. Written to ``out/table1.json``.
    """
    out = Path(out)
    jobs = table1_jobs(out, max_trials, cases, methods, gaps, gap_methods, starts, copies)
    results = run_tasks(_table1_job, jobs, workers, scheduler)
    rows = []
    for (_, _, _, _, gap, start, copy), (case, method, r) in zip(jobs, results):
        row = {"case": case, "method": method, "plant": "MuJoCo (simulation)", "gap": gap, "start": start,
               "reference": STARTS[start], "copy": copy, "max_trials": max_trials}
        if "error" in r:
            rows.append({**row, "error": r["error"]})
            continue
        tr = r["trials"]
        row["errors"] = {k: [abs(tr[k - 1][f]) for f in ("e_x_cm", "e_z_cm", "e_theta_deg")]  # rounded once, by the report
                         for k in REPORT_TRIALS if k <= len(tr)}
        row["trials_run"] = len(tr)
        row["bad_landings"] = int(sum(x["bad_landing"] for x in tr))
        row["bad_landing_trials"] = [x["k"] for x in tr if x["bad_landing"]]
        row["bad_landing_angle_trials"] = [x["k"] for x in tr if x.get("bad_landing_angle")]
        row["crash_trials"] = [x["k"] for x in tr if x.get("crashed")]
        row["reached_at"] = r["reached_at"]
        row["all_errors"] = [[x["e_x_cm"], x["e_z_cm"], x["e_theta_deg"]] for x in tr]
        row["qp_solve_s"] = [x.get("qp_solve_s") for x in tr]
        row["qp_status"] = [x.get("qp_status") for x in tr]
        row["qp_status_counts"] = r["qp_status_counts"]
        row["stopped"] = r["stopped"]
        row["folder"] = r["folder"]
        if tr[0].get("joint_err_rad") is not None:
            row["joint_err_rad"] = {"trial_1": tr[0]["joint_err_rad"], f"trial_{len(tr)}": tr[-1]["joint_err_rad"]}
        rows.append(row)
    files.atomic_write_json(out / "table1.json", rows, overwrite=True)
    return rows


def in_regime(row: dict, gap: str = "none", start: str = "lab") -> bool:
    """Whether a Table I row ran in regime ``gap`` from ``start`` (rows made before issue 41 carry no start: they ran
    from our TO's reference)."""
    return row.get("gap", "none") == gap and row.get("start", "to") == start


def story_rows(rows: list[dict], gap: str = "none", start: str = "lab") -> list[dict]:
    """The rows a figure tells as a story: copy 0 of ``start`` in regime ``gap`` (runs that did not fail)."""
    return [r for r in rows if in_regime(r, gap, start) and r.get("copy", 0) == 0 and "errors" in r]


def copies_of(rows: list[dict], case: str, method: str, gap: str = "none", start: str = "lab") -> list[dict]:
    """Every copy's row of one Table I row (case, method) in one regime."""
    return [r for r in rows if (r["case"], r["method"]) == (case, method) and in_regime(r, gap, start)]


def population_of(rows: list[dict], case: str, method: str, gap: str = "none", start: str = "lab") -> dict | None:
    """:func:`.regimes.population` of one Table I row's copies (None without copies)."""
    sel = copies_of(rows, case, method, gap, start)
    return regimes.population(sel, sel[0].get("max_trials", 20)) if sel else None
