"""Independent check of the learner's QP solution: constraint violations recomputed from the log with its own code."""

from __future__ import annotations

import numpy as np

from .. import control, robot, trial
from .config import ILCConfig, Schedule


def check_force_profile(u: np.ndarray, log: trial.TrialLog, sched: Schedule, cfg: ILCConfig,
                        params: robot.RobotParams | None = None, u_relax: np.ndarray | None = None) -> dict:
    """Largest violation (>= 0) per constraint family of force profile ``u`` (n_c, 4) for the next trial.

    Independent of the QP's matrices: loops over instants and uses the controller's own Jacobian
    kernel (:func:`jumpilc_core.control.leg_jacobian`) and rotation. With ``u_relax`` (the relaxed
    band of :func:`ilc_update`), a motor whose torque under ``u_relax`` is outside its torque or
    voltage band may stay as far outside as that, on the same side.
    """
    p = params or robot.RobotParams.default()
    desc = robot.load_description(params)
    g = robot.leg_geometry(params)
    ly = [desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS]
    mask = sched.stance_mask()
    viol = {"swing_zero": 0.0, "normal_force": 0.0, "friction": 0.0, "torque": 0.0, "voltage": 0.0}
    swing = np.abs(u[~mask]).max() if (~mask).any() else 0.0
    viol["swing_zero"] = float(swing)
    R_all = trial.quat_to_matrix(log.base_quat[: sched.n_c])
    J = np.empty((3, 3))
    for t in range(sched.n_c):
        for pair in (0, 1):
            if not mask[t, 2 * pair]:
                continue
            fx, fz = u[t, 2 * pair], u[t, 2 * pair + 1]
            viol["normal_force"] = max(viol["normal_force"], cfg.f_min - fz, fz - cfg.f_max)
            viol["friction"] = max(viol["friction"], abs(fx) - cfg.mu * fz)
            f_world = np.array([fx, 0.0, fz]) / 2
            for leg in ((0, 1) if pair == 0 else (2, 3)):
                q = log.q[t, 3 * leg:3 * leg + 3]
                control.leg_jacobian(q[0], q[1], q[2], ly[leg], g.thigh_length, g.calf_length, J)
                tau = -J.T @ (R_all[t].T @ f_world)
                qd = log.qd[t, 3 * leg:3 * leg + 3]
                t_hi = np.full(3, p.torque_limit)
                v_hi = np.full(3, p.battery_voltage)
                t_lo, v_lo = -t_hi, -v_hi
                if u_relax is not None:  # as far outside as the relaxed profile, on the same side
                    tau_r = -J.T @ (R_all[t].T @ (np.array([u_relax[t, 2 * pair], 0.0, u_relax[t, 2 * pair + 1]]) / 2))
                    volt_r = p.rho * tau_r + p.sigma * qd
                    t_hi, t_lo = np.maximum(t_hi, tau_r), np.minimum(t_lo, tau_r)
                    v_hi, v_lo = np.maximum(v_hi, volt_r), np.minimum(v_lo, volt_r)
                viol["torque"] = max(viol["torque"], float(np.max(np.r_[tau - t_hi, t_lo - tau])))
                volt = p.rho * tau + p.sigma * qd
                viol["voltage"] = max(viol["voltage"], float(np.max(np.r_[volt - v_hi, v_lo - volt])))
    return {k: max(0.0, float(v)) for k, v in viol.items()}
