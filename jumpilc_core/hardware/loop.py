"""The file-driven hardware learning loop: command files out, motion capture and robot logs in.

A hardware run folder (``HWRUN``)::

    config.json                 target, start (reference or skill), ILC and controller settings
    start.npz                   the run's own copy of its reference or skill (content digest in config.json)
    commands/trial_NNN.npz      what trial NNN executes (joint reference, force profile at 1 ms)
    commands/trial_NNN.csv      the same at 1 kHz for the robot: time_s, u_<leg>_<axis>_n, q_ref_<joint>_rad,
                                qd_ref_<joint>_radps (legs front/rear, axes x/z; joints in robot.JOINT_NAMES)
                                (the robot's controller adds its landing: the posture and, with the config's
                                land_pitch_gain, the foot placement by the trunk pitch, jumpilc_core.control)
    forces/u_NNN.npy            the force profile of trial NNN (n_c, 4), N
    trials/trial_NNN.npz        trial NNN's log, built from its Motive CSV and robot log (source "hardware")
    reports/trial_NNN.png       a plot of trial NNN (written by the command line, ``jumpilc hw next-trial``)
    takes.json                  per trial, the content digest and paths of the files it was ingested from and
                                how the take was read (its axes: a later trial read alike is not refused
                                for a stance that goes against the plan, checks.check_direction)
    summary.json                a row per ingested trial (the learner's summary rows), reached_at_trial

``init`` writes trial 1's command; ``next_trial`` ingests the oldest executed-but-not-ingested
trial, solves the ILC update from its log only and writes the next command. Nothing is overwritten;
a killed call is repeated safely (pending updates are completed first), and the same take given
twice is ingested once (its digest is recorded). The surrogate robot
(:mod:`jumpilc_core.hardware.surrogate_robot`) plays the robot in simulation: it executes a pending command on a
simulated plant and writes the two files a real robot and Motive would produce (labelled simulation).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import control, ilc
from ..ilc import transfer
from ..io import files, mocap, numeric_csv, trial_log
from ..io.mocap import plausibility
from . import checks
from ..model import robot


LEG_AXES = ("front_x", "front_z", "rear_x", "rear_z")


def command_csv(cmd: control.JumpCommand, swing_lead: float = 0.0) -> bytes:
    """The 1 kHz command table of a trial (see the module docstring), as CSV bytes: the joint reference as the
    controller plays it with ``swing_lead`` (:func:`jumpilc_core.control.reference_at`; until a touch-down)."""
    n = int(round(cmd.t_ref[-1] / cmd.u_dt)) + 1
    t = np.arange(n) * cmd.u_dt
    u = np.zeros((n, 4))
    m = min(n, len(cmd.u))
    u[:m] = cmd.u[:m]
    qs, qds = control.reference_at(t, cmd, swing_lead)
    header = (["time_s"] + [f"u_{a}_n" for a in LEG_AXES] + [f"q_ref_{j}_rad" for j in robot.JOINT_NAMES]
              + [f"qd_ref_{j}_radps" for j in robot.JOINT_NAMES])
    table = np.concatenate([t[:, None], u, checks.joint_rows(qs), checks.joint_rows(qds)], axis=1)
    return (",".join(header) + "\n").encode() + numeric_csv.format_numeric_rows(table, "%.9g")


def _write_command(run: Path, k: int, cmd: control.JumpCommand, sched: ilc.Schedule, overwrite: bool = False) -> None:
    """Trial k's command set: force profile, 1 kHz csv, and the npz last (it marks the command as complete)."""
    ilc.save_command(run, k, cmd, sched, overwrite=overwrite, csv=command_csv(cmd, _controller(run).swing_lead))


def _controller(run: Path) -> control.ControllerConfig:
    """The controller settings a hardware run records in its config.json."""
    return control.ControllerConfig.from_dict(files.read_json(Path(run) / "config.json")["controller"])


