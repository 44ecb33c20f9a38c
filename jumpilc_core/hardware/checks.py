"""A trial's files against the command they say they executed: sample rates, durations, joints, commanded torques.

:mod:`jumpilc_core.io.mocap.plausibility` holds a take and a robot log to what the robot can do; here they are held
to the pending command (what a hardware run knows and a lone file does not). Each check raises
:class:`~jumpilc_core.io.mocap.plausibility.ImplausibleInput` naming the file, the place and the value:

* the take's frame rate: at least :data:`MIN_TAKE_RATE_HZ` (the velocity filter's 25 ms window needs 5 samples at
  200 Hz; at 100 Hz it widens to 50 ms and still resolves a jump's few-Hz motion) and at most 10 kHz;
* the robot log's sample period: at most :data:`MAX_LOG_PERIOD_S` (the command's forces change every 1 ms; a 5 ms
  log is the coarsest that still shows the 300-500 ms stance phases to a few per cent);
* durations: the robot log and the take must last to the command's evaluation instant N (the learner's
  error is taken there) and at most :data:`MAX_DURATION_FACTOR` times the command's length plus
  :data:`DURATION_SLACK_S` (a log in ms reads 1000 times too long);
* the joints against the command's joint reference over the stance (the command's contact phases): a
  sagittal joint further than :data:`MAX_TRACKING_RMS_RAD` r.m.s. from its reference is refused when the log fits
  the reference at least twice as well with its front and rear legs swapped (:data:`SWAP_FIT`; mislabelled legs:
  0.83 rad as labelled), and, in a log
  without commanded torques (nothing else ties it to the command), any joint further than
  :data:`MAX_TRACKING_ANY_RAD`; the surrogates track to 0.14 rad, 0.52 rad on the paper surrogate's box (60, 30) cm,
  whose weak motors saturate, and a robot that tips over in its stance leaves its references by more than a radian
  (its commanded torques still replay to the controller's law);
* the start and the direction: the command starts from rest on flat ground, so the trunk's pitch and roll at
  the take's first frame must be within :data:`START_TILT_RAD` (15 deg) of the body reference's start (a
  rigid body defined in another pose, shuffled quaternion components), and over the stance the trunk's x must
  not go against the body reference's (a correlation below -0.5 with a net travel the other way) nor mostly
  sideways, where both move it by
  5 cm or more
  (a wrong ``--forward-axis`` or a mirrored axis; a push-off that fails still starts as planned, and a trial
  that tumbles after its take-off may travel anywhere);
* the commanded torques, where the log has them: the controller's own law (PD on the reference plus the
  force profile's feed-forward, :mod:`jumpilc_core.control`) replayed on the logged joints and the MoCap
  orientation must give them to :data:`MAX_TAU_CMD_RMS_NM` r.m.s. over the stance (a log of this command: 0.03
  N*m; of the run's previous or next command: 4-10 N*m on forward 60 cm). This is what ties a log to the
  command it ran: a log of another trial or run is refused here.
"""

from __future__ import annotations

import numpy as np

from .. import control
from ..control.kernels import feedforward_torques
from ..io import trial_log
from ..io.mocap import MocapTake, RobotLog
from ..io.mocap import plausibility
from ..io.mocap.plausibility import ImplausibleInput
from ..model import legs, robot

MIN_TAKE_RATE_HZ = 100.0
MAX_TAKE_RATE_HZ = 10000.0
MAX_LOG_PERIOD_S = 0.005
MAX_DURATION_FACTOR = 10.0
DURATION_SLACK_S = 10.0
MAX_TRACKING_RMS_RAD = 0.4
MAX_TRACKING_ANY_RAD = 1.0
BACK_TRAVEL_M = 0.01
"""m: a stance's net travel against the plan's that counts as going the other way (20 times the MoCap noise)."""
SWAP_FIT = 0.5
"""A log is read as legs swapped when, swapped, it is at most this share as far from the reference as labelled (a
mislabelled log fits swapped closely; a robot that tipped over is far from it either way)."""
MAX_TAU_CMD_RMS_NM = 1.0
START_TILT_RAD = np.deg2rad(15.0)
MIN_TRAVEL_M = 0.1
SAGITTAL = ("front thigh", "front calf", "rear thigh", "rear calf")


