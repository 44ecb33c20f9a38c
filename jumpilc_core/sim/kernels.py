"""The plant's compiled kernels (numba): motor model, motor drivers' PD, compliant ground, sensing and crash test.

Layouts of the packed index and parameter arrays (``Plant._iidx``, ``Plant._fprm``, ``Plant._mprm``) are the
``_I_*`` and ``_F_*`` constants below; the physics they implement is described in :mod:`jumpilc_core.sim.plant`.
"""

from __future__ import annotations


import numba
import numpy as np

from .. import control


# index layout of Plant._iidx and parameter layout of Plant._fprm
_I_JQ, _I_JV, _I_MOTOR, _I_GX, _I_GY, _I_GN, _I_KNEE = 0, 12, 24, 36, 40, 44, 48
_F_VBAT, _F_K, _F_D, _F_KT, _F_DT, _F_MU, _F_R = range(7)  # per-joint motor figures: Plant._mprm
_F_TRUNK, _F_THIGH_R, _F_PLANAR, _F_ETA = 7, 10, 11, 12
_C_TAU_FF, _C_Q_DES, _C_QD_DES, _C_KP, _C_KD = (control.CMD_TAU_FF, control.CMD_Q_DES, control.CMD_QD_DES,
                                                control.CMD_KP, control.CMD_KD)  # command-row columns (control)


@numba.njit(cache=True)
def _terrain(x, y, boxes):
    h = 0.0
    for b in range(boxes.shape[0]):
        fx, depth, width, height = boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3]
        if fx <= x <= fx + depth and abs(y) <= width / 2 and height > h:
            h = height
    return h


@numba.njit(cache=True)
def _motor_kernel(tau_cmd, qd, fprm, mprm, out):
    """Per joint i: rho, sigma, torque limit = mprm[:, i]; battery voltage and gear efficiency in fprm."""
    vbat, eta = fprm[_F_VBAT], fprm[_F_ETA]
    for i in range(12):
        rho, sigma, tmax = mprm[0, i], mprm[1, i], mprm[2, i]
        t = min(max(tau_cmd[i], (-vbat - sigma * qd[i]) / rho), (vbat - sigma * qd[i]) / rho)
        t = min(max(t, -tmax), tmax)
        out[i] = eta * t if t * qd[i] > 0.0 else t  # gear losses while driving


@numba.njit(cache=True)
def _motor_pd_kernel(row, qpos, qvel, iidx, tau_cmd):
    """The motor drivers' torque command (12,) from a command row (:data:`control.COMMAND_LAYOUT`), N*m.

    Each driver closes its PD on its own joint's present angle and speed with the row's set-points
    and gains and adds the row's feed-forward, tau = Kp (q_des - q) + Kd (qd_des - qd) + tau_ff, as
    a Unitree motor does with a LowCmd. For the row of this control period this is the controller's
    ``tau_cmd`` exactly; a row that arrives ``latency_steps`` periods late still meets the present
    joint state (:class:`PlantConfig`).
    """
    for i in range(12):
        q = qpos[iidx[_I_JQ + i]]
        v = qvel[iidx[_I_JV + i]]
        pd = row[_C_KP + i] * (row[_C_Q_DES + i] - q) + row[_C_KD + i] * (row[_C_QD_DES + i] - v)
        tau_cmd[i] = pd + row[_C_TAU_FF + i]


@numba.njit(cache=True)
def _motor_apply_kernel(tau_cmd, qvel, ctrl, iidx, fprm, mprm, tau_out):
    """Motor model (torque limit, battery band at the measured speed) into the motor actuators."""
    qd = np.empty(12)
    for i in range(12):
        qd[i] = qvel[iidx[_I_JV + i]]
    _motor_kernel(tau_cmd, qd, fprm, mprm, tau_out)
    for i in range(12):
        ctrl[iidx[_I_MOTOR + i]] = tau_out[i]


