"""Independent check of the learner's QP solution: every constraint family re-derived with this module's own code.

Nothing here reads the QP's matrices. From the trial log, the solution z (through the variable
layout), the learner's model and the rows' own metadata (family, instant, leg), each family the QP
holds is re-checked, and a family without a check here is an error:

* swing legs: zero force where the schedule has no stance; force bounds f_min <= f_z <= f_max;
  friction |f_x| <= mu f_z (:func:`check_force_profile`);
* torque/voltage: per motor tau = -J(q)^T R^T f / 2 with the controller's own Jacobian kernel
  (:func:`jumpilc_core.control.leg_jacobian`), within the torque limit, and V = rho tau + sigma qd
  within the battery band (a relaxed row may stay as far outside as u_k, on the same side);
* SRB dynamics: the solution's Delta x_t equals this module's own forward simulation of the
  single-rigid-body model under Delta u (:func:`srb_prediction`: feet from the logged joints by
  planar leg kinematics, accelerations summed by cumulative sums), residual in SI units;
* leg reach and knee clearance: the QP's rows are first-order models at trial k, so the check
  re-derives that first-order model from its own nonlinear geometry (hip of the moved body by a
  rigid transform; knee by the intersection of the thigh and calf circles, in the world frame),
  differentiated numerically, and evaluates it at the simulated Delta x;
* row coverage: the rows' metadata covers exactly the instants, legs, motors and sides the
  schedule and the configuration require (missing or extra rows count as violations).

All violations are >= 0 and in the family's unit (N, N*m, V, m, rad, m/s); the update accepts a
solution only if every one is within ``ILCConfig.check_tol`` (1e-6).
"""

from __future__ import annotations

import numpy as np

from .. import control, robot, srb, trial
from .config import ILCConfig, ILCError, Schedule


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


# ============================================================================================
# The SRB prediction, re-derived
# ============================================================================================
def _sagittal_feet(log: trial.TrialLog, n: int, g: robot.LegGeometry) -> np.ndarray:
    """(n, 2 legs, 2) world (x, z) of the front and rear foot centres: left/right mean joint angles, planar legs."""
    q = log.q[:n].reshape(n, 4, 3)
    th = log.pitch[:n]
    c, s = np.cos(th), np.sin(th)
    out = np.empty((n, 2, 2))
    for i, (pair, (a, b)) in enumerate((("front", (0, 1)), ("rear", (2, 3)))):
        q1 = 0.5 * (q[:, a, 1] + q[:, b, 1])
        q12 = q1 + 0.5 * (q[:, a, 2] + q[:, b, 2])
        bx = g.hip_x[pair] - g.thigh_length * np.sin(q1) - g.calf_length * np.sin(q12)
        bz = g.hip_z[pair] - g.thigh_length * np.cos(q1) - g.calf_length * np.cos(q12)
        out[:, i, 0] = log.base_pos[:n, 0] + c * bx + s * bz
        out[:, i, 1] = log.base_pos[:n, 2] - s * bx + c * bz
    return out


def srb_prediction(log: trial.TrialLog, du: np.ndarray, sched: Schedule, model: srb.SRBParams,
                   params: robot.RobotParams | None = None) -> np.ndarray:
    """Delta x_t (t = 0..N_c; (N_c + 1, 6)) of the SRB model under Delta u (N_c, 4), feet where trial k had them.

    m dv = (f_front + f_rear) dt, I d(pitch rate) = sum_i (r_iz f_ix - r_ix f_iz) dt (pitch nose-down),
    dp = v dt; first order at the log's 1 ms, gravity cancels in the difference.
    """
    n_c, dt = sched.n_c, sched.dt
    r = _sagittal_feet(log, n_c, robot.leg_geometry(params))
    r[..., 0] -= log.x[:n_c, None]
    r[..., 1] -= log.z[:n_c, None]
    fx, fz = du[:, 0::2], du[:, 1::2]  # (n_c, 2 legs)
    acc = np.stack([fx.sum(axis=1) / model.mass, fz.sum(axis=1) / model.mass,
                    (r[..., 1] * fx - r[..., 0] * fz).sum(axis=1) / model.inertia], axis=1)
    vel = np.vstack([np.zeros(3), np.cumsum(dt * acc, axis=0)])
    pos = np.vstack([np.zeros(3), np.cumsum(dt * vel[:-1], axis=0)])
    return np.hstack([pos, vel])