def check_files(take: MocapTake, rl: RobotLog | None, command: control.JumpCommand) -> dict:
    """Rates and durations of the take and the robot log against ``command`` (module docstring); the figures."""
    length = float(command.t_ref[-1])
    longest = MAX_DURATION_FACTOR * length + DURATION_SLACK_S
    name = take.meta.get("file", "the take")
    if not MIN_TAKE_RATE_HZ <= take.rate_hz <= MAX_TAKE_RATE_HZ:
        raise ImplausibleInput(name, f"frame rate {take.rate_hz:g} Hz; the hardware loop needs {MIN_TAKE_RATE_HZ:g}-"
                                     f"{MAX_TAKE_RATE_HZ:g} Hz to measure a jump (its velocities at the evaluation "
                                     "instant)")
    out = {"take_rate_hz": float(take.rate_hz), "take_duration_s": float(take.t[-1] - take.t[0])}
    if out["take_duration_s"] > longest:
        raise ImplausibleInput(name, f"the take lasts {out['take_duration_s']:.4g} s; the command lasts {length:.3g} s "
                                     f"(at most {longest:.4g} s of take is one trial)")
    if rl is None:
        return out
    rname = rl.meta.get("file", "the robot log")
    period = float(np.median(np.diff(rl.t)))
    duration = float(rl.t[-1] - rl.t[0])
    if period > MAX_LOG_PERIOD_S:
        raise ImplausibleInput(rname, f"one sample every {1000 * period:.4g} ms; the command changes every "
                                      f"{1000 * command.u_dt:g} ms and the loop needs a sample at least every "
                                      f"{1000 * MAX_LOG_PERIOD_S:g} ms (is the time column in ms?)")
    if duration > longest:
        raise ImplausibleInput(rname, f"the robot log lasts {duration:.4g} s; the command lasts {length:.3g} s (at "
                                      f"most {longest:.4g} s of log is one trial; is the time column in ms?)")
    need = command.n_eval * command.u_dt
    if duration < need - 1e-9:
        raise ImplausibleInput(rname, f"the robot log lasts {duration:.4g} s; the learner needs it to the command's "
                                      f"evaluation instant, {need:.3f} s")
    out.update(log_period_s=period, log_duration_s=duration)
    return out


def check_start(take: MocapTake, body_ref: np.ndarray) -> dict:
    """The take's attitude at its first frame against the body reference's start (N+1, 6) (module docstring)."""
    from ..io.mocap import pitch_from_quat

    R = trial_log.quat_to_matrix(take.quat[:1])[0]
    pitch = float(pitch_from_quat(take.quat[:1])[0])
    roll = float(np.arctan2(R[2, 1], R[2, 2]))
    if abs(pitch - body_ref[0, 2]) > START_TILT_RAD or abs(roll) > START_TILT_RAD:
        raise ImplausibleInput(take.where(0), f"the trunk starts at pitch {np.rad2deg(pitch):+.1f} deg, roll "
                                              f"{np.rad2deg(roll):+.1f} deg; the command starts from rest at pitch "
                                              f"{np.rad2deg(body_ref[0, 2]):+.1f} deg (at most "
                                              f"{np.rad2deg(START_TILT_RAD):.0f} deg off): a rigid body defined in another "
                                              "pose, the axes (--up-axis), or the quaternion's components in another "
                                              "order?")
    return {"start_pitch_deg": round(float(np.rad2deg(pitch)), 3), "start_roll_deg": round(float(np.rad2deg(roll)), 3)}


