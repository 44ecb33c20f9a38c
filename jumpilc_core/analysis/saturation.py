"""Where the motors clip in a learning run: per stance phase and joint kind, the share of instants at which a
motor's command exceeded what it gave, and by how much.

Issue 15: on the ``paper`` surrogate the boxes are not reached (z at N stays 3-8 cm low) and a step from the
surrogate-learned 40 cm jump can over-answer, while the TO at that plant's actuator limits finds every [Exp]
jump feasible (``studies/plant_feasibility.py``). This module reads what the learner itself sees in a run
folder's trial logs, the commanded torque and the drivers' torque estimate, and counts the clipped instants
with :func:`clipped_motors` (command beyond the estimate by more than :data:`CLIPPED_NM`), and the mean |commanded - given| torque over the phase (no threshold).
A force change asked at a clipped instant does not reach the robot unless it is larger than the excess there,
so the SRB model's prediction of such a step is off by that part. On the surrogates the 0.5 N*m
test also flags differences of a few tenths to 2-3 N*m that are no limit: most likely the latency (the drivers
close the PD on the present joint state while the logged command was computed 2-3 ms earlier; shifting the
command by the latency does not remove them); the mean shortfall tells a limit (tens of N*m) from those.

Phases: the all-leg stance (t < N_dc) and the rear-only push (N_dc <= t < N_c); joint kinds per 2D leg,
each the mean over the left and right motor. Besides the logs, the update reports say where the learner's own
model is stuck: the QP rows its solution sat on (``active_torque_rows``, :meth:`jumpilc_core.ilc.QPProblem.
active_rows`; twelfth session): with the learner of stop 31, on the ``paper`` surrogate's box (60, 10) cm from scratch the update after trial 19
held 168 rows of the rear calves at their torque/voltage bound and predicted 0.2-0.5 cm of the 3.6 cm of height it
asked for (re-solved from that run's files), so the fixed point there is the learner's model at its limit, not only the plant. Nothing here changes a run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io import trial_log
from ..model import robot
from ..ilc import Schedule, load_command, load_reports, trial_path

KINDS = {f"{end} {kind}": tuple(robot.JOINT_NAMES.index(f"{leg}_{kind}_joint")
                                 for leg in robot.LEGS if leg[0] == end[0].upper())
         for end in ("front", "rear") for kind in ("thigh", "calf")}
"""Joint kind -> its two motors (left and right), indices into :data:`jumpilc_core.model.robot.JOINT_NAMES`."""
PHASES = (("all-leg", ("front", "rear")), ("rear-only", ("rear",)))
"""The stance phases and the legs on the ground in each."""
CLIPPED_NM = 0.5
"""N*m: a motor sample is clipped when its commanded torque exceeds the torque it gave by more than this."""


def clipped_motors(log: trial_log.TrialLog, n_c: int, threshold: float = CLIPPED_NM) -> np.ndarray:
    """(n_c, 12) in {-1, 0, +1}: the side on which each motor clipped its command at each instant of trial k.

    From the log's commanded and applied torques (a robot's drivers report the latter,
    :func:`jumpilc_core.hardware.motor_torque_estimate`): +1 where the command was above the torque the motor
    gave by more than ``threshold`` (N*m), -1 where below, 0 elsewhere and for a log without commanded torques.
    Whatever clipped it (the current limit, the battery's band at that speed, a plant weaker than the model),
    the motor gave all it had there.
    """
    cmd, got = np.asarray(log.tau_cmd[:n_c], float), np.asarray(log.tau_applied[:n_c], float)
    if not np.any(cmd):
        return np.zeros((n_c, 12), int)
    return np.where(cmd > got + threshold, 1, np.where(cmd < got - threshold, -1, 0))


def census(log: trial_log.TrialLog, sched: Schedule) -> dict[str, dict[str, float]]:
    """Per "<phase> <joint kind>": {"clipped": share of the phase's motor-instants :func:`clipped_motors` flags as
    clipped, "excess_nm": the mean |commanded - given| torque over all of the phase's motor-instants}."""
    clipped = clipped_motors(log, sched.n_c) != 0
    excess = np.abs(np.asarray(log.tau_cmd[: sched.n_c], float) - np.asarray(log.tau_applied[: sched.n_c], float))
    rows = {"all-leg": slice(0, sched.n_dc), "rear-only": slice(sched.n_dc, sched.n_c)}
    out = {}
    for phase, legs in PHASES:
        for kind, motors in KINDS.items():
            if kind.split()[0] in legs:
                c, e = clipped[rows[phase]][:, motors], excess[rows[phase]][:, motors]
                out[f"{phase} {kind}"] = {"clipped": float(c.mean()), "excess_nm": float(e.mean())}
    return out


def qp_bound_rows(report: dict) -> dict[str, int] | None:
    """Per joint kind (:data:`KINDS`), the torque/voltage rows the learner's QP solution sat on in one update report
    (``active_torque_rows``, both motors and every stance instant together); None for a report without them."""
    rows = report.get("active_torque_rows")
    if rows is None:
        return None
    return {kind: sum(rows.get(robot.JOINT_NAMES[m], 0) for m in motors) for kind, motors in KINDS.items()}


def run_census(run: str | Path) -> list[dict]:
    """One row per trial of a run folder: {"k": k, "<phase> <kind>": census cell, ..., "qp_at_bound": per kind the
    torque rows the update after trial k held at their bound (:func:`qp_bound_rows`; None without that update)}."""
    run = Path(run)
    sched = Schedule.of(load_command(run, 1))
    n = len(json.loads((run / "summary.json").read_text())["trials"])
    reports = load_reports(run)
    return [{"k": k, **census(trial_log.TrialLog.load(trial_path(run, k)), sched),
             "qp_at_bound": qp_bound_rows(reports.get(str(k), {}))} for k in range(1, n + 1)]


def push_line(rows: list[dict], kind: str = "rear calf") -> str:
    """The rear-only push of a run's first and last trial in words: "16 -> 64 N·m short on average (64 % -> 100 %
    flagged clipped)", and where the run's updates record it, the QP's own rows at their torque bound in the last
    update (the learner's model holding those motors at their limit)."""
    a, b = rows[0][f"rear-only {kind}"], rows[-1][f"rear-only {kind}"]
    line = (f"{a['excess_nm']:.0f} -> {b['excess_nm']:.0f} N·m short on average "
            f"({100 * a['clipped']:.0f} % -> {100 * b['clipped']:.0f} % flagged clipped)")
    last = next((r["qp_at_bound"] for r in reversed(rows) if r.get("qp_at_bound") is not None), None)
    return line + (f", {last[kind]} of the QP's {kind} torque rows at their bound in the last update" if last else "")


def table_census(rows: list[dict]) -> dict[str, list[dict]]:
    """:func:`run_census` of every run of Table II rows (``experiments.table2_exp``): "<task>, <start>" -> its rows."""
    starts = {"from_scratch": "from scratch", "from_skill": "from the 40 cm jump"}
    return {f"{r['task']}, {label}": run_census(r[kind]["folder"]) for r in rows for kind, label in starts.items()
            if (r.get(kind) or {}).get("folder")}
