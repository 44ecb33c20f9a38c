"""Table I (simulation): forward 60 cm under ground and payload uncertainty, each learner for 20 trials."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from .. import ilc, sim
from ..io import files
from ..sim import surrogate as surrogates
from .cache import REFERENCES
from .results import _slug
from .runner import _job_logging, _trial_line, run_tasks
from .tasks import CONDITIONS, LITERAL, METHODS, REPORT_TRIALS, TABLE1_METHODS


def table1_plant(case: str, gap: str = "none"):
    """Table I's plant of ``case`` (forward 60 cm on its ground, with its payload), with the ``gap`` level's
    robot-side sources (plant only) unless ``gap`` is "none"."""
    from ..model import world

    ground, payload = CONDITIONS[case]
    plant = sim.plant_for(ilc.Target(0.6), ground=world.Ground.named(ground), payload_kg=payload)
    if gap != "none":  # the case's ground and payload, plus the level's robot-side sources
        plant = dataclasses.replace(plant, **surrogates.level(gap).robot_changes())
    return plant


def _table1_job(args) -> tuple[str, str, dict]:
    out, case, method, max_trials, gap = args
    _job_logging()
    target = ilc.Target(0.6)
    plant = table1_plant(case, gap)
    literal = method.endswith(LITERAL)
    name = METHODS[method.removesuffix(LITERAL)]
    folder = Path(out) / f"{'' if gap == 'none' else f'gap-{gap}_'}{_slug(case)}_{name}{'_paper_literal' if literal else ''}"
    cfg = ilc.ILCConfig().paper_literal() if literal else None
    try:
        s = sim.learn(ilc.Start.from_reference(REFERENCES / "fwd60.npz"), target, folder, plant, cfg,
                      method=name, max_trials=max_trials, stop_when_reached=False,
                      on_trial=_trial_line(folder.name))
    except ilc.ILCError as exc:  # reported in the table; the run folder keeps the trials done
        return case, method, {"error": str(exc)}
    return case, method, {"reached_at": s["reached_at_trial"], "trials": s["trials"], "folder": str(folder),
                          "stopped": s["stopped"], "qp_status_counts": s["qp_status_counts"], "gap": gap}


def table1(out: str | Path, max_trials: int = 20, cases=tuple(CONDITIONS), methods=TABLE1_METHODS,
           workers: int = 2, scheduler: str | None = None, gaps: tuple[str, ...] = ("none",),
           gap_methods: tuple[str, ...] = tuple(METHODS)) -> list[dict]:
    """Table I (simulation): forward 60 cm from its TO reference, each case x method, ``max_trials`` trials.

    ``gaps``: the regimes (:data:`GAPS`): "none" runs ``methods`` on the case's plant; a surrogate
    level (e.g. "paper") runs ``gap_methods`` on the case's plant (its ground and payload) with the
    level's robot-side sources added (:meth:`Surrogate.robot_changes`: mass, leg, joint losses,
    latency, motors, battery), simulation state without MoCap. Rows carry ``gap``.

    Every run goes on to ``max_trials`` (it does not stop at the target). Rows: case, method,
    (|e_x|, |e_z|, |e_theta|) at trials 1, 5, 10, 15, 20 (cm, cm, deg; only trials that ran), the
    number of bad landings, the first trial within the tolerances, and the PD-type ILC's
    tracking criterion at trials 1 and 20. Written to ``out/table1.json``.
    """
    out = Path(out)
    jobs = [(out, c, m, max_trials, g) for g in gaps for c in cases for m in (methods if g == "none" else gap_methods)]
    results = run_tasks(_table1_job, jobs, workers, scheduler)
    rows = []
    for (_, _, _, _, gap), (case, method, r) in zip(jobs, results):
        row = {"case": case, "method": method, "plant": "MuJoCo (simulation)", "gap": gap}
        if "error" in r:
            rows.append({**row, "error": r["error"]})
            continue
        tr = r["trials"]
        row["errors"] = {k: [abs(tr[k - 1][f]) for f in ("e_x_cm", "e_z_cm", "e_theta_deg")]  # rounded once, by the report
                         for k in REPORT_TRIALS if k <= len(tr)}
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


