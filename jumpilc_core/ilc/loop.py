"""Learning runs: one resumable trial loop, fed by a pluggable trial source (simulator or hardware files).

:func:`run_trials` is the loop shared by simulated learning (:func:`learn`, source
:class:`SimulatedTrials`) and the hardware path (:mod:`jumpilc_core.hardware`, whose source reads a
Motive CSV and a robot log). For each trial k: the command k from the run folder; the log k from
the folder if it is there, else from the source (saved at once); the summary row; unless the
target is reached, the update (read back from ``updates.json`` if the folder already holds its
command k+1, else computed and written). A source that has no log for trial k yet (hardware: not
executed) ends the loop. A killed run resumes from its last complete trial with identical results.
Errors are reported as actual minus target at t = N (the paper's figures): e_x, e_z (cm), e_theta (deg).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from .. import control, determinism
from ..io import files, trial_log
from ..model import srb
from .config import ILCConfig, ILCError
from .schedule import Schedule
from . import sensitivity
from .error_signal import body_errors, learning_errors
from .runfolder import command_path, load_command, load_reports, save_command, trial_path
from .start import Start, Target
from .update import next_command


METHODS = ("proposed", "ilc-mpc", "pd-ilc")
"""Learning methods of :func:`learn`: this package's three-stage ILC and the two baselines of
:mod:`jumpilc_core.ilc.pd_type` (ILC-MPC: the same QP, one whole-trajectory window; PD-type ILC)."""


def summary_row(k: int, stage: int, log: trial_log.TrialLog, body_target: np.ndarray, n: int,
                report: dict | None, t_c: float | None = None) -> dict:
    """One summary row of trial k: errors at t = N (actual - target; cm, deg), safety figures and, given the scheduled
    end of contact ``t_c`` (s), how late the measured take-off came (``takeoff_delay_ms``; None without a take-off)."""
    e = -body_errors(log, body_target, n)[n]
    ratio = trial_log.max_friction_ratio(log.foot_force, min_normal=1.0)
    lp = log.meta.get("landing_pitch")
    delay = None if t_c is None or log.takeoff_t is None else 1e3 * (log.takeoff_t - log.t[0] - t_c)
    return {"k": k, "stage": stage, "takeoff_delay_ms": delay, "e_x_cm": 100 * float(e[0]), "e_z_cm": 100 * float(e[1]),
            "e_theta_deg": float(np.rad2deg(e[2])), "landing_pitch_deg": None if lp is None else float(np.rad2deg(lp)),
            "bad_landing": log.bad_landing, "bad_landing_angle": log.bad_landing_angle, "crashed": log.crashed,
            "end_x_m": float(log.x[-1] - log.x[0]), "end_z_m": float(log.z[-1]),
            "qp_solve_s": None if report is None else report["qp_solve_s"],
            "max_abs_torque_nm": float(np.abs(log.tau_applied).max()),
            "max_abs_voltage_v": float(np.abs(log.voltage).max()), "max_friction_ratio": ratio}


def reached(row: dict, cfg: ILCConfig) -> bool:
    """Whether a trial's errors are within the tolerances."""
    return (abs(row["e_x_cm"]) <= 100 * cfg.tol_x and abs(row["e_z_cm"]) <= 100 * cfg.tol_z
            and abs(row["e_theta_deg"]) <= np.rad2deg(cfg.tol_pitch))


# ============================================================================================
# Trial sources
# ============================================================================================
class TrialSource(Protocol):
    """Where trial logs come from. ``name`` goes into the summary's "source"."""

    name: str
    # deterministic: bool -- optional, False if absent: a trial is a pure function of its command (a simulator
    # reset at each trial), so a trial whose command is the last one's is that trial again (:func:`_trial_log`)

    def trial(self, k: int, command: control.JumpCommand) -> trial_log.TrialLog | None:
        """Trial k's log for ``command``, or None if it is not available (yet)."""

    def command_csv(self, command: control.JumpCommand) -> bytes | None:
        """The command file a robot reads (1 kHz CSV), or None if the source needs none."""


# ============================================================================================
# The loop
# ============================================================================================
@dataclass(frozen=True)
class RunSetup:
    """What a learning run needs besides its folder: start, target, learner and method settings."""

    start: Start
    target: Target
    cfg: ILCConfig
    method: str = "proposed"
    pd_config: object = None  # baselines.PDILCConfig for method "pd-ilc"