def init(run: str | Path, start: ilc.Start, target: ilc.Target, cfg: ilc.ILCConfig | None = None,
         controller_config: control.ControllerConfig | None = None) -> Path:
    """Create a hardware run folder and write trial 1's command; refuse an existing run."""
    run = Path(run)
    if (run / "config.json").exists():
        raise FileExistsError(f"{run} already holds a hardware run")
    cfg = cfg or (ilc.ILCConfig() if start.kind == "reference" else ilc.ILCConfig(stages="goal"))
    run.mkdir(parents=True, exist_ok=True)
    start, cfg, transferred = transfer.start_for(start, target, run, cfg)
    config = {"method": "proposed", "target": target.to_dict(), "start": start.copy_into(run),
              "ilc": cfg.to_dict(), "controller": (controller_config or control.ControllerConfig()).to_dict(),
              "plant": "hardware", "code_version": files.code_version()}
    if transferred is not None:
        config["transfer"] = transferred
    files.atomic_write_json(run / "config.json", config, overwrite=False)
    sched = ilc.Schedule.of(start.command)
    cmd1, report0 = ilc.first_command(start, target, cfg)
    if report0 is not None:  # the update before trial 1 (from the skill's own last trial)
        files.atomic_write_json(run / "updates.json", {"0": report0}, overwrite=True)
    _write_command(run, 1, cmd1, sched)
    return run


def _load(run: Path):
    cfg_d = files.read_json(run / "config.json")
    start = ilc.Start.from_run(run)
    return cfg_d, start, ilc.ILCConfig.from_dict(cfg_d["ilc"]), ilc.Target(**cfg_d["target"])


def pending_trial(run: str | Path) -> int | None:
    """The trial whose command exists but whose log has not been ingested (None if none)."""
    run = Path(run)
    k = 1
    while ilc.command_path(run, k).exists():
        if not ilc.trial_path(run, k).exists():
            return k
        k += 1
    return None


@dataclass
class MotiveFiles:
    """The trial source of the hardware path: trial ``k``'s log from its take and robot log.

    Only the pending trial ``k`` has files (None: no trial has; the loop then only completes pending
    updates). ``take`` and ``robot_log``: the files as read (:func:`read_inputs`; else read from the paths).
    Before the log is built, the files are checked against what the robot can do
    (:mod:`jumpilc_core.io.mocap.plausibility`) and against the command (:mod:`.checks`); the clock offset is
    settled with the run's clock tolerance (:func:`clock_tolerance`). The log must last up to the evaluation
    instant. Commands get their 1 kHz CSV.
    """

    k: int | None = None
    mocap_csv: Path | None = None
    robot_log_csv: Path | None = None
    rigid_body: str = "Robot"
    read_kw: dict = field(default_factory=dict)
    run: str = ""
    name: str = "hardware"
    offset_s: float | str | None = None  # MoCap minus robot clock: None or "auto" (found) or s (mocap.clock)
    params: robot.RobotParams | None = None  # the run's robot (nominal model; None: the A1)
    take: mocap.MocapTake | None = None
    robot_log: mocap.RobotLog | None = None
    log_kw: dict = field(default_factory=dict)  # the robot log reader's options (a bag's topics)
    clock_tolerance_s: float | None = None
    body_ref: np.ndarray | None = None  # the run's body reference at 1 ms, (N+1, 6) (checks.check_pose)
    axes_known: bool = False  # an earlier trial of the run, read alike, passed the direction check (checks)

    def trial(self, k: int, command: control.JumpCommand) -> trial_log.TrialLog | None:
        """Trial k's log from the files (None for any other trial)."""
        if k != self.k:
            return None
        take, rlog = self.take, self.robot_log
        if take is None:
            take, rlog = read_inputs(self.mocap_csv, self.robot_log_csv, self.rigid_body, self.read_kw, self.log_kw,
                                     self.params)
        cc = _controller(Path(self.run))
        figures = {"take": plausibility.check_take(take, self.params), **checks.check_files(take, rlog, command)}
        if self.body_ref is not None:
            figures["start"] = checks.check_start(take, self.body_ref)
        if rlog is not None:
            figures["robot_log"] = plausibility.check_robot_log(rlog, self.params,
                                                                checks.max_commanded_torque(cc, self.params))
            figures["joints"] = checks.check_joints(rlog, command, cc)
        clk = None
        if rlog is not None:
            clk = mocap.clock.clock_offset(take, rlog, self.offset_s, self.params, self.clock_tolerance_s)
        log = mocap.build_trial_log(take, rlog, meta={"run": self.run, "trial": k}, params=self.params, clock=clk)
        n = ilc.Schedule.of(command).n
        if len(log) < n + 1:
            raise ValueError(f"{self.mocap_csv}: the trial lasts {len(log) / 1000:.3f} s; the learner needs "
                             f"{(n + 1) / 1000:.3f} s (up to the evaluation instant)")
        if self.body_ref is not None:
            figures["direction"] = checks.check_direction(log, command, self.body_ref,
                                                          take.meta.get("file", "the take"), refuse=not self.axes_known)
        if rlog is not None:
            figures["torques"] = checks.check_torques(log, command, cc, rlog.tau_cmd is not None,
                                                      rlog.meta.get("file", str(self.robot_log_csv)), self.params)
        log.meta["plausibility"] = figures
        return log

    def command_csv(self, command: control.JumpCommand) -> bytes:
        """The robot's 1 kHz command table (with the run's controller settings)."""
        return command_csv(command, _controller(Path(self.run)).swing_lead)