# ============================================================================================
# Leg workspace, re-derived
# ============================================================================================
def _moved_hip(log: trial.TrialLog, t: np.ndarray, dx: np.ndarray, pair: str, g: robot.LegGeometry) -> np.ndarray:
    """World (x, z) of the ``pair`` hip of the body moved by dx (len(t), 3): CoM + R(pitch + dpitch) (hip - CoM)_trunk."""
    c0, s0 = np.cos(log.pitch[t]), np.sin(log.pitch[t])
    wx, wz = log.x[t] - log.base_pos[t, 0], log.z[t] - log.base_pos[t, 2]  # origin -> CoM, world
    vx = g.hip_x[pair] - (c0 * wx - s0 * wz)  # CoM -> hip in the trunk frame (R^T applied to the world vector)
    vz = g.hip_z[pair] - (s0 * wx + c0 * wz)
    c, s = np.cos(log.pitch[t] + dx[:, 2]), np.sin(log.pitch[t] + dx[:, 2])
    return np.stack([log.x[t] + dx[:, 0] + c * vx + s * vz, log.z[t] + dx[:, 1] - s * vx + c * vz], axis=1)


def _first_order(f, dx: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """f(0) + grad f(0) . dx per row, grad by central differences of step h (f maps (rows, 3) -> (rows,))."""
    zero = np.zeros_like(dx)
    out = f(zero)
    for j in range(3):
        d = np.zeros_like(dx)
        d[:, j] = h
        out = out + (f(d) - f(-d)) / (2 * h) * dx[:, j]
    return out


def _leg_rows(problem, family: str, leg: int) -> np.ndarray:
    """Instants of the problem's rows of ``family`` for 2D leg ``leg`` (from the rows' metadata)."""
    m = problem.rows_of(family) & (problem.meta["leg"] == leg)
    return problem.meta["t"][m]


def reach_violation(problem, log: trial.TrialLog, dx: np.ndarray, margin: float,
                    params: robot.RobotParams | None = None) -> float:
    """Largest excess (m) of the first-order hip-to-foot distance over the leg's reach minus ``margin``."""
    g = robot.leg_geometry(params)
    q2 = g.calf_range[1]  # the most extended calf angle the joint allows
    d_max = float(np.hypot(g.calf_length * np.sin(q2), g.thigh_length + g.calf_length * np.cos(q2)))
    feet = _sagittal_feet(log, problem.layout.n_c, g)
    worst = 0.0
    for i, pair in ((0, "front"), (1, "rear")):
        t = _leg_rows(problem, "leg reach", i)
        if len(t):
            dist = _first_order(lambda d: np.linalg.norm(_moved_hip(log, t, d, pair, g) - feet[t, i], axis=1), dx[t, :3])
            worst = max(worst, float((dist - (d_max - margin)).max()))
    return worst


def _knee(hip: np.ndarray, foot: np.ndarray, l1: float, l2: float, branch: np.ndarray) -> np.ndarray:
    """World (x, z) of the knee: the intersection of the thigh circle (hip, l1) and the calf circle (foot, l2)."""
    d = foot - hip
    dist = np.linalg.norm(d, axis=1)
    e = d / dist[:, None]
    a = (l1 ** 2 - l2 ** 2 + dist ** 2) / (2 * dist)
    h = np.sqrt(np.maximum(l1 ** 2 - a ** 2, 0.0))
    normal = np.stack([-e[:, 1], e[:, 0]], axis=1)
    return hip + a[:, None] * e + (branch * h)[:, None] * normal


def knee_violation(problem, log: trial.TrialLog, dx: np.ndarray, margin: float,
                   params: robot.RobotParams | None = None) -> float:
    """Largest depth (m) of the first-order knee (thigh capsule) height below the foot's ground plus ``margin``."""
    p = params or robot.RobotParams.default()
    g = robot.leg_geometry(params)
    l1, l2 = g.thigh_length, g.calf_length
    feet = _sagittal_feet(log, problem.layout.n_c, g)
    q = log.q.reshape(len(log), 4, 3)
    worst = 0.0
    for i, pair, (a, b) in ((0, "front", (0, 1)), (1, "rear", (2, 3))):
        t = _leg_rows(problem, "knee clearance", i)
        if not len(t):
            continue
        hip0, foot = _moved_hip(log, t, np.zeros((len(t), 3)), pair, g), feet[t, i]
        q1 = 0.5 * (q[t, a, 1] + q[t, b, 1])  # the measured knee picks the circles' intersection
        c, s = np.cos(log.pitch[t]), np.sin(log.pitch[t])
        kb = np.stack([g.hip_x[pair] - l1 * np.sin(q1), g.hip_z[pair] - l1 * np.cos(q1)], axis=1)
        knee0 = np.stack([log.base_pos[t, 0] + c * kb[:, 0] + s * kb[:, 1],
                          log.base_pos[t, 2] - s * kb[:, 0] + c * kb[:, 1]], axis=1)
        up = _knee(hip0, foot, l1, l2, np.ones(len(t)))
        down = _knee(hip0, foot, l1, l2, -np.ones(len(t)))
        branch = np.where(np.linalg.norm(up - knee0, axis=1) <= np.linalg.norm(down - knee0, axis=1), 1.0, -1.0)
        height = _first_order(lambda d: _knee(_moved_hip(log, t, d, pair, g), foot, l1, l2, branch)[:, 1], dx[t, :3])
        floor = foot[:, 1] - p.foot_radius + p.thigh_capsule_radius + margin
        worst = max(worst, float((floor - height).max()))
    return worst


# ============================================================================================
# Row coverage and the whole check
# ============================================================================================
def _expected_rows(family: str, sched: Schedule) -> set:
    """The (t, leg, motor, side) rows the schedule requires of ``family``."""
    mask = sched.stance_mask()
    if family in ("leg reach", "knee clearance"):
        return {(int(t), i, -1, 1) for i, _, end in sched.stance_legs() for t in range(1, end)}
    if family == "friction":
        return {(int(t), p, -1, sd) for p in (0, 1) for t in np.flatnonzero(mask[:, 2 * p]) for sd in (1, -1)}
    if family == "torque/voltage":
        return {(int(t), leg // 2, 3 * leg + j, sd) for leg in range(4) for t in np.flatnonzero(mask[:, 2 * (leg // 2)])
                for j in range(3) for sd in (1, -1)}
    raise ILCError(f"no independent check for the QP row family {family!r}")


def row_coverage(problem, sched: Schedule, cfg: ILCConfig) -> float:
    """Number of rows missing from, or extra in, the problem against what the schedule and config require."""
    wanted = ["friction", "torque/voltage"] + [f for f, m in (("leg reach", cfg.reach_margin),
                                                              ("knee clearance", cfg.knee_margin)) if m is not None]
    fam = np.array(problem.families)
    bad = sum(1 for f in set(problem.families) if f not in wanted)
    for f in wanted:
        m = fam == f
        have = set(zip(*(problem.meta[k][m].tolist() for k in ("t", "leg", "motor", "side"))))
        bad += len(have ^ _expected_rows(f, sched))
    n_chain = len(problem.layout.chain)
    bad += abs(problem.Aeq.shape[0] - 6 * n_chain) // 6  # one 6-row block per instant of the state chain
    return float(bad)


CHECKED = {"force bounds": ("normal_force",), "friction": ("friction",), "torque/voltage": ("torque", "voltage"),
           "SRB dynamics": ("srb_dynamics",), "leg reach": ("leg_reach",), "knee clearance": ("knee_clearance",)}
"""QP row family -> the check's keys (plus "swing_zero" and "row_coverage", always)."""


def check_solution(problem, z: np.ndarray, u_k: np.ndarray, log: trial.TrialLog, sched: Schedule, cfg: ILCConfig,
                   model: srb.SRBParams, params: robot.RobotParams | None = None,
                   relaxed: bool = False) -> tuple[dict, np.ndarray]:
    """Largest violation per check key (see :data:`CHECKED`) of solution ``z``, and the re-derived Delta x (N_c+1, 6).

    ``relaxed``: the band rows were relaxed to u_k's own side (:mod:`jumpilc_core.ilc.solve`).
    """
    missing = [f for f in problem.all_families if f not in CHECKED]
    if missing:
        raise ILCError(f"no independent check for the QP row families {missing}")
    lay = problem.layout
    u_next = u_k + lay.input_change(z)
    u_next[~sched.stance_mask()] = 0.0
    checks = check_force_profile(u_next, log, sched, cfg, params, u_relax=u_k if relaxed else None)
    dx = srb_prediction(log, u_next - u_k, sched, model, params)
    checks["srb_dynamics"] = float(np.abs(lay.state_change(z) - dx[lay.chain]).max())
    if "leg reach" in problem.families:
        checks["leg_reach"] = max(0.0, reach_violation(problem, log, dx, cfg.reach_margin, params))
    if "knee clearance" in problem.families:
        checks["knee_clearance"] = max(0.0, knee_violation(problem, log, dx, cfg.knee_margin, params))
    checks["row_coverage"] = row_coverage(problem, sched, cfg)
    return checks, dx