def run_id(out: Path) -> str | None:
    """The run's identity: the digest of its ``config.json`` without the code version (None: no config)."""
    path = out / "config.json"
    if not path.exists():
        return None
    cfg = {k: v for k, v in files.read_json(path).items() if k != "code_version"}
    return files.bytes_digest(files.to_json(cfg).encode())


def _check_trial_file(path: Path, log: trial_log.TrialLog, k: int, rid: str | None, cmd: control.JumpCommand) -> None:
    """A stored trial must be this run's trial k of this command: its meta says so, else an error naming the file."""
    want = {"trial": k, "run_id": rid, "command_digest": cmd.digest()}
    bad = {key: (log.meta.get(key), v) for key, v in want.items() if v is not None and log.meta.get(key) != v}
    if bad:
        raise ILCError(f"{path} is not this run's trial {k}: " + ", ".join(
            f"{key} is {got!r}, expected {exp!r}" for key, (got, exp) in bad.items())
            + " (a copied or foreign trial file; move it away to rerun the trial)")


def _trial_log(out: Path, k: int, cmd: control.JumpCommand, source: TrialSource, rid: str | None,
               prev: tuple[trial_log.TrialLog, control.JumpCommand] | None = None) -> trial_log.TrialLog | None:
    """Trial k's log from the run folder (checked: :func:`_check_trial_file`), else from the source (then saved).

    None if the source has none. A new log's meta gets the trial number, the run id and the digest of
    the command it executed. ``prev``: trial k - 1's log and command; from a deterministic source (a simulator:
    ``source.deterministic``) a command equal to k - 1's (a held one) gives k - 1's log again, not simulated twice
    (its meta names the command and ``replay_of_trial``; tests/test_ilc.py checks it against a simulation).
    """
    path = trial_path(out, k)
    if path.exists():
        log = trial_log.TrialLog.load(path)
        _check_trial_file(path, log, k, rid, cmd)
        return log
    if prev is not None and getattr(source, "deterministic", False) and prev[1].digest() == cmd.digest():
        log = dataclasses.replace(prev[0], meta={**prev[0].meta, "command": cmd.name, "replay_of_trial": k - 1})
    else:
        log = source.trial(k, cmd)
    if log is not None:
        log.meta.update(trial=k, run_id=rid, command_digest=cmd.digest())
        log.save(path)
    return log


def _step_plan(k: int, logs: dict, reports: dict, body_target: np.ndarray, sched: Schedule, cfg: ILCConfig):
    """How the update after trial k steps (the paper's update but for Stage III's tuned goal gain): (step scale
    (scalar or per state component), position errors at N to ask for or None, report entries).

    Stage III scales the step by ``cfg.goal_gain``; with ``cfg.history_trials`` the asked final error comes from
    :mod:`.sensitivity`.
    """
    scale = 1.0
    if cfg.stage(k) != 3:
        return scale, None, {}
    if any(g != 1.0 for g in cfg.goal_gain):
        scale = scale * np.tile(np.asarray(cfg.goal_gain, float), 2)  # (x, z, pitch, vx, vz, pitch rate)
    pred, meas = sensitivity.history_pairs(k, logs, reports, body_target, sched, cfg) if cfg.history_trials else ((), ())
    if not len(pred):
        return scale, None, {}
    m = sensitivity.estimate_map(pred, meas, cfg.history_ridge)
    e_n = learning_errors(logs[k], body_target, sched.n, cfg.ballistic_after_touchdown)[sched.n]
    final = sensitivity.corrected_final_error(e_n, m, cfg)
    return scale, final, {"sensitivity_map": m.tolist(), "history_pairs": len(pred), "asked_final_error": final.tolist()}


def _hold(out: Path, k: int, cmds: dict, setup: RunSetup, reports: dict, source: TrialSource,
          sched: Schedule) -> dict:
    """No update after trial k, which reached the target: command k + 1 is command k (:func:`run_trials`)."""
    nxt = control.JumpCommand.from_arrays(cmds[k].to_arrays(), name=f"trial_{k + 1}", meta={"trial": k + 1})
    save_command(out, k + 1, nxt, sched, overwrite=True, csv=source.command_csv(nxt))
    report = {"stage": setup.cfg.stage(k), "held": f"trial {k} within the tolerances: command {k + 1} is command {k}",
              "qp_solve_s": None, "qp_status": None}
    reports[str(k)] = report
    files.atomic_write_json(out / "updates.json", reports)
    cmds[k + 1] = nxt
    return report


