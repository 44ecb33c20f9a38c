"""The controller's compiled inner loop (numba): one sensor row -> one command row (:func:`control_kernel`).

The control law, the contact schedule, the swing lead and the landing are described in
:mod:`jumpilc_core.control.controller`; :func:`feedforward_torques` evaluates the force feed-forward at many
instants at once (for the learner's independent check, :mod:`jumpilc_core.ilc.check`).
"""

from __future__ import annotations


import numba
import numpy as np

from .layout import CMD_KD, CMD_KP, CMD_QD_DES, CMD_Q_DES


@numba.njit(cache=True)
def leg_jacobian(q0: float, q1: float, q2: float, ly: float, l1: float, l2: float, J: np.ndarray) -> None:
    """Foot-position Jacobian (3x3, trunk frame, m/rad) of one leg's (abduction, thigh, calf) joints."""
    s0, c0 = np.sin(q0), np.cos(q0)
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    pz = -l1 * c1 - l2 * c12
    J[0, 0] = 0.0
    J[1, 0] = -s0 * ly - c0 * pz
    J[2, 0] = c0 * ly - s0 * pz
    # thigh and calf columns: R_x(q0) (dpx, 0, dpz)
    d1x, d1z = -l1 * c1 - l2 * c12, l1 * s1 + l2 * s12
    d2x, d2z = -l2 * c12, l2 * s12
    J[0, 1] = d1x
    J[1, 1] = -s0 * d1z
    J[2, 1] = c0 * d1z
    J[0, 2] = d2x
    J[1, 2] = -s0 * d2z
    J[2, 2] = c0 * d2z


@numba.njit(cache=True)
def _quat_to_rot(w, x, y, z, R):
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)


@numba.njit(cache=True)
def _set_points(out, j, q_des, qd_des, kp, kd):
    """Motor ``j``'s PD set-points and gains into the command row (the LowCmd part of :data:`COMMAND_LAYOUT`)."""
    out[CMD_Q_DES + j] = q_des
    out[CMD_QD_DES + j] = qd_des
    out[CMD_KP + j] = kp
    out[CMD_KD + j] = kd


@numba.njit(cache=True)
def control_kernel(t, sensor, out, state, prm, q_ref, qd_ref, u, tau_j):
    """One control step: sensor row -> command row (layouts above); ``state`` = [phase, touch-down time, and the take-off guard's
    front and rear waits, front and rear loaded, last control time, front and rear lifted off, front and rear unloaded
    since] (:class:`jumpilc_core.control.JumpController`)."""
    kpa, kda = prm[8], prm[9]
    l1, l2 = prm[14], prm[15]
    R = np.empty((3, 3))
    _quat_to_rot(sensor[3], sensor[4], sensor[5], sensor[6], R)
    phase = _update_phase(t, sensor, state, prm)
    qs = np.empty(4)
    qds = np.empty(4)
    limp = np.zeros(2, np.bool_)
    gp, gd = _joint_reference(t, phase, prm, q_ref, qd_ref, qs, qds, state, limp)
    uf = np.zeros(4)
    k = _force_profile(t, phase, prm[3], u, uf)
    for j in range(4):
        out[36 + j] = uf[j]
    out[40] = phase
    J = np.empty((3, 3))
    for leg in range(4):
        pair = 0 if leg < 2 else 1  # FR, FL front; RR, RL rear
        base = 3 * leg
        q0, q1, q2 = sensor[13 + base], sensor[14 + base], sensor[15 + base]
        v0, v1, v2 = sensor[25 + base], sensor[26 + base], sensor[27 + base]
        # PD: abduction to 0, thigh/calf to the sagittal reference
        kpl_, kdl_ = (0.0, 0.0) if limp[pair] else (gp, gd)
        out[base] = kpa * (0.0 - q0) + kda * (0.0 - v0)
        out[base + 1] = kpl_ * (qs[2 * pair] - q1) + kdl_ * (qds[2 * pair] - v1)
        out[base + 2] = kpl_ * (qs[2 * pair + 1] - q2) + kdl_ * (qds[2 * pair + 1] - v2)
        _set_points(out, base, 0.0, 0.0, kpa, kda)
        _set_points(out, base + 1, qs[2 * pair], qds[2 * pair], kpl_, kdl_)
        _set_points(out, base + 2, qs[2 * pair + 1], qds[2 * pair + 1], kpl_, kdl_)
        # feed-forward: half the pair's force on each foot, world -> trunk frame
        fx, fz = 0.5 * uf[2 * pair], 0.5 * uf[2 * pair + 1]
        fb0 = R[0, 0] * fx + R[2, 0] * fz
        fb1 = R[0, 1] * fx + R[2, 1] * fz
        fb2 = R[0, 2] * fx + R[2, 2] * fz
        if fx != 0.0 or fz != 0.0:
            leg_jacobian(q0, q1, q2, prm[16 + leg], l1, l2, J)
            for c in range(3):
                out[12 + base + c] = -(J[0, c] * fb0 + J[1, c] * fb1 + J[2, c] * fb2)
        else:
            for c in range(3):
                out[12 + base + c] = 0.0
        if phase < 3.0 and k < tau_j.shape[0]:  # joint-torque feed-forward until touch-down
            out[12 + base + 1] += tau_j[k, 2 * pair]
            out[12 + base + 2] += tau_j[k, 2 * pair + 1]
    for j in range(12):
        out[24 + j] = out[j] + out[12 + j]