def read_inputs(mocap_path: Path, robot_log_path: Path | None, rigid_body: str, read_kw: dict, log_kw: dict,
                params: robot.RobotParams | None = None) -> tuple[mocap.MocapTake, mocap.RobotLog | None]:
    """A trial's take (Motive CSV or C3D) and robot log (CSV or ROS 2 bag), read by their format (:mod:`mocap.formats`)."""
    take = mocap.read_take_file(mocap_path, rigid_body, **read_kw)
    rlog = None if robot_log_path is None else mocap.read_robot_log_file(robot_log_path, **log_kw)
    return take, rlog


def clock_tolerance(start: ilc.Start, target: ilc.Target, cfg: ilc.ILCConfig) -> float:
    """s: the run's clock tolerance, a quarter of its x tolerance at the body reference's speed at N (mocap.clock)."""
    body = start.target_state(target, cfg.target_velocity_shift)
    return mocap.clock.clock_tolerance(float(body[-1, 3]), cfg.tol_x)


def _advance(run: Path, source: MotiveFiles) -> dict:
    """The shared trial loop over the run's ingested trials (plus the source's); the next command after the last."""
    cfg_d, start, cfg, target = _load(run)
    source = dataclasses.replace(source, params=start.robot_params.nominal(),
                                 clock_tolerance_s=clock_tolerance(start, target, cfg),
                                 body_ref=start.target_state(target, cfg.target_velocity_shift))
    setup = ilc.RunSetup(start, target, cfg, cfg_d["method"])
    return ilc.run_trials(run, setup, source, max_trials=10 ** 6, update_after_last=True)


def take_digest(mocap_csv: str | Path, robot_log_csv: str | Path | None) -> str:
    """Content hash (sha256, 16 hex) of a trial's files: the take and the robot log (if any; a bag folder: its files)."""
    h = hashlib.sha256(_content(mocap_csv))
    h.update(b"\0" + (_content(robot_log_csv) if robot_log_csv is not None else b""))
    return h.hexdigest()[:16]


def _content(path: str | Path) -> bytes:
    """A file's bytes; a folder's :func:`file_digest` (a bag folder)."""
    path = Path(path)
    return file_digest(path).encode() if path.is_dir() else path.read_bytes()


def file_digest(path: str | Path) -> str:
    """sha256 (16 hex) of a file's bytes, or of a folder's files (names and bytes, sorted: a ROS 2 bag)."""
    path = Path(path)
    if not path.is_dir():
        return files.content_digest(path)
    h = hashlib.sha256()
    for p in sorted(q for q in path.rglob("*") if q.is_file()):
        h.update(str(p.relative_to(path)).encode() + b"\0" + bytes.fromhex(files.content_digest(p)))
    return h.hexdigest()[:16]


def read_options(rigid_body: str, read_kw: dict) -> str:
    """How a take was read (its rigid body and the reader's options: axes, marker offset, origin), as one string:
    two takes read alike have the same axes."""
    return json.dumps({"rigid_body": rigid_body, **read_kw}, sort_keys=True, default=str)