def _update(out: Path, k: int, logs: dict, cmds: dict, setup: RunSetup, reports: dict,
            source: TrialSource, sched: Schedule, body_target: np.ndarray, model: srb.SRBParams) -> dict:
    """The update after trial k, computed and written (:func:`run_trials` reads back one a previous call made).

    ``logs``, ``cmds``: trial j -> its log and command, j = 1..k; the QP steps from trial k. A computed command k + 1 is
    written, then put into ``cmds`` as :func:`load_command` would read it.
    """
    from . import pd_type

    model_params = setup.start.robot_params.nominal()  # the learner's model: the nominal robot
    if setup.method == "pd-ilc":
        tau, report = pd_type.pd_ilc_update(logs[k], cmds[k], sched.n, setup.pd_config, model_params)
        nxt = cmds[k].with_tau_j(tau, trial=k + 1)
    else:
        scale, final, extra = _step_plan(k, logs, reports, body_target, sched, setup.cfg)
        nxt, report = next_command(logs[k], cmds[k], body_target, sched, setup.cfg.stage(k), setup.cfg, model,
                                   model_params, trial_index=k, step_scale=scale, final_error=final)
        report.update(extra)
    save_command(out, k + 1, nxt, sched, overwrite=True, csv=source.command_csv(nxt))
    reports[str(k)] = report
    files.atomic_write_json(out / "updates.json", reports)
    # command k + 1 as load_command reads it back (the same arrays, name and meta), without reading the file again
    cmds[k + 1] = control.JumpCommand.from_arrays(nxt.to_arrays(), name=f"trial_{k + 1}", meta={"trial": k + 1})
    return report


def _row(k: int, log: trial_log.TrialLog, cmd: control.JumpCommand, setup: RunSetup, body_target, sched) -> dict:
    """Summary row of trial k (the PD-type ILC's has no stage and its joint-tracking criterion)."""
    from . import pd_type

    row = summary_row(k, setup.cfg.stage(k), log, body_target, sched.n, None, sched.n_c * sched.dt)
    if setup.method == "pd-ilc":
        row["stage"] = None  # no stages
        row["joint_err_rad"] = pd_type.tracking_criterion(log, cmd, sched.n)
    return row


HOLD = ("proposed", "ilc-mpc")
"""The methods whose learning holds at the target (:func:`run_trials`): the QP learners, whose goal is the target."""