@numba.njit(cache=True)
def feedforward_torques(q, quat, u, ly, l1, l2, out):
    """Force-profile feed-forward tau = -J(q)^T R^T (u/2) of :func:`control_kernel` at many instants, into ``out``.

    Row i is one instant: joint angles ``q`` (n, 12), trunk quaternion ``quat`` (n, 4; w, x, y, z) and
    force ``u`` (n, 4; front x, front z, rear x, rear z) give the 12 motors' torques ``out`` (n, 12),
    N*m, by the kernel's own rotation and :func:`leg_jacobian` (``ly`` (4,): lateral thigh offsets,
    ``l1``, ``l2``: link lengths). No phase logic: every leg gets half its pair's force as given.
    """
    R = np.empty((3, 3))
    J = np.empty((3, 3))
    for i in range(q.shape[0]):
        _quat_to_rot(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3], R)
        for leg in range(4):
            pair = 0 if leg < 2 else 1
            base = 3 * leg
            fx, fz = 0.5 * u[i, 2 * pair], 0.5 * u[i, 2 * pair + 1]
            fb0 = R[0, 0] * fx + R[2, 0] * fz
            fb1 = R[0, 1] * fx + R[2, 1] * fz
            fb2 = R[0, 2] * fx + R[2, 2] * fz
            leg_jacobian(q[i, base], q[i, base + 1], q[i, base + 2], ly[leg], l1, l2, J)
            for c in range(3):
                out[i, base + c] = -(J[0, c] * fb0 + J[1, c] * fb1 + J[2, c] * fb2)


@numba.njit(cache=True)
def _update_phase(t, sensor, state, prm):
    """Phase logic: the time schedule, then touch-down (a foot's normal force above the threshold, at least
    ``min_flight`` after the scheduled take-off) latches phase 3; writes ``state`` and returns the phase.

    Take-off guard (``prm[25]`` > 0): from a leg pair's scheduled end of stance until its lift-off, every control
    step at which either of the pair's feet carries more than the threshold is added to the pair's wait
    (``state[2]`` front, ``state[3]`` rear, s) and marks the pair loaded (``state[4 + pair]``). The lift-off is
    latched (``state[7 + pair]``) once both feet have carried at most the threshold for ``prm[26]`` s, or when the
    wait reaches ``min_flight``; after it the pair is never guarded again. Touch-down is looked for only
    ``min_flight`` after the scheduled take-off plus the rear pair's wait."""
    t_dc, t_sc, f_td, min_fl = prm[0], prm[1], prm[12], prm[13]
    t_c = t_dc + t_sc
    guard = prm[25] > 0.0
    phase = state[0]
    step = t - state[6] if state[6] >= 0.0 else 0.0
    state[6] = t
    state[4] = 0.0
    state[5] = 0.0
    if guard and phase < 3.0:
        for pair in range(2):
            t_end = t_dc if pair == 0 else t_c
            if t >= t_end and state[7 + pair] == 0.0:
                i = 2 * pair
                if sensor[37 + 3 * i + 2] > f_td or sensor[37 + 3 * (i + 1) + 2] > f_td:
                    state[2 + pair] = min(state[2 + pair] + step, min_fl)
                    state[4 + pair] = 1.0
                    state[9 + pair] = -1.0
                    if state[2 + pair] >= min_fl:
                        state[7 + pair] = 1.0
                        state[4 + pair] = 0.0
                else:
                    if state[9 + pair] < 0.0:
                        state[9 + pair] = t
                    if t - state[9 + pair] >= prm[26] - 1e-9:
                        state[7 + pair] = 1.0
    if phase < 3.0:
        if t < t_dc:
            phase = 0.0
        elif t < t_c:
            phase = 1.0
        else:
            phase = 2.0
            if t >= t_c + min_fl + (state[3] if guard else 0.0):
                for i in range(4):
                    if sensor[37 + 3 * i + 2] > f_td:
                        phase = 3.0
                        state[1] = t
                        break
    state[0] = phase
    return phase