def check_direction(log: trial_log.TrialLog, command: control.JumpCommand, body_ref: np.ndarray, where: str,
                    refuse: bool = True) -> dict:
    """The trunk's motion over the stance against the body reference's: forward where it goes forward (module doc).

    ``refuse`` False (the run's axes are known: an earlier trial of the run read with the same options passed this
    check): a trial against the plan is recorded (``"against_plan": True``), not refused. A push-off that fails can
    sit back; the axes cannot change between two takes read alike."""
    n = int(min(np.searchsorted(log.t, command.t_contact - 1e-9), len(log), len(body_ref)))
    planned = body_ref[:n, 0] - body_ref[0, 0]
    x = log.base_pos[:n, 0] - log.base_pos[0, 0]
    y = log.base_pos[:n, 1] - log.base_pos[0, 1]
    out = {"stance_travel_m": [round(float(x[-1]), 4), round(float(y[-1]), 4)] if n else None}
    if n < 10 or np.ptp(planned) < MIN_TRAVEL_M / 2 or max(np.ptp(x), np.ptp(y)) < MIN_TRAVEL_M / 2:
        return out  # the plan or the trial hardly moves on its feet: nothing to tell the direction by
    corr = float(np.corrcoef(x, planned)[0, 1]) if np.ptp(x) > 1e-6 else 0.0
    sideways = np.ptp(y) > max(2 * np.ptp(x), MIN_TRAVEL_M / 2)
    # against the plan: the stance's x anti-correlated with the plan's and its net travel the other way (a mirrored
    # axis reverses both; a push-off that dips back before it goes forward reverses only the first), or sideways
    back = np.sign(x[-1]) == -np.sign(planned[-1]) and abs(x[-1]) > BACK_TRAVEL_M
    against = bool((corr < -0.5 and back) or sideways)
    out["stance_correlation"] = round(corr, 3)
    if against and not refuse:
        out["against_plan"] = True
        return out
    if against:
        raise ImplausibleInput(where, f"over the stance the trunk moves {x[-1]:+.3f} m along x and {y[-1]:+.3f} m along y "
                                      f"(its x against the plan's: correlation {corr:+.2f}); the command moves it "
                                      f"{planned[-1]:+.3f} m along x: the take's forward axis is not the robot's "
                                      "(--forward-axis, --up-axis)?")
    return out


def _front_scheduled(t: np.ndarray, command: control.JumpCommand, config: control.ControllerConfig) -> np.ndarray:
    """Samples at which the front legs' law is the schedule's: all of them, but with the take-off guard
    (:class:`jumpilc_core.control.ControllerConfig`) only those before the end of the all-leg phase (after it the
    front legs may be limp and their reference waits as long as their feet stayed loaded, which a log need not say)."""
    return t < command.t_dc - 1e-9 if config.takeoff_guard else np.ones(len(t), bool)