def run_trials(out: str | Path, setup: RunSetup, source: TrialSource, max_trials: int = 20, *,
               stop_when_reached: bool = True, update_after_last: bool = False, on_trial=None,
               learn_at_target: bool = False) -> dict:
    """Run (or resume) the trials of run folder ``out`` (its command 1 written); write and return its summary.

    Trials 1..``max_trials``; the update after the last one is made only with ``update_after_last``
    (the hardware path: the robot may go on). ``on_trial(row)`` is called after each trial.

    A run that goes on past the target (``stop_when_reached`` False) holds its command while its trials stay within
    the tolerances: the paper's schedule, "Stage III will continue until the robot reaches the target" (its Results,
    on Table I), read as no update after a trial at the target (:data:`HOLD`'s methods; ``updates.json`` records the
    hold). A later trial outside the tolerances (on a robot: a disturbance) is learned from again; the paper does
    not say, and this is ours. ``learn_at_target`` updates after every trial instead (the protocol of the tables
    before issue 41; for studies of what the learner does at the target). Simulated or hardware,
    the process's numerical kernels are checked first (:func:`jumpilc_core.determinism.check`: a warning, with
    ``JUMPILC_FP_STRICT=1`` an error, when they are not pinned).
    """
    determinism.check()
    out = Path(out)
    (out / "trials").mkdir(parents=True, exist_ok=True)
    start, cfg = setup.start, setup.cfg
    sched = Schedule.of(start.command)
    body_target = start.target_state(setup.target, cfg.target_velocity_shift)
    model = srb.SRBParams.from_robot(start.command.q_ref[0], start.robot_params.nominal())
    reports = load_reports(out)
    rid = run_id(out)
    rows: list[dict] = []
    logs, cmds = {}, {}
    reached_at = stopped = None
    for k in range(1, max_trials + 1):
        cmd = cmds[k] = cmds[k] if k in cmds else load_command(out, k)  # the update after k - 1 leaves command k
        log = _trial_log(out, k, cmd, source, rid, (logs[k - 1], cmds[k - 1]) if k - 1 in logs else None)
        if log is None:
            break
        logs[k] = log
        row = _row(k, log, cmd, setup, body_target, sched)
        done = reached(row, cfg)
        if reached_at is None and done:
            reached_at = k
        if (not done or not stop_when_reached) and (k < max_trials or update_after_last):
            hold = done and not learn_at_target and setup.method in HOLD
            if command_path(out, k + 1).exists() and str(k) in reports:  # made by a previous call: read back
                report = reports[str(k)]
            else:
                try:
                    report = (_hold(out, k, cmds, setup, reports, source, sched) if hold else
                              _update(out, k, logs, cmds, setup, reports, source, sched, body_target, model))
                except ILCError as exc:  # the update after trial k failed: the run says so and stops here
                    stopped = {"after_trial": k, "reason": str(exc)}
                    report = {"qp_solve_s": None, "qp_status": "failed"}
            row["qp_solve_s"] = report["qp_solve_s"]
            row["qp_status"] = report.get("qp_status")
        rows.append(row)
        if on_trial is not None:
            on_trial(row)
        if (done and stop_when_reached) or stopped:
            break
    summary = _summary(setup, rows, reached_at, stopped, source.name)
    files.atomic_write_json(out / "summary.json", summary)
    return summary


def _summary(setup: RunSetup, rows: list[dict], reached_at: int | None, stopped: dict | None, source: str) -> dict:
    """The run's summary: rows, the first trial within the tolerances, why it stopped early, QP status counts."""
    cfg, start = setup.cfg, setup.start
    counts: dict[str, int] = {}
    for r in rows:
        if r.get("qp_status") is not None:
            counts[r["qp_status"]] = counts.get(r["qp_status"], 0) + 1
    return {"method": setup.method, "target": setup.target.to_dict(), "reached_at_trial": reached_at,
            "trials": rows, "tolerances": {"x_cm": 100 * cfg.tol_x, "z_cm": 100 * cfg.tol_z,
                                           "theta_deg": float(np.rad2deg(cfg.tol_pitch))},
            "stopped": stopped, "qp_status_counts": counts, "paper_literal": cfg.is_paper_literal,
            "source": source, "start": {"kind": start.kind, "path": start.source, "digest": start.digest}}


def first_command(start: Start, target: Target, cfg: ILCConfig,
                  method: str = "proposed") -> tuple[control.JumpCommand, dict | None]:
    """Command 1 of a run and the report of the update that made it (None: none made).

    The start's command (its force profile over the contact phases); the PD-type ILC's from a reference, the reference's
    joint torques without the forces (:func:`.pd_type.first_command`); or, with ``cfg.skill_prior`` and a
    skill that carries its last trial (:attr:`Start.prior_log`), the Stage III update from that trial,
    the learner's trial 0, towards ``target``. An update that fails leaves the start's command (the
    report says why).
    """
    sched = Schedule.of(start.command)
    base = start.command.with_u(start.command.u[: sched.n_c], trial=1)
    if method == "pd-ilc" and start.kind == "reference":
        from . import pd_type

        return pd_type.first_command(base, start.source, sched.n), None
    if not (cfg.skill_prior and start.prior_log is not None and method == "proposed"):
        return base, None
    params = start.robot_params.nominal()
    model = srb.SRBParams.from_robot(start.command.q_ref[0], params)
    body_target = start.target_state(target, cfg.target_velocity_shift)
    try:
        nxt, report = next_command(start.prior_log, base, body_target, sched, 3, cfg, model, params, trial_index=0)
    except ILCError as exc:
        return base, {"qp_solve_s": None, "qp_status": "failed", "reason": str(exc), "from": "skill prior"}
    return nxt, {**report, "from": "skill prior"}