@numba.njit(cache=True)
def _joint_reference(t, phase, prm, q_ref, qd_ref, qs, qds, state, limp):
    """Sagittal joint reference at ``t`` into ``qs``, ``qds`` (linearly interpolated; the landing posture at rest
    once landed); returns the thigh/calf PD gains of the phase.

    Take-off guard (``prm[25]`` > 0, ``state`` from :func:`_update_phase`): a pair plays its reference its wait
    later, and ``limp[pair]`` is set while the pair is loaded after its scheduled end of stance (no torque)."""
    t0, dt_ref = prm[4], prm[5]
    kp, kd, kpl, kdl = prm[6], prm[7], prm[10], prm[11]
    limp[0] = False
    limp[1] = False
    if phase == 3.0:
        for j in range(4):
            qs[j] = prm[20 + j]
            qds[j] = 0.0
        return kpl, kdl
    n = q_ref.shape[0]
    t_c = prm[0] + prm[1]
    for pair in range(2):
        tp = t
        if prm[25] > 0.0:
            tp = t - state[2 + pair]
            limp[pair] = state[4 + pair] > 0.0
        tc, rate = _reference_clock(tp, t_c, prm[2], prm[24]) if tp >= t_c else (tp, 1.0)
        s = (tc - t0) / dt_ref
        if s <= 0.0:
            i0, a = 0, 0.0
        elif s >= n - 1:
            i0, a = n - 2, 1.0
        else:
            i0 = int(s)
            a = s - i0
        for j in range(2 * pair, 2 * pair + 2):
            qs[j] = (1 - a) * q_ref[i0, j] + a * q_ref[i0 + 1, j]
            qds[j] = rate * ((1 - a) * qd_ref[i0, j] + a * qd_ref[i0 + 1, j])
    return kp, kd


@numba.njit(cache=True)
def _reference_clock(t, t_c, t_fl, lead):
    """(reference time, its rate) at flight time ``t`` >= ``t_c``: the flight of length ``t_fl`` played so
    that it ends ``lead`` s early, then held at its end (rate 0); ``lead`` 0 is the identity."""
    if lead <= 0.0:
        return t, 1.0
    r = t_fl / (t_fl - lead)
    tc = t_c + (t - t_c) * r
    if tc >= t_c + t_fl:
        return t_c + t_fl, 0.0
    return tc, r


@numba.njit(cache=True)
def reference_clocks(t, t_c, t_fl, lead, tc, rate):
    """:func:`_reference_clock` at each instant of ``t`` (1-D) from ``t_c`` on, the identity (rate 1) before it, into
    ``tc`` and ``rate`` (the reference clock the kernel plays before a touch-down, over a whole trial)."""
    for i in range(len(t)):
        if t[i] >= t_c:
            tc[i], rate[i] = _reference_clock(t[i], t_c, t_fl, lead)
        else:
            tc[i], rate[i] = t[i], 1.0


@numba.njit(cache=True)
def _force_profile(t, phase, u_dt, u, uf):
    """Force profile at ``t`` into ``uf`` (zero in flight and after landing, the front pair's zero in rear-leg
    contact); returns its 1 ms sample index."""
    k = int(t / u_dt + 1e-9)
    if phase < 2.0 and k < u.shape[0]:
        for j in range(4):
            uf[j] = u[k, j]
        if phase == 1.0:
            uf[0] = 0.0
            uf[1] = 0.0
    return k