def _compared(n: int, cols: int, t: np.ndarray, command: control.JumpCommand,
              config: control.ControllerConfig) -> np.ndarray:
    """(n, cols) True where a log is compared with the command: every element but the front legs' (the first
    ``cols // 2`` columns) outside :func:`_front_scheduled`."""
    keep = np.ones((n, cols), bool)
    keep[~_front_scheduled(t, command, config), : cols // 2] = False
    return keep


def _rms(e: np.ndarray, keep: np.ndarray, axis=None):
    """Root mean square of ``e`` over the elements ``keep`` marks (per column with ``axis=0``)."""
    return np.sqrt(np.sum(np.where(keep, e, 0.0) ** 2, axis=axis) / np.maximum(np.sum(keep, axis=axis), 1))


def check_joints(rl: RobotLog, command: control.JumpCommand, config: control.ControllerConfig) -> dict:
    """The robot log's joints against ``command``'s joint reference over its stance (robot time from the log's
    first sample, the command's start; the front legs only where :func:`_front_scheduled`); the figures."""
    t = rl.t - rl.t[0]
    sel = t < command.t_contact - 1e-9
    if sel.sum() < 10:
        return {}
    t = t[sel]
    qs, _ = control.reference_at(t, command, config.swing_lead)
    q = rl.q[sel].reshape(-1, 4, 3)
    sag = np.stack([(q[:, 0, 1] + q[:, 1, 1]) / 2, (q[:, 0, 2] + q[:, 1, 2]) / 2,
                    (q[:, 2, 1] + q[:, 3, 1]) / 2, (q[:, 2, 2] + q[:, 3, 2]) / 2], axis=1)
    keep = _compared(len(t), 4, t, command, config)
    gap = np.where(keep, sag - qs, 0.0)
    where = rl.meta.get("file", "the robot log")
    rms = _rms(gap, keep, axis=0)
    swapped = float(_rms(sag[:, [2, 3, 0, 1]] - qs, keep))
    j = int(np.argmax(rms))
    tied = rl.tau_cmd is not None  # the torque replay (check_torques) then decides whether the log is this command's
    if ((rms[j] > MAX_TRACKING_RMS_RAD and swapped < SWAP_FIT * float(_rms(gap, keep)))
            or (rms[j] > MAX_TRACKING_ANY_RAD and not tied)):
        i = int(np.argmax(np.abs(gap[:, j])))
        raise ImplausibleInput(where, f"the {SAGITTAL[j]} joints are {rms[j]:.3f} rad r.m.s. from the command's "
                                      f"reference over its stance ({gap[i, j]:+.3f} rad at t = {t[i]:.3f} s; with the "
                                      f"front and rear legs swapped the log would be {swapped:.3f} rad from it): "
                                      "not a log of this command (legs swapped or mislabelled, another jump's log?)")
    return {"tracking_rms_rad": [round(float(v), 4) for v in rms]}


def check_torques(log: trial_log.TrialLog, command: control.JumpCommand, config: control.ControllerConfig,
                  has_tau_cmd: bool, where: str, params: robot.RobotParams | None = None) -> dict:
    """The built trial log's commanded torques (if the robot log has them) against what ``command`` asks over its
    stance (the front legs only where :func:`_front_scheduled`); the figures. ``log``'s time is the command's;
    ``where`` names the robot log file."""
    sel = log.t < command.t_contact - 1e-9
    out = {}
    if has_tau_cmd and sel.sum() >= 10:
        t = log.t[sel]
        want = commanded_torque(log, command, config, sel, params)
        keep = _compared(len(t), 12, t, command, config)
        e = np.where(keep, log.tau_cmd[sel] - want, 0.0)
        r = float(_rms(e, keep))
        if r > MAX_TAU_CMD_RMS_NM:
            i, jj = np.unravel_index(int(np.argmax(np.abs(e))), e.shape)
            raise ImplausibleInput(where, f"the logged commanded torques are {r:.2f} N*m r.m.s. from what this "
                                          f"command asks over its stance (at most {MAX_TAU_CMD_RMS_NM:g} N*m; "
                                          f"tau_cmd_{robot.JOINT_NAMES[jj]} {log.tau_cmd[sel][i, jj]:+.2f} against "
                                          f"{want[i, jj]:+.2f} N*m at t = {t[i]:.3f} s): the log of another "
                                          "command (an earlier trial, another run)")
        out["tau_cmd_rms_nm"] = round(r, 4)
    return out


def max_commanded_torque(config: control.ControllerConfig, params: robot.RobotParams | None = None) -> np.ndarray:
    """(12,) N*m: the most the controller ``config`` can ask of each joint with its reference in the joint's range: its
    stiffest gain across the range widened by the logged-angle margin, its largest damping across the joint's speed
    limit (the reference's) plus the logged-speed allowance, and :data:`plausibility.TORQUE_CMD_FACTOR` times the
    motor's peak for the feed-forward (forces, joint torques) and the drivers' estimate. A PD at Kp = 100 N*m/rad
    asks 524 N*m of an A1 thigh (range 5.24 rad) whose reference sits at one stop and the joint at the other (a robot
    that tipped over): ten times the peak (335 N*m) refused such trials; a log in N*mm reads a thousand times what it
    asked."""
    b = plausibility.Bounds.of(params)
    kp = np.full(12, max(config.kp, config.kp_land))
    kd = np.full(12, max(config.kd, config.kd_land))
    ab = [0, 3, 6, 9]
    kp[ab], kd[ab] = config.kp_abduction, config.kd_abduction
    span = b.joint_upper - b.joint_lower + 2 * plausibility.JOINT_MARGIN_RAD
    return (kp * span + kd * (1 + plausibility.IMPACT_SPEED_FACTOR) * b.joint_speed
            + plausibility.TORQUE_CMD_FACTOR * b.torque)


def joint_rows(sagittal: np.ndarray) -> np.ndarray:
    """(T, 4) sagittal joint values to (T, 12), as :func:`jumpilc_core.model.legs.sagittal_to_joints` maps each row
    (abduction 0), in one indexing: the mapping read off that function once (which sagittal joint each of the 12
    takes, the abduction's signed zero), so that it stays the only statement of it (its file is one of the TO
    cache's sources: :mod:`jumpilc_core.to.cache`)."""
    probe = legs.sagittal_to_joints(np.arange(1.0, 5.0))  # joint j takes sagittal joint probe[j] - 1; 0: abduction
    col = np.maximum(probe.astype(int) - 1, 0)
    out = np.asarray(sagittal, float)[:, col]
    out[:, probe == 0.0] = np.copysign(0.0, probe[probe == 0.0])
    return out


def commanded_torque(log: trial_log.TrialLog, command: control.JumpCommand, config: control.ControllerConfig,
                     sel: np.ndarray, params: robot.RobotParams | None = None) -> np.ndarray:
    """(n, 12) N*m: the controller's torque at the stance samples ``sel`` of ``log`` (its law, vectorised).

    tau = Kp (q_ref - q) + Kd (qd_ref - qd) on thigh and calf, a PD to 0 on abduction, plus -J^T R^T u / 2 per
    foot (the front pair's force zero after the all-leg phase) and the command's joint-torque feed-forward.
    """
    t = log.t[sel]
    q, qd = log.q[sel], log.qd[sel]
    qs, qds = control.reference_at(t, command, config.swing_lead)
    q_ref, qd_ref = joint_rows(qs), joint_rows(qds)
    tau = config.kp * (q_ref - q) + config.kd * (qd_ref - qd)
    ab = [0, 3, 6, 9]
    tau[:, ab] = config.kp_abduction * (0.0 - q[:, ab]) + config.kd_abduction * (0.0 - qd[:, ab])
    k = np.minimum((t / command.u_dt + 1e-9).astype(int), len(command.u) - 1)
    u = np.array(command.u, float)[k]
    u[t >= command.t_dc, :2] = 0.0
    g = legs.leg_geometry(params)
    desc = robot.load_description(params)
    ly = np.array([desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS])
    ff = np.zeros_like(tau)
    feedforward_torques(np.ascontiguousarray(q), np.ascontiguousarray(log.base_quat[sel]), u, ly, g.thigh_length,
                        g.calf_length, ff)
    tau_j = np.asarray(command.tau_j, float).reshape(-1, 4)
    if len(tau_j):
        kj = np.minimum(k, len(tau_j) - 1)
        for pair, (thigh, calf) in enumerate(((1, 2), (7, 8))):
            for leg_off in (0, 3):
                ff[:, thigh + leg_off] += np.where(k < len(tau_j), tau_j[kj, 2 * pair], 0.0)
                ff[:, calf + leg_off] += np.where(k < len(tau_j), tau_j[kj, 2 * pair + 1], 0.0)
    return tau + ff
