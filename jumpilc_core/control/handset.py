"""A hand-set forward jump (no optimisation), for demos and benchmarks: keyframed joint reference, half-sine forces."""

from __future__ import annotations


import numpy as np

from ..model import legs, robot
from .command import JumpCommand


def sagittal_reference_from_keyframes(times, postures, dt: float = 0.01) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Piecewise-linear joint reference through keyframe ``postures`` (k, 4) at ``times`` (k,), sampled at ``dt``.

    Returns (t_ref, q_ref, qd_ref); qd_ref is the slope of each segment.
    """
    times = np.asarray(times, float)
    postures = np.asarray(postures, float)
    t = np.arange(0.0, times[-1] + dt / 2, dt)
    q = np.stack([np.interp(t, times, postures[:, j]) for j in range(4)], axis=1)
    qd = np.gradient(q, dt, axis=0)
    return t, q, qd


def handset_jump(distance_hint: float = 0.36, params: robot.RobotParams | None = None) -> JumpCommand:
    """A hand-set nominal forward jump (no optimisation) for demos and benchmarks.

    Crouch (trunk at the robot's crouch height, A1: 0.20 m) for 0.15 s carrying the weight, push with all legs for 0.25 s (vertical
    force rising to 1.8 m g in a half-sine, forward force a share of it), push with the rear legs for
    0.15 s, tuck in a 0.35 s flight window, land in a crouch. The forward share is
    0.4 * distance_hint / 0.36 (capped below the friction coefficient); at the default the plant on
    hard ground jumps about 0.24 m with a 0.19 s flight and touches down at 21 deg pitch, without a crash at
    0-6 ms of latency (found by a small grid search over the phase forces and postures, keeping pitch
    small; since the floor's friction became 0.8, :class:`jumpilc_core.model.world.Ground`, the rear knee at
    take-off is -0.9 rad instead of -0.7: with feet that no longer slide, -0.7 pitched the jump 35 deg
    and crashed it). Not a trajectory-optimised reference.
    """
    m = robot.load_description(params).total_mass
    W = m * 9.81
    st = legs.standing_configuration((params or robot.RobotParams.default()).crouch_height, params)
    crouch = (st["hip"], st["knee"]) * 2
    t_hold, t_push, t_sc, t_fl = 0.15, 0.25, 0.15, 0.35
    t_dc = t_hold + t_push
    share = float(np.clip(0.4 * distance_hint / 0.36, 0.0, 0.55))
    n = int(round((t_dc + t_sc) / 0.001))
    t = np.arange(n) * 0.001
    u = np.zeros((n, 4))
    w = np.sin(np.pi * np.clip((t - t_hold) / t_push, 0.0, 1.0)) * (t >= t_hold) * (t < t_dc)
    fz = np.where(t < t_dc, W * (1.0 + 0.8 * w), 0.0)
    u[:, 1] = u[:, 3] = fz / 2  # front z, rear z
    u[:, 0] = u[:, 2] = share * fz / 2 * w  # forward push
    ws = np.sin(np.pi * np.clip((t - t_dc) / t_sc, 0.0, 1.0)) * (t >= t_dc)
    u[:, 3] += 0.3 * W * ws
    u[:, 2] += share * 0.3 * W * ws
    tuck = (1.0, -2.0, 1.0, -2.0)
    land = (0.8, -1.6, 0.8, -1.6)
    times = [0.0, t_hold, t_dc, t_dc + t_sc, t_dc + t_sc + 0.12, t_dc + t_sc + t_fl, t_dc + t_sc + t_fl + 0.3]
    postures = [crouch, crouch, (0.3, -0.8, 0.6, -1.3), (1.0, -2.0, 0.9, -0.9), tuck, land, land]
    t_ref, q_ref, qd_ref = sagittal_reference_from_keyframes(times, postures)
    return JumpCommand(t_ref, q_ref, qd_ref, u, t_dc, t_sc, t_fl, np.array(land), name="handset_jump",
                       meta={"source": "handset", "distance_hint_m": distance_hint})