@numba.njit(cache=True)
def _ground_kernel(act_len, act_vel, gainprm, ctrl, iidx, fprm, boxes, gstate):
    """Ground contact switching, friction anchors and friction cone for the coming physics step."""
    K, D, Kt, Dt, mu, r = fprm[_F_K], fprm[_F_D], fprm[_F_KT], fprm[_F_DT], fprm[_F_MU], fprm[_F_R]
    for f in range(4):
        gx, gy, gn = iidx[_I_GX + f], iidx[_I_GY + f], iidx[_I_GN + f]
        px, py, pz = act_len[gx], act_len[gy], act_len[gn]
        z0 = _terrain(px, py, boxes) + r
        pen = z0 - pz
        gainprm[gn, 0] = K * z0
        if pen <= 0.0:
            gstate[f, 2] = 0.0
            ctrl[gn] = 0.0
            ctrl[gx] = 0.0
            ctrl[gy] = 0.0
            continue
        if gstate[f, 2] == 0.0:  # new contact: anchor the stick spring here
            gstate[f, 0] = px
            gstate[f, 1] = py
            gstate[f, 2] = 1.0
        fn = max(K * pen - D * act_vel[gn], 0.0)
        lim = mu * fn
        ex, ey = gstate[f, 0] - px, gstate[f, 1] - py
        fs = Kt * np.sqrt(ex * ex + ey * ey)
        if fs > lim:  # sliding: move the anchor so that the spring sits on the cone
            k = lim / fs
            ex *= k
            ey *= k
            gstate[f, 0] = px + ex
            gstate[f, 1] = py + ey
        gainprm[gx, 0] = Kt * gstate[f, 0]
        gainprm[gy, 0] = Kt * gstate[f, 1]
        ftx = Kt * ex - Dt * act_vel[gx]
        fty = Kt * ey - Dt * act_vel[gy]
        ft = np.sqrt(ftx * ftx + fty * fty)
        ctrl[gn] = 1.0
        scale = lim / ft if ft > lim else 1.0
        ctrl[gx] = scale
        ctrl[gy] = scale


@numba.njit(cache=True)
def _sense_kernel(qpos, qvel, xmat, act_force, site_xpos, iidx, fprm, boxes, out):
    """Sensor row from MuJoCo's state; returns the geometric crash test (trunk corner or knee below terrain)."""
    if fprm[_F_PLANAR] != 0.0:
        th = qpos[2]
        out[0], out[1], out[2] = qpos[0], 0.0, qpos[1]
        out[3], out[4], out[5], out[6] = np.cos(th / 2), 0.0, np.sin(th / 2), 0.0
        out[7], out[8], out[9] = qvel[0], 0.0, qvel[1]
        out[10], out[11], out[12] = 0.0, qvel[2], 0.0
    else:
        for i in range(7):
            out[i] = qpos[i]
        for i in range(3):
            out[7 + i] = qvel[i]
        for i in range(3):  # body-frame angular velocity to world
            out[10 + i] = xmat[3 * i] * qvel[3] + xmat[3 * i + 1] * qvel[4] + xmat[3 * i + 2] * qvel[5]
    for i in range(12):
        out[13 + i] = qpos[iidx[_I_JQ + i]]
        out[25 + i] = qvel[iidx[_I_JV + i]]
    for f in range(4):
        out[37 + 3 * f] = act_force[iidx[_I_GX + f]]
        out[38 + 3 * f] = act_force[iidx[_I_GY + f]]
        out[39 + 3 * f] = act_force[iidx[_I_GN + f]]
    hx, hy, hz = fprm[_F_TRUNK], fprm[_F_TRUNK + 1], fprm[_F_TRUNK + 2]
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            for sz in (-1.0, 1.0):
                cx = out[0] + xmat[0] * sx * hx + xmat[1] * sy * hy + xmat[2] * sz * hz
                cy = out[1] + xmat[3] * sx * hx + xmat[4] * sy * hy + xmat[5] * sz * hz
                cz = out[2] + xmat[6] * sx * hx + xmat[7] * sy * hy + xmat[8] * sz * hz
                if cz < _terrain(cx, cy, boxes):
                    return True
    for k in range(4):
        s = iidx[_I_KNEE + k]
        if site_xpos[s, 2] - fprm[_F_THIGH_R] < _terrain(site_xpos[s, 0], site_xpos[s, 1], boxes):
            return True
    return False


