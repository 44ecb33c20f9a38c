"""Independent checks of a solved reference (Pinocchio + numpy, no CasADi): constraint violations, re-simulation."""

from __future__ import annotations

import numpy as np

from ..model import legs, robot
from .problem import TERRAIN_SHARPNESS
from .result import Reference
from .task import JumpTask, TOConfig, _schedule, box_for, initial_posture, landing_posture

VIOLATIONS = ("dynamics", "integration", "initial", "stance_feet", "swing_force", "friction", "min_normal_force",
              "final_target", "joint_angle", "joint_speed", "torque", "voltage", "clearance", "pitch")
"""The constraint families :func:`check_reference` reports."""
_FRAMES = ("front_foot", "rear_foot", "front_knee", "rear_knee")


def check_reference(ref: Reference, params: robot.RobotParams | None = None) -> dict:
    """Largest violation (>= 0, SI units) of every constraint family of the TO, recomputed with Pinocchio."""
    params = params or robot.RobotParams.default()
    cfg = TOConfig.from_dict(ref.meta["config"]).for_robot(params)
    task = JumpTask(**ref.meta["task"])
    box = box_for(task, cfg, params)
    pm = robot.sagittal_model(params)
    pd = pm.createData()
    fid = {k: pm.getFrameId(k) for k in _FRAMES}
    viol = {k: 0.0 for k in VIOLATIONS}
    fr0 = _frames(pm, pd, fid, ref.q[0])
    _check_intervals(viol, ref, cfg, pm, pd, fid)
    _check_knots(viol, ref, cfg, params, box, pm, pd, fid, fr0)
    _check_bounds(viol, ref, cfg, task, params)
    return viol


def _up(viol: dict, key: str, val) -> None:
    """Keep the largest violation of family ``key``."""
    viol[key] = max(viol[key], float(val))


def _terrain(x, box):
    """Terrain height (m) at ``x``: the NLP's smooth step (numpy)."""
    if box is None:
        return 0.0
    return box.height * 0.5 * (1 + np.tanh((x - box.front_x) / TERRAIN_SHARPNESS))


def _frames(pm, pd, fid: dict, q) -> dict:
    """World (x, z) of the feet and knees at configuration ``q``."""
    import pinocchio as pin

    pin.framesForwardKinematics(pm, pd, q)
    return {k: pd.oMf[i].translation[[0, 2]].copy() for k, i in fid.items()}


