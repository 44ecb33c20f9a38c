"""A hardware trial's :class:`~jumpilc_core.io.trial_log.TrialLog` from a MoCap take and (optionally) the robot's log."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import files, trial_log
from ...model import robot
from .clock import ClockOffset, clock_offset
from .flight import FlightEvents, detect_flight
from .motive import MocapTake
from .robot_log import RobotLog
from .rotations import pitch_from_quat
from .timeline import _interp_index, filtered_velocities, resample


MAX_LEAD_S = 0.02
"""s: how long after the robot log's start (the command's) the take may begin; its first pose is held that long
(the robot stands still at the start). A take that starts later misses the start of the jump: refused."""


def align(take: MocapTake, robot_log: RobotLog, offset_s: float = 0.0,
          rate_hz: float | None = None) -> tuple[MocapTake, RobotLog]:
    """The take and the log on one time line: the robot log's, from its start (the command's), at ``rate_hz``.

    MoCap time = robot time + ``offset_s`` (s). The line runs from the log's first sample (the trial's time
    zero) to the end of the overlap, every 1 / ``rate_hz`` s (default: the take's rate); the take is
    interpolated there (positions linear, orientations slerp), as are the log's joints, torques and foot
    forces (``phase`` held from the previous sample). The take must begin at most :data:`MAX_LEAD_S` after
    the log.
    """
    from .timeline import resample_at

    rate = float(rate_hz or take.rate_hz)
    tr = robot_log.t + offset_s
    start, end = float(tr[0]), min(float(take.t[-1]), float(tr[-1]))
    n = int(np.floor((end - start) * rate + 1e-6)) + 1 if end >= start else 0
    if n < 2 or take.t[0] > end:
        raise ValueError(f"{robot_log.meta.get('file', 'robot log')}: no overlap with the MoCap take "
                         f"{take.meta.get('file', '')} (MoCap {take.t[0]:.3f}..{take.t[-1]:.3f} s, robot log "
                         f"{tr[0]:.3f}..{tr[-1]:.3f} s after offset_s = {offset_s:g} s)")
    if take.t[0] > start + MAX_LEAD_S + 1e-9:
        raise ValueError(f"{take.meta.get('file', 'the take')}: the take starts {1000 * (take.t[0] - start):.1f} ms "
                         f"after the robot log {robot_log.meta.get('file', '')} (its first sample is the command's "
                         f"start, at MoCap time {start:.4f} s with offset_s = {offset_s:g} s): the MoCap must be "
                         f"recording before the robot starts (at most {1000 * MAX_LEAD_S:.0f} ms later)")
    tk = resample_at(take, start + np.arange(n) / rate, rate)
    tk = replace(tk, meta=dict(tk.meta, robot_offset_s=float(offset_s)))
    k, s = _interp_index(tr, tk.t)

    def lerp(a):
        if a is None:
            return None
        if len(tr) < 2:
            return np.repeat(a[:1], len(k), axis=0)
        return a[k] + s[:, None] * (a[k + 1] - a[k])

    if robot_log.phase is None:
        phase = None
    else:
        phase = robot_log.phase[np.clip(np.searchsorted(tr, tk.t + 1e-12, side="right") - 1, 0, len(tr) - 1)]
    rl = RobotLog(t=tk.t.copy(), q=lerp(robot_log.q), qd=lerp(robot_log.qd), tau=lerp(robot_log.tau),
                  tau_cmd=lerp(robot_log.tau_cmd), foot_force_z=lerp(robot_log.foot_force_z), phase=phase,
                  meta=dict(robot_log.meta, offset_s=float(offset_s), aligned_to=take.meta.get("file")))
    return tk, rl


def build_trial_log(take: MocapTake, robot_log: RobotLog | None = None, *, meta: dict | None = None,
                    offset_s: float | str | None = None, rate_hz: float = 1000.0,
                    params: robot.RobotParams | None = None, clock_tolerance_s: float | None = None,
                    clock: "ClockOffset | None" = None) -> trial_log.TrialLog:
    """The :class:`~jumpilc_core.io.trial_log.TrialLog` (SI units, ``rate_hz`` Hz) of a hardware trial, source "hardware".

    ``take.pos`` is the trunk CoM (see ``marker_to_com``); the log's base frame origin is derived
    from it with the URDF trunk CoM offset so that the log's x, z are the measured CoM. Time starts
    at 0 at the first sample (MoCap time of that sample: ``meta["t0_s"]``). Without a robot log,
    joints and torques are zeros (``meta["joints_available"] = False``); without foot forces,
    take-off/touch-down come from :func:`detect_flight` (``meta["events_from"]``). ``offset_s``: MoCap
    time minus robot time; None or "auto" (found from the data, the default) or seconds
    (:func:`jumpilc_core.io.mocap.clock.clock_offset` with ``clock_tolerance_s``; the result in
    ``meta["clock"]``); ``clock``: an offset already settled (then ``offset_s`` is not used). With a robot log
    the trial's time line is the log's, from its first sample (the command's start; :func:`align`).
    ``params``: the robot's nominal model (trunk CoM offset, leg kinematics, motor model; default the A1).
    """
    user = dict(meta or {})
    if user.get("source", "hardware") != "hardware":
        raise ValueError(f"a MoCap trial is a hardware trial; meta['source'] = {user['source']!r} is not allowed")
    flight = detect_flight(take)
    rl, clk = None, None
    if robot_log is not None:
        clk = clock if clock is not None else clock_offset(take, robot_log, offset_s, params, clock_tolerance_s)
        offset_s = clk.offset_s
        tk, rl = align(take, robot_log, offset_s, rate_hz)
    else:
        tk = take if abs(take.rate_hz - rate_hz) < 1e-9 else resample(take, rate_hz)
    n = len(tk.t)
    linvel, angvel = filtered_velocities(take, tk.t)  # on the take's own samples (module timeline)
    R = trial_log.quat_to_matrix(tk.quat)
    c = np.array(robot.load_description(params).links["trunk"].com)
    rc = R @ c
    base_pos = tk.pos - rc
    base_linvel = linvel - np.cross(angvel, rc)
    foot_force = np.zeros((n, 4, 3))
    has_ff = rl is not None and rl.foot_force_z is not None
    if has_ff:
        foot_force[:, :, 2] = rl.foot_force_z
    zeros = np.zeros((n, 12))
    t0 = float(tk.t[0])
    info = _trial_meta(tk, rl, offset_s, has_ff, t0, user)
    info["clock"] = None if clk is None else clk.to_dict()
    log = trial_log.TrialLog.from_rows(
        tk.t - t0, base_pos, tk.quat, base_linvel, angvel,
        zeros if rl is None else rl.q, zeros if rl is None else rl.qd, foot_force,
        tau_cmd=None if rl is None else rl.tau_cmd, tau_applied=None if rl is None else rl.tau,
        phase=None if rl is None else rl.phase, params=params, meta=info)
    if not has_ff:
        _set_events(log, flight, t0)
    return log


def _trial_meta(tk: MocapTake, rl: RobotLog | None, offset_s: float, has_ff: bool, t0: float, user: dict) -> dict:
    """The trial log's ``meta`` before events: provenance of the take and robot log, then the caller's ``user`` keys."""
    info = {
        "source": "hardware", "mocap": {k: v for k, v in tk.meta.items() if k != "motive"},
        "motive_metadata": tk.meta.get("motive", {}), "robot_log": None if rl is None else rl.meta.get("file"),
        "robot_offset_s": float(offset_s) if rl is not None else None,
        "joints_available": rl is not None, "foot_forces_available": has_ff,
        "events_from": "foot_force" if has_ff else "mocap_vertical_acceleration",
        "t0_s": t0, "rate_hz": float(tk.rate_hz), "dropped_samples": int(tk.dropped.sum()),
        "code_version": files.code_version(), **user,
    }
    info["source"] = "hardware"
    if rl is None:
        info["joints_note"] = "no robot log: q, qd and torques are zeros"
    return info


def _set_events(log: trial_log.TrialLog, flight: FlightEvents, t0: float) -> None:
    """Replace the foot-force events of ``log.meta`` by MoCap flight events (times shifted by ``t0``)."""
    end = float(log.t[-1]) if len(log) else 0.0

    def shift(v):
        return None if v is None or not (0.0 <= v - t0 <= end + 1e-9) else float(v - t0)

    takeoff, touchdown = shift(flight.takeoff_s), shift(flight.touchdown_s)
    log.meta.update({"takeoff_t": takeoff, "touchdown_t": touchdown,
                     **trial_log.landing_check(log.t, log.pitch, takeoff, touchdown)})


def summarize(take: MocapTake, log: trial_log.TrialLog | None = None) -> dict:
    """Ingest summary: frames, dropped_frames, trimmed_frames (occluded frames cut at the start and end),
    gaps_interpolated, rate_hz, duration_s, dx_m, dz_m, pitch_deg, takeoff_s, touchdown_s."""
    valid = np.nonzero(~take.dropped)[0]
    first, last = int(valid[0]), int(valid[-1])
    if log is not None:
        takeoff, touchdown = log.takeoff_t, log.touchdown_t
    else:
        fl = detect_flight(take)
        takeoff = None if fl.takeoff_s is None else fl.takeoff_s - float(take.t[0])
        touchdown = None if fl.touchdown_s is None else fl.touchdown_s - float(take.t[0])
    return {
        "frames": int(len(take)), "dropped_frames": int(take.dropped.sum()),
        "trimmed_frames": list(take.meta.get("trimmed_frames", [0, 0])),
        "gaps_interpolated": int(take.meta.get("gaps_interpolated", 0)), "rate_hz": float(take.rate_hz),
        "duration_s": float(take.t[-1] - take.t[0]),
        "dx_m": float(take.pos[last, 0] - take.pos[first, 0]), "dz_m": float(take.pos[last, 2] - take.pos[first, 2]),
        "pitch_deg": float(np.rad2deg(pitch_from_quat(take.quat[last])[0])),
        "takeoff_s": None if takeoff is None else float(takeoff),
        "touchdown_s": None if touchdown is None else float(touchdown),
    }