def _takes(run: Path) -> dict:
    """``takes.json``: trial k -> the digests (the pair's and each file's) and paths of the files it was ingested from."""
    path = run / "takes.json"
    return files.read_json(path) if path.exists() else {}


def _used_take(run: Path, digest: str, k: int) -> int | None:
    """The ingested trial that was built from the take with ``digest`` (None: none; k itself is pending)."""
    for j, rec in _takes(run).items():
        if rec["digest"] == digest and int(j) != k and ilc.trial_path(run, int(j)).exists():
            return int(j)
    return None


def _used_file(run: Path, kind: str, digest: str | None, capture: str | None, k: int) -> tuple[int, str, str] | None:
    """(trial, recorded path, how) of an ingested trial other than ``k`` that used this take or log (``kind`` "mocap"
    or "robot_log"): the same bytes (how: "digest ..."), or the same capture (a re-export of one Motive take, one
    bag recording; how: "the same capture")."""
    for j, rec in _takes(run).items():
        if int(j) == k or not ilc.trial_path(run, int(j)).exists():
            continue
        if digest is not None and rec.get(f"{kind}_digest") == digest:
            return int(j), rec.get(kind), f"digest {digest}"
        if capture is not None and rec.get(f"{kind}_capture") == capture:
            return int(j), rec.get(kind), "the same capture"
    return None


def _snapshot(run: Path) -> tuple[set, set, dict]:
    """The run folder's files and folders, and the bytes of the ones a step rewrites (its JSON files)."""
    names = {p for p in run.rglob("*") if p.is_file()}
    dirs = {p for p in run.rglob("*") if p.is_dir()}
    return names, dirs, {p: p.read_bytes() for p in names if p.parent == run and p.suffix == ".json"}


def _restore(run: Path, snap: tuple[set, set, dict]) -> None:
    """Put the run folder back as :func:`_snapshot` saw it: new files and folders removed, JSON files restored."""
    names, dirs, saved = snap
    for p in {p for p in run.rglob("*") if p.is_file()} - names:
        p.unlink()
    for p in sorted({p for p in run.rglob("*") if p.is_dir()} - dirs, key=lambda p: len(p.parts), reverse=True):
        if not any(p.iterdir()):
            p.rmdir()
    for p, data in saved.items():
        if not p.exists() or p.read_bytes() != data:
            files.atomic_write_bytes(p, data, overwrite=True)


def next_trial(run: str | Path, mocap_csv: str | Path, robot_log_csv: str | Path | None, rigid_body: str,
               offset_s: float | str | None = None, *, keep_failed: bool = False, log_kw: dict | None = None,
               **read_kw) -> dict:
    """Ingest the pending trial's files, update the force profile, write the next command; return its row.

    The take is a Motive CSV or a C3D file, the robot log a robot-log CSV or a ROS 2 bag (``log_kw``: its
    topics; :mod:`jumpilc_core.io.mocap.formats`). Idempotent: the pair's content digest
    (:func:`take_digest`) and each file's own (:func:`file_digest`, with the capture it records where the
    format has one) are recorded in ``takes.json`` before the trial is ingested. The same pair as the last
    ingested trial's is a no-op (the row comes back with ``"already_ingested": True``; a rerun after
    success or after a kill); a take or a robot log of any other ingested trial, alone or in a new pair,
    is an error. The files are checked against what the robot can do and against the pending command
    (:class:`MotiveFiles`): a log of another trial's or another run's command is refused. Pending updates
    of earlier trials (a call killed after ingesting) are completed first; an ingested trial is never
    ingested or overwritten again. ``offset_s`` (MoCap minus robot clock: None or "auto", found from the
    data, or s; :mod:`jumpilc_core.io.mocap.clock`) and ``read_kw`` (:func:`jumpilc_core.io.mocap.read_take`'s
    options: axes, ``marker_to_com``, ``origin``, ``max_gap_s``) say how the files are read.

    The run folder is locked for the call (:func:`jumpilc_core.io.files.folder_lock`: a second command on
    it meanwhile is refused, naming it); temporary files a killed call left are removed first. A call
    that fails (unreadable or implausible files, a clock disagreement, an update the learner cannot make)
    leaves the run exactly as it was before it, so the same command can be rerun once the cause is fixed.
    ``keep_failed`` (the simulated :func:`surrogate_loop`, as :func:`jumpilc_core.sim.learn` does): a failed
    update keeps the ingested trial and ends the run (``summary["stopped"]``).
    """
    run = Path(run)
    if not (run / "config.json").is_file():
        raise FileNotFoundError(f"{run}: not a hardware run folder (no config.json; make one with jumpilc hw init)")
    with files.folder_lock(run):
        files.remove_stale_temps(run)
        snap = _snapshot(run)
        try:
            return _next_trial(run, Path(mocap_csv), None if robot_log_csv is None else Path(robot_log_csv),
                               rigid_body, offset_s, read_kw, dict(log_kw or {}))
        except Exception as exc:
            if not (keep_failed and isinstance(exc, UpdateFailed)):
                _restore(run, snap)  # then the error as raised (it names the file and the value)
            raise


