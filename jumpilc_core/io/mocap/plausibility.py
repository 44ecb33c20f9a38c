"""What a take and a robot log claim, checked against what the robot can do before a trial is built from them.

A file can parse cleanly and still be wrong: a time column in ms, a position spike of 99 m, centimetres
labelled metres, joint angles in degrees, foot forces in raw sensor counts. :func:`check_take` and
:func:`check_robot_log` refuse such a file with an :class:`ImplausibleInput` naming the file, the line
(or frame, or message) and the value, and the bound it breaks. The bounds (:class:`Bounds`) come from the
robot's own figures (:class:`jumpilc_core.model.robot.RobotParams` and its URDF), each with its reason:

* trunk speed: at most the feet's top speed relative to the trunk, the joint speed limit times the leg's
  length (A1: 21 rad/s x 0.4 m = 8.4 m/s; its jumps take off at 1.3-2.7 m/s); a single frame may move at
  most that far plus ``STEP_MARGIN_M`` (MoCap noise);
* spikes: a frame's position at most ``SPIKE_M`` (1 cm) from its neighbours' midpoint where both neighbours are
  pulled back towards it (a single-frame outlier; a bounce is a sharp turn, not that pattern);
* trunk rotation: at most ``MAX_ANGULAR_SPEED`` per frame (plus ``ANGLE_MARGIN_RAD``): a swapped marker or a
  corrupt quaternion turns the trunk by tens of degrees in one frame;
* trunk acceleration (25 ms Savitzky-Golay, the velocity filter's window): at most ``MAX_ACCEL_MPS2``
  (30 g: a fall from 1 m stopped within 15 ms; the surrogate's landings reach 77 m/s^2);
* jump length and rise: a ballistic flight at that top speed, v^2 / g forward plus ``STANCE_TRAVEL_M`` of
  stance, v^2 / (2 g) up (A1: 8.2 m and 3.6 m): a unit mix-up (cm as m) gives tens of metres;
* gravity: where the take shows no free fall at -g but one at -g times a unit factor (100, 1000, 10 or
  their inverses), its Length Units are wrong by that factor (checked whenever a flight is seen);
* positions: finite and within ``MAX_POSITION_M`` of the origin (any capture volume);
* robot log: a sample rate of ``MIN_LOG_RATE_HZ`` to ``MAX_LOG_RATE_HZ`` (a time column in ms reads as
  1 Hz and says so); joint angles within the URDF's joint range plus ``JOINT_MARGIN_RAD`` (degrees exceed
  it) and moving at most ``SPEED_FACTOR`` times their speed limit from one sample to the next; joint speeds
  within ``IMPACT_SPEED_FACTOR`` times the limit (a landing backdrives a joint); torques within ``TORQUE_FACTOR``
  times the motor's peak (a driver's estimate overshoots a little, N*mm or raw currents do not fit); foot forces
  above ``MIN_FOOT_FORCE_N`` and, over the start, summing to the robot's weight within ``WEIGHT_FACTOR``
  (raw sensor counts or kN do not).

Pure functions; nothing is written. The command-dependent checks (rate and duration against the
command, the joints against the reference the command asked for) are :mod:`jumpilc_core.hardware.checks`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from ...model import legs, robot
from .csvfile import CsvFormatError
from .flight import GRAVITY, detect_flight
from .motive import MocapTake
from .robot_log import RobotLog

MAX_POSITION_M = 100.0
"""m: the largest distance of a trunk position from the capture origin (no capture volume is larger)."""
STEP_MARGIN_M = 0.005
"""m: what MoCap noise and interpolation may add to one frame's move (10 times the surrogate's 0.5 mm noise)."""
MAX_ACCEL_MPS2 = 30 * GRAVITY
"""m/s^2: the largest trunk acceleration over the 25 ms velocity filter (30 g; module docstring)."""
ACCEL_WINDOW_S = 0.025
"""s: the Savitzky-Golay window of the acceleration check (the velocity filter's, mocap.timeline)."""
MAX_ANGULAR_SPEED = 30.0
"""rad/s: the trunk's largest rotation rate (3.6 times the surrogates' fastest, 8.3 rad/s in a landing that tips over);
one frame may turn at most that far plus ``ANGLE_MARGIN_RAD``."""
ANGLE_MARGIN_RAD = 0.05
"""rad: what MoCap noise may add to one frame's turn (3 deg; the surrogate's 0.2 deg noise turns 2.6 deg at most)."""
SPIKE_M = 0.01
"""m: the farthest a frame's position may lie from its neighbours' midpoint when both neighbours lie the other way from
theirs (the -1, 2, -1 pattern of a single-frame outlier; a smooth path at 240 Hz and 77 m/s^2 strays 0.7 mm, a bounce
turns the path at one frame without that pattern): a spike (a marker's glitch) is refused, not smoothed."""
JOINT_STEP_MARGIN_RAD = 0.05
"""rad: what a joint may move in one sample beyond its speed limit times the period (encoder noise, a jitter)."""
STANCE_TRAVEL_M = 1.0
"""m: what the trunk may travel on its feet before and after the flight (crouch, push-off, landing)."""
UNIT_FACTORS = {100.0: "centimetres", 1000.0: "millimetres", 10.0: "decimetres", 0.01: "hectometres",
                0.001: "kilometres", 0.1: "dekametres"}
"""Factors by which mislabelled Length Units scale the data, and what the data then are."""
MIN_LOG_RATE_HZ = 100.0
MAX_LOG_RATE_HZ = 20000.0
"""Hz: the robot log's sample rate range (the command changes every 1 ms; under 100 Hz the log cannot show a jump)."""
JOINT_MARGIN_RAD = 0.35
"""rad: how far past its URDF range a measured joint may read (20 deg: the simulated knee stops give by 0.1 rad
at take-off; encoder offsets): far below what an angle in degrees reads (the calf's range is -52 to -155 deg)."""
SPEED_FACTOR = 1.5
"""A joint may move from one sample to the next at up to this many times the motor's no-load speed limit
(differentiation noise; a corrupt value jumps further)."""
IMPACT_SPEED_FACTOR = 5.0
"""A joint speed may read up to this many times the motor's no-load speed limit: a landing backdrives a joint past what
its motor can drive (the surrogates' hard landings spin a calf at 58 rad/s, 2.8 times the A1's 21 rad/s); a speed in
deg/s reads 57 times the rad/s."""
TORQUE_FACTOR = 1.5
"""An applied-torque reading may be up to this many times the motor's peak (a current-based estimate overshoots)."""
TORQUE_CMD_FACTOR = 10.0
"""A commanded torque (before the drivers clip it) may be up to this many times the motor's peak, in a log read
without its run's controller; the hardware loop holds a log to what its controller can ask instead
(:func:`check_robot_log`'s ``max_tau_cmd``)."""
MIN_FOOT_FORCE_N = -50.0
"""N: the lowest normal force a foot sensor may read (an offset; a foot cannot pull on the ground)."""
WEIGHT_FACTOR = 5.0
"""The foot forces summed over the start must be within this factor of the robot's weight (a learned command may
unload the legs or push from its first samples: 0.4 times the weight on the paper surrogate's box (50, 40) cm;
raw sensor counts are 10-100 times it, kN a thousandth)."""
STANDING_S = 0.1
"""s: the start of the log taken as standing for the weight check (the command starts from rest)."""


class ImplausibleInput(CsvFormatError):
    """A file that parses but claims what the robot cannot do; names the file, the place and the value."""


@dataclass(frozen=True)
class Bounds:
    """The physical bounds a take and a robot log are held to (SI units), from the robot's figures."""

    max_speed_mps: float
    max_step_m_per_s: float  # a frame's move is at most this times its duration plus STEP_MARGIN_M
    max_accel_mps2: float
    max_jump_m: float
    max_rise_m: float
    joint_lower: np.ndarray  # (12,) rad, URDF
    joint_upper: np.ndarray
    joint_speed: np.ndarray  # (12,) rad/s
    torque: np.ndarray  # (12,) N*m
    weight_n: float

    @classmethod
    def of(cls, params: robot.RobotParams | None = None) -> "Bounds":
        """The bounds of the robot ``params`` (default the A1); see the module docstring for each."""
        params = params or robot.RobotParams.default()
        desc = robot.load_description(params)
        g = legs.leg_geometry(params)
        speed = params.per_joint(params.joint_speed_limit)
        v = float(speed.max()) * (g.thigh_length + g.calf_length)
        joints = {j.name: j for j in desc.joints}
        mass = sum(link.mass for link in desc.links.values())
        return cls(max_speed_mps=v, max_step_m_per_s=v, max_accel_mps2=MAX_ACCEL_MPS2,
                   max_jump_m=v * v / GRAVITY + STANCE_TRAVEL_M, max_rise_m=v * v / (2 * GRAVITY),
                   joint_lower=np.array([joints[n].lower for n in robot.JOINT_NAMES]),
                   joint_upper=np.array([joints[n].upper for n in robot.JOINT_NAMES]),
                   joint_speed=speed, torque=params.per_joint(params.torque_limit), weight_n=mass * GRAVITY)


# ------------------------------------------------------------------------------------------------------ take
def check_take(take: MocapTake, params: robot.RobotParams | None = None) -> dict:
    """Refuse a take whose trunk moves as the robot cannot (:class:`ImplausibleInput`); the checked figures.

    Run on the take as read (its own frames, before resampling). Returns what was measured (recorded
    in the trial log's ``meta["plausibility"]["take"]``).
    """
    b = Bounds.of(params)
    units = take.meta.get("length_units") or "the file's units"
    pos = take.pos
    far = ~np.all(np.isfinite(pos), axis=1) | (np.abs(pos).max(axis=1) > MAX_POSITION_M)
    if far.any():
        i = int(np.argmax(far))
        raise ImplausibleInput(take.where(i), f"trunk position {_vec(pos[i])} m is not within {MAX_POSITION_M:g} m "
                                              "of the capture origin (no capture volume is larger): a corrupt value")
    dt = np.diff(take.t)
    step = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    jump = step > b.max_step_m_per_s * dt + STEP_MARGIN_M
    if jump.any():
        i = int(np.argmax(jump)) + 1
        raise ImplausibleInput(take.where(i), f"the trunk moves {step[i - 1]:.4g} m in {1e3 * dt[i - 1]:.2f} ms "
                                              f"({step[i - 1] / dt[i - 1]:.4g} m/s), from {_vec(pos[i - 1])} to "
                                              f"{_vec(pos[i])} m; the robot's trunk moves at most "
                                              f"{b.max_speed_mps:.1f} m/s: a spike (a swapped or lost marker) "
                                              f"or a unit error (Length Units: {units})")
    if len(pos) >= 3:
        dev = np.zeros_like(pos)
        dev[1:-1] = pos[1:-1] - (pos[:-2] + pos[2:]) / 2  # a frame's distance from its neighbours' midpoint
        size = np.linalg.norm(dev, axis=1)
        back = np.zeros(len(pos), bool)  # both neighbours pulled the other way: a spike, not a sharp turn of the path
        back[2:-2] = (np.sum(dev[2:-2] * dev[1:-3], axis=1) < -0.3 * size[2:-2] ** 2) & \
            (np.sum(dev[2:-2] * dev[3:-1], axis=1) < -0.3 * size[2:-2] ** 2)
        spike = back & (size > SPIKE_M)
        if spike.any():
            i = int(np.argmax(np.where(spike, size, 0.0)))
            raise ImplausibleInput(take.where(i), f"the trunk position {_vec(pos[i])} m lies {100 * size[i]:.3g} cm from "
                                                  f"its neighbours' midpoint, both of them pulled back towards it (at most "
                                                  f"{100 * SPIKE_M:g} cm): a spike (a marker's glitch); blank that frame "
                                                  "in the export to have it interpolated")
    turn = 2.0 * np.arccos(np.clip(np.abs(np.sum(take.quat[1:] * take.quat[:-1], axis=1)), 0.0, 1.0))
    spin = turn > MAX_ANGULAR_SPEED * dt + ANGLE_MARGIN_RAD
    if spin.any():
        i = int(np.argmax(spin)) + 1
        raise ImplausibleInput(take.where(i), f"the trunk turns {np.rad2deg(turn[i - 1]):.3g} deg in "
                                              f"{1e3 * dt[i - 1]:.2f} ms ({turn[i - 1] / dt[i - 1]:.4g} rad/s); it turns "
                                              f"at most {MAX_ANGULAR_SPEED:g} rad/s: an orientation spike (swapped "
                                              "markers, a corrupt quaternion)")
    out = {"max_step_m": float(step.max()) if len(step) else 0.0, "max_turn_deg": float(np.rad2deg(turn.max()))
           if len(turn) else 0.0}
    m = max(5, int(round(ACCEL_WINDOW_S * take.rate_hz)) // 2 * 2 + 1)
    if len(take) >= m:
        h = 1.0 / take.rate_hz
        vel = savgol_filter(pos, m, 2, deriv=1, delta=h, axis=0, mode="interp")
        acc = savgol_filter(pos, m, 2, deriv=2, delta=h, axis=0, mode="interp")
        speed, a = np.linalg.norm(vel, axis=1), np.linalg.norm(acc, axis=1)
        i = int(np.argmax(speed))
        if speed[i] > b.max_speed_mps:
            raise ImplausibleInput(take.where(i), f"trunk speed {speed[i]:.4g} m/s; the robot's trunk moves at most "
                                                  f"{b.max_speed_mps:.1f} m/s (Length Units: {units})")
        i = int(np.argmax(a))
        if a[i] > b.max_accel_mps2:
            raise ImplausibleInput(take.where(i), f"trunk acceleration {a[i]:.4g} m/s^2 over {1e3 * m / take.rate_hz:.0f}"
                                                  f" ms; at most {b.max_accel_mps2:.0f} m/s^2 (30 g) is physical: "
                                                  f"a spike or a unit error (Length Units: {units})")
        out.update(max_speed_mps=float(speed.max()), max_accel_mps2=float(a.max()))
    x, z = pos[:, 0] - pos[0, 0], pos[:, 2] - pos[0, 2]
    i = int(np.argmax(np.abs(x)))
    if abs(x[i]) > b.max_jump_m:
        raise ImplausibleInput(take.where(i), f"the trunk is {x[i]:+.4g} m from where it started; the robot jumps at "
                                              f"most {b.max_jump_m:.1f} m (Length Units: {units})")
    i = int(np.argmax(z))
    if z[i] > b.max_rise_m:
        raise ImplausibleInput(take.where(i), f"the trunk is {z[i]:.4g} m above where it started; the robot rises at "
                                              f"most {b.max_rise_m:.1f} m (Length Units: {units})")
    out.update(jump_m=float(x[-1]), max_rise_m=float(z.max()), free_fall=_check_gravity(take, units))
    return out


def _check_gravity(take: MocapTake, units: str) -> bool:
    """Whether the take shows a free fall at -g; refuse one that shows it only at -g times a unit factor."""
    if detect_flight(take).takeoff_s is not None or _has_free_fall(take, 1.0):
        return True
    for factor, what in UNIT_FACTORS.items():
        if _has_free_fall(take, factor):
            raise ImplausibleInput(take.meta.get("file", "the take"),
                                   f"the flight falls at {-GRAVITY * factor:.4g} m/s^2, not at -{GRAVITY} m/s^2: the "
                                   f"positions are {factor:g} times too {'large' if factor > 1 else 'small'}; the file "
                                   f"says Length Units {units}, its data look like {what}")
    return False


def _has_free_fall(take: MocapTake, factor: float) -> bool:
    """Whether ``take`` with its positions divided by ``factor`` has a free fall of at least 50 ms (detect_flight)."""
    from dataclasses import replace

    fl = detect_flight(replace(take, pos=take.pos / factor) if factor != 1.0 else take)
    return fl.takeoff_s is not None and fl.touchdown_s is not None


# ------------------------------------------------------------------------------------------------- robot log
def check_robot_log(rl: RobotLog, params: robot.RobotParams | None = None,
                    max_tau_cmd: np.ndarray | None = None) -> dict:
    """Refuse a robot log whose numbers the robot cannot produce (:class:`ImplausibleInput`); the checked figures.

    ``max_tau_cmd`` (12,) N*m: the largest commanded torque per joint the run's controller can ask
    (:func:`jumpilc_core.hardware.checks.max_commanded_torque`); None: :data:`TORQUE_CMD_FACTOR` times the motor's
    peak (a log read without its run's controller)."""
    b = Bounds.of(params)
    name = rl.meta.get("file", "the robot log")
    if len(rl) < 2:
        raise ImplausibleInput(name, f"{len(rl)} sample: a robot log of a jump has hundreds")
    dt = float(np.median(np.diff(rl.t)))
    rate = 1.0 / dt
    if not MIN_LOG_RATE_HZ <= rate <= MAX_LOG_RATE_HZ:
        hint = (" (is the time column in ms? A 1 kHz log in ms steps by 1 per sample)" if 0.5 <= dt <= 5
                else " (is the time column in us or ns?)" if dt > 5 else "")
        raise ImplausibleInput(name, f"the time column steps by {dt:.6g} per sample: a sample rate of {rate:.4g} Hz, "
                                     f"not within {MIN_LOG_RATE_HZ:g}-{MAX_LOG_RATE_HZ:g} Hz{hint}")
    _in_range(rl, rl.q, b.joint_lower - JOINT_MARGIN_RAD, b.joint_upper + JOINT_MARGIN_RAD, "q", "rad",
              f"the joint's URDF range +-{JOINT_MARGIN_RAD:g} rad",
              lambda v: f" (in degrees? {v:.4g} deg is {np.deg2rad(v):.4g} rad)" if abs(v) > 2 * np.pi else "")
    step = np.abs(np.diff(rl.q, axis=0))
    most = SPEED_FACTOR * b.joint_speed[None, :] * np.diff(rl.t)[:, None] + JOINT_STEP_MARGIN_RAD
    if (step > most).any():
        i, j = (int(v) for v in np.argwhere(step > most)[0])
        raise ImplausibleInput(rl.where(i + 1), f"column 'q_{robot.JOINT_NAMES[j]}' jumps from {rl.q[i, j]:.4g} to "
                                                f"{rl.q[i + 1, j]:.4g} rad in {1e3 * (rl.t[i + 1] - rl.t[i]):.3g} ms; a "
                                                f"joint moves at most {SPEED_FACTOR * b.joint_speed[j]:.3g} rad/s: a "
                                                "corrupt value")
    _in_range(rl, rl.qd, -IMPACT_SPEED_FACTOR * b.joint_speed, IMPACT_SPEED_FACTOR * b.joint_speed, "qd", "rad/s",
              f"{IMPACT_SPEED_FACTOR:g} x the joint speed limit", lambda v: " (in deg/s?)" if abs(v) > 100 else "")
    _in_range(rl, rl.tau, -TORQUE_FACTOR * b.torque, TORQUE_FACTOR * b.torque, "tau", "N*m",
              f"{TORQUE_FACTOR:g} x the motor's peak torque", lambda v: " (in N*mm, or a raw current?)")
    if rl.tau_cmd is not None:
        if max_tau_cmd is None:
            top, why = TORQUE_CMD_FACTOR * b.torque, f"{TORQUE_CMD_FACTOR:g} x the motor's peak torque"
        else:
            top, why = np.asarray(max_tau_cmd, float), "the most the run's controller can ask of this joint"
        _in_range(rl, rl.tau_cmd, -top, top, "tau_cmd", "N*m", why, lambda v: " (in N*mm?)")
    out = {"rate_hz": rate, "duration_s": float(rl.t[-1] - rl.t[0])}
    if rl.foot_force_z is not None:
        ff = rl.foot_force_z
        low = ff < MIN_FOOT_FORCE_N
        if low.any():
            i, j = np.argwhere(low)[0]
            raise ImplausibleInput(rl.where(int(i)), f"column 'foot_force_{robot.LEGS[j]}_z': {ff[i, j]:.4g} N; a foot "
                                                     f"pushes on the ground (at least {MIN_FOOT_FORCE_N:g} N, a sensor "
                                                     "offset)")
        stand = rl.t - rl.t[0] <= STANDING_S
        total = float(np.median(ff[stand].sum(axis=1)))
        if not b.weight_n / WEIGHT_FACTOR <= total <= b.weight_n * WEIGHT_FACTOR:
            raise ImplausibleInput(name, f"the foot forces sum to {total:.4g} N over the first {STANDING_S:g} s "
                                         f"(standing, median); the robot weighs {b.weight_n:.0f} N: forces in another "
                                         "unit, or raw sensor counts?")
        out["standing_force_n"] = total
    return out


def _in_range(rl: RobotLog, a: np.ndarray, lo: np.ndarray, hi: np.ndarray, group: str, unit: str, what: str,
              hint) -> None:
    """Refuse the first value of the (N, 12) ``a`` outside [lo, hi] per joint, naming its column, place and value."""
    bad = (a < lo) | (a > hi)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        v = float(a[i, j])
        raise ImplausibleInput(rl.where(i), f"column '{group}_{robot.JOINT_NAMES[j]}': {v:.4g} {unit} is outside "
                                            f"[{lo[j]:.3g}, {hi[j]:.3g}] {unit}, {what}{hint(v)}")


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"
