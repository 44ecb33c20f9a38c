"""Where the motors clip in a learning run: per stance phase and joint kind, the share of instants at which a
motor's command exceeded what it gave, and by how much.

Issue 15: on the ``paper`` surrogate the boxes are not reached (z at N stays 3-8 cm low) and a step from the
surrogate-learned 40 cm jump can over-answer, while the TO at that plant's actuator limits finds every [Exp]
jump feasible (``bench/plant_feasibility.py``). This module reads what the learner itself sees in a run
folder's trial logs, the commanded torque and the drivers' torque estimate, and counts the clipped instants
with the learner's own test (:func:`jumpilc_core.ilc.constraints.clipped_motors`: command beyond the
estimate by more than its threshold), and the mean |commanded - given| torque over the phase (no threshold).
A force change asked at a clipped instant does not reach the robot unless it is larger than the excess there,
so the SRB model's prediction of such a step is off by that part. On the surrogates the learner's 0.5 N*m
test also flags differences of a few tenths to 2-3 N*m that are no limit: most likely the latency (the drivers
close the PD on the present joint state while the logged command was computed 2-3 ms earlier; shifting the
command by the latency does not remove them); the mean shortfall tells a limit (tens of N*m) from those.

Phases: the all-leg stance (t < N_dc) and the rear-only push (N_dc <= t < N_c); joint kinds per 2D leg,
each the mean over the left and right motor. Only trial logs are read; nothing here changes a run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import robot, trial
from .ilc import Schedule, constraints
from .ilc.runfolder import load_command, trial_path

KINDS = {f"{end} {kind}": tuple(robot.JOINT_NAMES.index(f"{leg}_{kind}_joint")
                                 for leg in robot.LEGS if leg[0] == end[0].upper())
         for end in ("front", "rear") for kind in ("thigh", "calf")}
"""Joint kind -> its two motors (left and right), indices into :data:`jumpilc_core.robot.JOINT_NAMES`."""
PHASES = (("all-leg", ("front", "rear")), ("rear-only", ("rear",)))
"""The stance phases and the legs on the ground in each."""


def census(log: trial.TrialLog, sched: Schedule) -> dict[str, dict[str, float]]:
    """Per "<phase> <joint kind>": {"clipped": share of the phase's motor-instants the learner's test flags as
    clipped, "excess_nm": the mean |commanded - given| torque over all of the phase's motor-instants}."""
    clipped = constraints.clipped_motors(log, sched.n_c) != 0
    excess = np.abs(np.asarray(log.tau_cmd[: sched.n_c], float) - np.asarray(log.tau_applied[: sched.n_c], float))
    rows = {"all-leg": slice(0, sched.n_dc), "rear-only": slice(sched.n_dc, sched.n_c)}
    out = {}
    for phase, legs in PHASES:
        for kind, motors in KINDS.items():
            if kind.split()[0] in legs:
                c, e = clipped[rows[phase]][:, motors], excess[rows[phase]][:, motors]
                out[f"{phase} {kind}"] = {"clipped": float(c.mean()), "excess_nm": float(e.mean())}
    return out


def run_census(run: str | Path) -> list[dict]:
    """One row per trial of a run folder: {"k": k, "<phase> <kind>": census cell, ...}."""
    run = Path(run)
    sched = Schedule.of(load_command(run, 1))
    n = len(json.loads((run / "summary.json").read_text())["trials"])
    return [{"k": k, **census(trial.TrialLog.load(trial_path(run, k)), sched)} for k in range(1, n + 1)]


def push_line(rows: list[dict], kind: str = "rear calf") -> str:
    """The rear-only push of a run's first and last trial in words: "16 -> 64 N·m short on average (64 % -> 100 %
    flagged clipped)"."""
    a, b = rows[0][f"rear-only {kind}"], rows[-1][f"rear-only {kind}"]
    return (f"{a['excess_nm']:.0f} -> {b['excess_nm']:.0f} N·m short on average "
            f"({100 * a['clipped']:.0f} % -> {100 * b['clipped']:.0f} % flagged clipped)")


def table_census(rows: list[dict]) -> dict[str, list[dict]]:
    """:func:`run_census` of every run of Table II rows (``experiments.table2_exp``): "<task>, <start>" -> its rows."""
    starts = {"from_scratch": "from scratch", "from_skill": "from the 40 cm jump"}
    return {f"{r['task']}, {label}": run_census(r[kind]["folder"]) for r in rows for kind, label in starts.items()
            if (r.get(kind) or {}).get("folder")}