class UpdateFailed(ilc.ILCError):
    """The trial was ingested but the learner could not make the update after it."""


def _complete(run: Path) -> dict:
    """Complete what a killed call left (pending updates); the run's summary."""
    return _advance(run, MotiveFiles(run=str(run)))


def _next_trial(run: Path, mocap_csv: Path, robot_log_csv: Path | None, rigid_body: str, offset_s, read_kw,
                log_kw) -> dict:
    """:func:`next_trial` without the lock and the restore on failure."""
    summary = _complete(run)  # completes any pending update
    digest = take_digest(mocap_csv, robot_log_csv)
    k = pending_trial(run)
    used = _used_take(run, digest, k)
    last = summary["trials"][-1]["k"] if summary["trials"] else None
    if used is not None and used == last:
        return {**summary["trials"][-1], "already_ingested": True}
    if used is not None:
        raise ValueError(f"{mocap_csv}: this take (digest {digest}) was ingested as trial {used}; the run has "
                         f"{last} trials and a take is used for one trial only")
    if summary["reached_at_trial"] is not None:
        raise RuntimeError(f"{run}: the target was reached at trial {summary['reached_at_trial']}")
    if k is None:
        raise RuntimeError(f"{run}: no pending command")
    params = ilc.Start.from_run(run).robot_params.nominal()
    take, rlog = read_inputs(mocap_csv, robot_log_csv, rigid_body, read_kw, log_kw, params)
    record = {"digest": digest, "mocap": str(mocap_csv), "mocap_digest": file_digest(mocap_csv),
              "mocap_capture": take.meta.get("capture_id"),
              "robot_log": None if robot_log_csv is None else str(robot_log_csv),
              "robot_log_digest": None if robot_log_csv is None else file_digest(robot_log_csv),
              "robot_log_capture": None if rlog is None else rlog.meta.get("capture_id"),
              "read": read_options(rigid_body, read_kw)}
    for kind, path, what in (("mocap", mocap_csv, "take"), ("robot_log", robot_log_csv, "robot log")):
        if path is None:
            continue
        hit = _used_file(run, kind, record[f"{kind}_digest"], record[f"{kind}_capture"], k)
        if hit is not None:
            raise ValueError(f"{path}: this {what} ({hit[2]}) was ingested with trial {hit[0]} (as {hit[1]}); a take "
                             f"and a robot log are each used for one trial only: give trial {k}'s own {what}")
    takes = _takes(run)
    axes_known = any(rec.get("read") == record["read"] and int(j) != k and ilc.trial_path(run, int(j)).exists()
                     for j, rec in takes.items())
    takes[str(k)] = record
    files.atomic_write_json(run / "takes.json", takes, overwrite=True)  # before the log: a kill cannot lose it
    summary = _advance(run, MotiveFiles(k, mocap_csv, robot_log_csv, rigid_body, dict(read_kw), str(run),
                                        offset_s=offset_s, take=take, robot_log=rlog, log_kw=log_kw,
                                        axes_known=axes_known))
    row = summary["trials"][-1]
    if summary["stopped"]:
        raise UpdateFailed(f"{run}: trial {k}'s update failed: {summary['stopped']['reason']}")
    return row