def _check_intervals(viol: dict, ref: Reference, cfg: TOConfig, pm, pd, fid: dict) -> None:
    """Per interval: dynamics (CRBA, non-linear effects, foot Jacobians), integration, contact forces."""
    import pinocchio as pin

    n, dt = len(ref.f), ref.dt
    front, rear = _schedule(cfg)
    Q, Vv = ref.q, ref.v
    for k in range(n):
        q, v, vn = Q[k], Vv[k], Vv[k + 1]
        M = pin.crba(pm, pd, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(pm, pd, q, v)
        pin.computeJointJacobians(pm, pd, q)
        pin.framesForwardKinematics(pm, pd, q)
        Jf = pin.getFrameJacobian(pm, pd, fid["front_foot"], pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
        Jr = pin.getFrameJacobian(pm, pd, fid["rear_foot"], pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
        tau = np.r_[np.zeros(3), ref.tau[k]]
        res = M @ (vn - v) / dt + h - tau - Jf.T @ ref.f[k, :2] - Jr.T @ ref.f[k, 2:]
        _up(viol, "dynamics", np.abs(res).max() * dt)  # as a velocity error per step, m/s or rad/s
        _up(viol, "integration", np.abs(Q[k + 1] - Q[k] - dt * vn).max())
        for leg, stance in ((0, front[k]), (2, rear[k])):
            fx, fz = ref.f[k, leg], ref.f[k, leg + 1]
            if stance:
                _up(viol, "min_normal_force", cfg.f_min - fz)
                _up(viol, "friction", abs(fx) - cfg.mu * fz)
            else:
                _up(viol, "swing_force", max(abs(fx), abs(fz)))


def _check_knots(viol: dict, ref: Reference, cfg: TOConfig, params: robot.RobotParams, box, pm, pd, fid: dict,
                 fr0: dict) -> None:
    """Per knot: stance feet where they started; clearance of swing feet, knees and trunk corners."""
    n = len(ref.f)
    front, rear = _schedule(cfg)
    r = params.foot_radius
    Q = ref.q
    for k in range(n + 1):
        fr = _frames(pm, pd, fid, Q[k])
        kk = min(k, n - 1)
        if front[kk]:
            _up(viol, "stance_feet", np.abs(fr["front_foot"] - fr0["front_foot"]).max())
        if rear[kk]:
            _up(viol, "stance_feet", np.abs(fr["rear_foot"] - fr0["rear_foot"]).max())
        if k >= 1:
            for name, stance in (("front_foot", front[k - 1]), ("rear_foot", rear[k - 1])):
                if not stance:
                    need = _terrain(fr[name][0], box) + r + (cfg.clearance if k < n else 0.0)
                    _up(viol, "clearance", need - fr[name][1])
            for name in ("front_knee", "rear_knee"):
                _up(viol, "clearance",
                    _terrain(fr[name][0], box) + params.thigh_capsule_radius + cfg.clearance - fr[name][1])
            R = np.array([[np.cos(Q[k, 2]), np.sin(Q[k, 2])], [-np.sin(Q[k, 2]), np.cos(Q[k, 2])]])
            hx, hz = params.trunk_box[0] / 2, params.trunk_box[2] / 2
            for sx, sz in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                c = Q[k, :2] + R @ np.array([sx * hx, sz * hz])
                _up(viol, "clearance", _terrain(c[0], box) + cfg.clearance - c[1])


def _check_bounds(viol: dict, ref: Reference, cfg: TOConfig, task: JumpTask, params: robot.RobotParams) -> None:
    """Initial state, final target, joint angle/speed, pitch, torque and motor-voltage limits."""
    lo_q, hi_q = legs.sagittal_joint_limits(params)
    Q, Vv = ref.q, ref.v
    q0 = np.r_[0.0, cfg.start_height, 0.0, initial_posture(cfg, params)]
    _up(viol, "initial", max(np.abs(Q[0] - q0).max(), np.abs(Vv[0]).max()))
    ql = landing_posture(cfg, params)
    _up(viol, "final_target", max(abs(ref.body[-1, 0] - ref.body[0, 0] - task.x),
                                  abs(Q[-1, 1] - (task.surface + cfg.landing_height)), abs(Q[-1, 2] - task.pitch),
                                  np.abs(Q[-1, 3:] - ql).max()))
    _up(viol, "joint_angle", max((lo_q - Q[:, 3:]).max(), (Q[:, 3:] - hi_q).max()))
    _up(viol, "joint_speed", (np.abs(Vv[:, 3:]) - params.per_sagittal(params.joint_speed_limit)).max())
    _up(viol, "pitch", np.abs(Q[:, 2]).max() - cfg.max_pitch)
    _up(viol, "torque", (np.abs(ref.tau) - cfg.torque_margin * 2 * params.per_sagittal(params.torque_limit)).max())
    rho, sigma = params.per_sagittal(params.rho_kind), params.per_sagittal(params.sigma_kind)
    for vv in (Vv[:-1, 3:], Vv[1:, 3:]):
        _up(viol, "voltage", np.abs(rho * ref.tau / 2 + sigma * vv).max() - params.battery_voltage)


def integrate(ref: Reference, params: robot.RobotParams | None = None,
              one_step: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Re-simulate the 2D dynamics (Pinocchio ABA, semi-implicit Euler) with the solution's torques and forces.

    ``one_step``: restart every step from the solution's knot (each step's prediction of the next knot);
    otherwise integrate open loop from the initial state (round-off grows through the unstable stance).
    """
    import pinocchio as pin

    pm = robot.sagittal_model(params)
    pd = pm.createData()
    fid = {k: pm.getFrameId(k) for k in ("front_foot", "rear_foot")}
    q, v = ref.q[0].copy(), ref.v[0].copy()
    Q, Vv = [q.copy()], [v.copy()]
    for k in range(len(ref.f)):
        pin.computeJointJacobians(pm, pd, q)
        pin.framesForwardKinematics(pm, pd, q)
        Jf = pin.getFrameJacobian(pm, pd, fid["front_foot"], pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
        Jr = pin.getFrameJacobian(pm, pd, fid["rear_foot"], pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
        tau = np.r_[np.zeros(3), ref.tau[k]] + Jf.T @ ref.f[k, :2] + Jr.T @ ref.f[k, 2:]
        a = pin.aba(pm, pd, q, v, tau)
        v = v + ref.dt * a
        q = q + ref.dt * v
        Q.append(q.copy())
        Vv.append(v.copy())
        if one_step:
            q, v = ref.q[k + 1].copy(), ref.v[k + 1].copy()
    return np.array(Q), np.array(Vv)
