"""The three-stage iterative learning controller (paper Sec. III-D) and learning runs.

Design
------
Data flow: reference or skill -> command (joint reference + force profile u_k) -> trial (simulated
or hardware) -> trial log -> :func:`ilc_update` -> u_{k+1}. The update is a pure function of the
trial log, the current force profile, the body reference and the stage; it never sees simulator state.

The QP (sparse lifted form). Variables: the free input changes Delta_u (stance legs only, 1 ms,
t < N_c) and the predicted state changes Delta_x_1..N of the SRB model (:mod:`jumpilc_core.srb`)
with Delta_x_{t+1} = A Delta_x_t + B_{k,t} Delta_u_t as equality constraints. Cost:

    sum_{t in S_i} (e_{k,t} - Delta_x_t)^T Q^e (e_{k,t} - Delta_x_t) + Delta_u^T Q^u Delta_u,

e_{k,t} = x_ref,t - x_{k,t}, stage windows S1 = [1, N_c] (contact priority), S2 = [N_dc, N] (hybrid),
S3 = {N} (goal priority); 'whole' = [1, N] (the ILC-MPC baseline). It is the paper's compact QP
(W = 2(G^T Q^e G + Q^u), h = -2 G^T Q^e e) without forming G: eliminating Delta_x gives exactly that
QP (tested). Constraints on u_{k+1} = u_k + Delta_u: f_min <= f_z <= f_max and |f_x| <= mu f_z on
scheduled stance legs, zero force on swing legs and in flight (those entries are not variables),
and per motor the feed-forward torque T_{k,t} u_{k+1} (T = -J(q_{k,t})^T R_{k,t}^T / 2 per foot, the
controller's map) within the torque limit and the battery band at the measured joint speed
[(-V - sigma qd)/rho, (V - sigma qd)/rho]. Solved with qpsolvers + OSQP (tight tolerances,
polishing) or Clarabel; every constraint is then re-checked by independent code
(:func:`check_force_profile`). Default solver: Clarabel (interior point), because on this QP
(2000 input variables, 10^4 constraint rows) OSQP needed about 1000 ADMM iterations for 1e-6
accuracy in Stage III (0.3 s) and did not converge within 50000 in Stage I, while Clarabel solves
every stage to 1e-10 in 0.15-0.25 s; both give the same solution (tested).

Additions to the paper's QP, each measured necessary on our MuJoCo plant and each switchable in
:class:`ILCConfig` (:meth:`ILCConfig.paper_literal` switches them all off: the paper's QP as written):

* **The joint reference follows the learned forces** (``follow_reference``). With the joint PD
  (Kp 100, Kd 2) tracking a fixed q_d, a commanded force change barely reaches the ground: the PD
  pins the stance kinematics, and the take-off is stroke-limited (bench/ilc_sensitivity.py: +10 N
  commanded on the rear legs gave -1.4 N measured; the learner then stalled at e.g. 5 cm and 6 deg
  off after 20 trials). So, with the force update, the stance legs' reference moves by Delta q: the
  SRB-predicted body change Delta x_t put over the feet where trial k measured them, through the
  URDF leg's inverse kinematics (:func:`joint_reference_change`; the offset fades out over 60 ms
  after each leg's scheduled lift-off). The skill's joint reference is still reused for transfer
  (no new trajectory optimisation); the learner adapts it along with the forces.
* **Leg workspace** (``reach_margin``, ``knee_margin``): the predicted stance motion keeps each
  stance foot within the leg's reach at the calf-joint limit (:func:`reach_constraints`) and each
  knee above the ground (:func:`knee_constraints`), both linearised at trial k. Without the first,
  the foot leaves the ground before the schedule and the fixed-schedule SRB model no longer holds;
  without the second, the deeper crouch that a longer or higher jump asks for puts the knees on the
  ground (box (50, 20) cm from the 40 cm skill: knee contact in all 8 trials it took).
* **Stance trust region** (``stance_trust``): a small weight on the predicted stance-motion change
  (x, z, pitch per 1 ms instant) keeps each step near the motion the legs just showed they can make.
* **Errors after an early touch-down from the flight model** (``ballistic_after_touchdown``,
  :func:`learning_errors`): a trial that lands before N is measured at N in its landing (legs
  compressing, impact pitch rates of several rad/s), which no force profile can steer through the
  SRB flight model; the learner continues the last airborne state ballistically instead. Summary
  errors stay as measured at N. Without it, transfer from the 40 cm skill stalled at about 5 cm on
  forward 60 cm (the goal-stage cost was dominated by the impact pitch rate).
* **A moved target gets the matching final velocity** (:meth:`Start.target_state`): the final
  velocities change by the position change over the scheduled flight time.
* **Band relaxed where trial k's speeds leave it empty**: if u_k itself is outside some motor's
  battery band at the joint speeds trial k reached (near lift-off, where back-EMF leaves a fast calf
  no driving torque), the strict QP is infeasible; it is then re-solved with those rows allowed to
  stay as far outside as u_k, on the same side (``band_rows_relaxed`` in the report), and checked
  with the same allowance.

Q^u is per ``qu_dt`` = 10 ms of force (the paper's reference grid) and scaled to the 1 ms samples
(:meth:`ILCConfig.qu_at`), so the cost of a profile does not depend on its resolution. Its default is
3e-6, not the paper's 1e-5: with 1e-5 the goal stage corrects only a fifth to a third of the error
per trial on our plant. The value was chosen on tasks outside the acceptance set: forward 45 and
55 cm, box (60, 10) cm, forward 60 cm on soft ground from the 40 cm skill, and box (60, 30) cm from
the 60 cm skill. 1e-5, 5e-6, 3.3e-6 and 2e-6 were compared, and smaller was faster on all of them.
On targets far from the skill (box (50, 40) and (60, 30) cm, forward 70 cm from the 40 cm skill),
the smaller values were less stable, so the default is not the smallest value tried. ``--qu`` sets
it; ``--paper-literal`` uses 1e-5 per 1 ms sample.

Runs (:func:`learn`): a folder with ``config.json``, ``commands/trial_NNN.npz`` (what each trial
executed: joint reference and forces), ``trials/trial_NNN.npz`` (trial logs), ``forces/u_NNN.npy``
(each trial's force profile), ``updates.json`` (QP reports) and ``summary.json``; atomic writes,
nothing overwritten, a killed run resumes from its last complete trial with identical results.
Errors reported as actual minus target at t = N (the paper's figures): e_x, e_z (cm), e_theta (deg).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import control, files, robot, srb, trial

STAGES = {1: "contact priority", 2: "hybrid", 3: "goal priority", 0: "whole trajectory"}


class ILCError(RuntimeError):
    """A learning update failed (infeasible QP, solver failure, constraint violation)."""


@dataclass(frozen=True)
class ILCConfig:
    """Settings of the learner (SI units; weights as in the paper)."""

    stage1_trials: int = 5
    stage2_trials: int = 5
    qe: tuple[float, ...] = (1.0, 3.0, 3.0, 0.01, 0.01, 0.01)
    qu: float = 3e-6  # per qu_dt of force; the paper: 1e-5 (module docstring: why lower, and what it changes)
    qu_dt: float = 0.01  # s: Q^u weighs one force sample of this length (the paper's 10 ms grid; see docstring)
    mu: float = 0.6
    f_min: float = 5.0  # N per 2D leg (two feet)
    f_max: float = 500.0
    tol_x: float = 0.01
    tol_z: float = 0.02
    tol_pitch: float = float(np.deg2rad(2.0))
    solver: str = "clarabel"  # or "osqp" (see the module docstring for why Clarabel is the default)
    check_tol: float = 1e-6
    stages: str = "three"  # 'three' (proposed), 'goal' (Stage III only: skills), 'whole' (ILC-MPC)
    follow_reference: bool = True  # joint reference follows the learned forces (see the module docstring)
    follow_blend_s: float = 0.06  # s after each leg's scheduled lift-off over which the offset fades out
    reach_margin: float | None = 0.003  # m inside the leg's reach for the predicted stance motion; None: off
    stance_trust: float = 0.05  # weight on the predicted stance-motion change (x, z, pitch) per instant
    knee_margin: float | None = 0.005  # m of knee clearance above the ground for the predicted stance; None: off
    ballistic_after_touchdown: bool = True  # errors after an early touch-down from the flight model (learning_errors)

    def stage(self, k: int) -> int:
        """Stage of the update after trial ``k`` (1-based): 1, 2, 3, or 0 for the whole-trajectory window."""
        if self.stages == "whole":
            return 0
        if self.stages == "goal":
            return 3
        if k <= self.stage1_trials:
            return 1
        if k <= self.stage1_trials + self.stage2_trials:
            return 2
        return 3

    def paper_literal(self) -> "ILCConfig":
        """This config with the four additions switched off: the paper's QP as written (module docstring)."""
        return dataclasses.replace(self, qu=1e-5, follow_reference=False, reach_margin=None, knee_margin=None, stance_trust=0.0,
                                   qu_dt=0.001, ballistic_after_touchdown=False)

    def qu_at(self, dt: float) -> float:
        """Q^u per force sample of length ``dt`` (s): the cost of a profile does not depend on its resolution."""
        return self.qu * dt / self.qu_dt

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Schedule:
    """Sample counts at 1 ms: all-leg contact ``n_dc``, end of contact ``n_c``, evaluation instant ``n``."""

    n_dc: int
    n_c: int
    n: int
    dt: float = 0.001

    @classmethod
    def of(cls, command: control.JumpCommand) -> "Schedule":
        """The schedule of a command."""
        dt = command.u_dt
        return cls(int(round(command.t_dc / dt)), int(round(command.t_contact / dt)), command.n_eval, dt)

    def window(self, stage: int) -> np.ndarray:
        """Instants t (1..N) whose errors the stage weighs."""
        return {1: np.arange(1, self.n_c + 1), 2: np.arange(self.n_dc, self.n + 1), 3: np.array([self.n]),
                0: np.arange(1, self.n + 1)}[stage]

    def stance_mask(self) -> np.ndarray:
        """(n_c, 4) True where u may be non-zero: front legs during all-leg contact, rear legs in contact."""
        m = np.zeros((self.n_c, 4), bool)
        m[: self.n_dc, :2] = True
        m[:, 2:] = True
        return m


# ============================================================================================
# Torque map and constraint check
# ============================================================================================
def torque_map(log: trial.TrialLog, n_c: int, params: robot.RobotParams | None = None) -> np.ndarray:
    """(n_c, 4 legs, 3 joints, 2) coefficients C with tau_ff[leg] = C[leg] @ (u_pair_x, u_pair_z), N*m per N.

    The controller's map: each foot gets half its pair's force, tau = -J(q)^T R^T (u/2), with the
    log's measured joint angles and trunk orientation (vectorised numpy; the kernel is in control).
    """
    desc = robot.load_description(params)
    g = robot.leg_geometry(params)
    l1, l2 = g.thigh_length, g.calf_length
    R = trial.quat_to_matrix(log.base_quat[:n_c])  # world <- trunk
    out = np.empty((n_c, 4, 3, 2))
    q = log.q[:n_c].reshape(n_c, 4, 3)
    for leg_i, leg in enumerate(robot.LEGS):
        ly = desc.joint(f"{leg}_thigh_joint").xyz[1]
        q0, q1, q2 = q[:, leg_i, 0], q[:, leg_i, 1], q[:, leg_i, 2]
        s0, c0, s1, c1 = np.sin(q0), np.cos(q0), np.sin(q1), np.cos(q1)
        s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
        pz = -l1 * c1 - l2 * c12
        J = np.zeros((n_c, 3, 3))
        J[:, 1, 0] = -s0 * ly - c0 * pz
        J[:, 2, 0] = c0 * ly - s0 * pz
        d1x, d1z, d2x, d2z = -l1 * c1 - l2 * c12, l1 * s1 + l2 * s12, -l2 * c12, l2 * s12
        J[:, 0, 1], J[:, 1, 1], J[:, 2, 1] = d1x, -s0 * d1z, c0 * d1z
        J[:, 0, 2], J[:, 1, 2], J[:, 2, 2] = d2x, -s0 * d2z, c0 * d2z
        M = -0.5 * np.einsum("tji,tkj->tik", J, R)  # -J^T R^T / 2 : (n_c, 3 joints, 3 world axes)
        out[:, leg_i] = M[:, :, [0, 2]]
    return out


def torque_bounds(log: trial.TrialLog, n_c: int, params: robot.RobotParams | None = None):
    """(lo, hi) per motor (n_c, 12), N*m: torque limit and battery band at the log's joint speeds."""
    p = params or robot.RobotParams.default()
    qd = log.qd[:n_c]
    lo = np.maximum(-p.torque_limit, (-p.battery_voltage - p.sigma * qd) / p.rho)
    hi = np.minimum(p.torque_limit, (p.battery_voltage - p.sigma * qd) / p.rho)
    return lo, np.maximum(hi, lo)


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
# The update
# ============================================================================================
def input_constraints(log: trial.TrialLog, uk: np.ndarray, sched: Schedule, cfg: ILCConfig,
                      params: robot.RobotParams | None = None):
    """Constraints on the free input changes: (G, h, lb, ub, families) with G du <= h and lb <= du <= ub.

    Columns are the free entries of u (stance legs, t-major); rows: friction cone (2 per stance leg
    and instant) and per-motor feed-forward torque within the torque limit and battery band (2 per
    motor of a stance leg and instant); bounds: f_min <= f_z <= f_max. ``families`` names each row.
    """
    import scipy.sparse as sp

    n_c = sched.n_c
    mask = sched.stance_mask()
    free = np.flatnonzero(mask.ravel())
    nu = len(free)
    col_of = -np.ones(n_c * 4, int)
    col_of[free] = np.arange(nu)
    G_rows, G_cols, G_vals, h, families = [], [], [], [], []
    r = 0
    lb = np.full(nu, -np.inf)
    ub = np.full(nu, np.inf)

    def add_rows(cx, cz, ax, az, rhs, family):
        nonlocal r
        k = len(rhs)
        G_rows.extend([r + np.arange(k)] * 2)
        G_cols.extend([cx, cz])
        G_vals.extend([ax, az])
        h.append(rhs)
        families.extend([family] * k)
        r += k

    for pair in (0, 1):
        ts = np.flatnonzero(mask[:, 2 * pair])
        cx, cz = col_of[4 * ts + 2 * pair], col_of[4 * ts + 2 * pair + 1]
        ux, uz = uk[ts, 2 * pair], uk[ts, 2 * pair + 1]
        lb[cz] = cfg.f_min - uz
        ub[cz] = cfg.f_max - uz
        for sgn in (1.0, -1.0):  # sgn*ux - mu*uz <= 0
            add_rows(cx, cz, np.full(len(ts), sgn), np.full(len(ts), -cfg.mu), -(sgn * ux - cfg.mu * uz), "friction")
    C = torque_map(log, n_c, params)
    lo, hi = torque_bounds(log, n_c, params)
    for leg in range(4):
        pair = 0 if leg < 2 else 1
        ts = np.flatnonzero(mask[:, 2 * pair])
        cx, cz = col_of[4 * ts + 2 * pair], col_of[4 * ts + 2 * pair + 1]
        ux, uz = uk[ts, 2 * pair], uk[ts, 2 * pair + 1]
        for j in range(3):
            ax, az = C[ts, leg, j, 0], C[ts, leg, j, 1]
            tau_k = ax * ux + az * uz
            for sgn, bound in ((1.0, hi[ts, 3 * leg + j]), (-1.0, -lo[ts, 3 * leg + j])):
                add_rows(cx, cz, sgn * ax, sgn * az, bound - sgn * tau_k, "torque/voltage")
    G = sp.csc_matrix((np.concatenate(G_vals), (np.concatenate(G_rows), np.concatenate(G_cols))), shape=(r, nu))
    return G, np.concatenate(h), lb, ub, families


def _com_in_trunk(log: trial.TrialLog, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) of the trunk CoM in the trunk frame at instants t, m (world = origin + R b, pitch nose-down)."""
    c, s = np.cos(log.pitch[t]), np.sin(log.pitch[t])
    wx, wz = log.x[t] - log.base_pos[t, 0], log.z[t] - log.base_pos[t, 2]
    return c * wx - s * wz, s * wx + c * wz


def reach_constraints(log: trial.TrialLog, sched: Schedule, margin: float,
                      params: robot.RobotParams | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linearised leg-reach limits on the predicted state change: rows (t, c, r) with c . Delta_x_t[:3] <= r.

    For every scheduled stance instant 1 <= t < end of each 2D leg, the hip-to-foot distance of the
    predicted body (feet where trial k measured them) stays ``margin`` (m) inside the leg's reach at
    the calf-joint limit: n_t . (Delta_p + d hip/d pitch Delta_pitch) <= d_max - margin - |h_t|, with
    h_t the measured hip-to-foot vector and n_t = h_t / |h_t| (world x, z). Without it the learner can
    ask for a stance motion the leg cannot make, and the foot leaves the ground before the schedule.
    """
    g = robot.leg_geometry(params)
    l1, l2 = g.thigh_length, g.calf_length
    d_max = float(np.sqrt(l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * np.cos(g.calf_range[1])))
    feet = srb.foot_positions(log, params)
    T, C, R = [], [], []
    for i, (pair, end) in enumerate((("front", sched.n_dc), ("rear", sched.n_c))):
        t = np.arange(1, end)
        c, s = np.cos(log.pitch[t]), np.sin(log.pitch[t])
        dbx, dbz = _com_in_trunk(log, t)
        vx, vz = g.hip_x[pair] - dbx, g.hip_z[pair] - dbz  # CoM -> hip, trunk frame
        hx = log.x[t] + c * vx + s * vz - feet[t, i, 0]
        hz = log.z[t] - s * vx + c * vz - feet[t, i, 1]
        dist = np.hypot(hx, hz)
        nx, nz = hx / dist, hz / dist
        dthx, dthz = -s * vx + c * vz, -c * vx - s * vz  # d hip_world / d pitch
        T.append(t)
        C.append(np.stack([nx, nz, nx * dthx + nz * dthz], axis=1))
        R.append(d_max - margin - dist)
    return np.concatenate(T), np.concatenate(C), np.concatenate(R)


def knee_heights(log: trial.TrialLog, t: np.ndarray, dx: np.ndarray, pair: str, foot: np.ndarray,
                 params: robot.RobotParams | None = None) -> np.ndarray:
    """World z (m) of the ``pair`` knee at instants t with the body moved by dx (len(t), 3: x, z, pitch), foot fixed."""
    g = robot.leg_geometry(params)
    dbx, dbz = _com_in_trunk(log, t)
    th = log.pitch[t] + dx[:, 2]
    c, s = np.cos(th), np.sin(th)
    ox = log.x[t] + dx[:, 0] - (c * dbx + s * dbz)
    oz = log.z[t] + dx[:, 1] - (-s * dbx + c * dbz)
    rx, rz = foot[:, 0] - ox, foot[:, 1] - oz
    q1, _ = g.inverse(pair, c * rx - s * rz, s * rx + c * rz)
    kx, kz = g.hip_x[pair] - g.thigh_length * np.sin(q1), g.hip_z[pair] - g.thigh_length * np.cos(q1)
    return oz - s * kx + c * kz


def knee_constraints(log: trial.TrialLog, sched: Schedule, margin: float,
                     params: robot.RobotParams | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linearised knee clearance on the predicted state change: rows (t, c, r) with c . Delta_x_t[:3] <= r.

    For every scheduled stance instant of each 2D leg, the knee (thigh capsule) of the predicted
    body, with the foot where trial k measured it and the leg posture from the inverse kinematics,
    stays ``margin`` (m) above the ground under the foot (foot centre minus foot radius): the deep
    crouch a longer jump asks for must not put the knees on the ground. Derivatives by central
    differences of :func:`knee_heights` (1e-5 m, rad).
    """
    p = params or robot.RobotParams.default()
    feet = srb.foot_positions(log, params)
    T, C, R = [], [], []
    h = 1e-5
    for i, (pair, end) in enumerate((("front", sched.n_dc), ("rear", sched.n_c))):
        t = np.arange(1, end)
        foot = feet[t, i]
        z0 = knee_heights(log, t, np.zeros((len(t), 3)), pair, foot, params)
        grad = np.empty((len(t), 3))
        for j in range(3):
            d = np.zeros((len(t), 3))
            d[:, j] = h
            grad[:, j] = (knee_heights(log, t, d, pair, foot, params)
                          - knee_heights(log, t, -d, pair, foot, params)) / (2 * h)
        floor = foot[:, 1] - p.foot_radius + p.thigh_capsule_radius + margin
        T.append(t)
        C.append(-grad)
        R.append(z0 - floor)
    return np.concatenate(T), np.concatenate(C), np.concatenate(R)


def condensed_update(log: trial.TrialLog, u_k: np.ndarray, body_ref: np.ndarray, sched: Schedule, stage: int,
                     cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None) -> np.ndarray:
    """The paper's compact QP with the dense condensed Hessian W = 2(G^T Q^e G + Q^u), h = -2 G^T Q^e e.

    Same constraints as :func:`ilc_update`; slow at 1 ms (seconds), kept as the reference
    formulation for tests and benchmarks. Returns u_{k+1} (n_c, 4).
    """
    import qpsolvers
    import scipy.sparse as sp

    uk = np.asarray(u_k, float).reshape(sched.n_c, 4)
    mask = sched.stance_mask()
    free = np.flatnonzero(mask.ravel())
    e = learning_errors(log, body_ref, sched.n, cfg.ballistic_after_touchdown)
    B = srb.input_matrices(log, sched.n_c, model, sched.dt, params)
    win = sched.window(stage)
    G = srb.lifted_matrix(B, win, sched.dt)[:, :, free].reshape(-1, len(free))
    Q = np.tile(np.asarray(cfg.qe, float), len(win))
    W = 2 * (G.T @ (Q[:, None] * G) + cfg.qu_at(sched.dt) * np.eye(len(free)))
    h = -2 * G.T @ (Q * e[win].ravel())
    Gin, hin, lb, ub, _ = input_constraints(log, uk, sched, cfg, params)
    z = qpsolvers.solve_qp(sp.csc_matrix(W), h, Gin, hin, lb=lb, ub=ub, solver="clarabel")
    if z is None:
        raise ILCError(f"the condensed {STAGES[stage]} QP failed")
    du = np.zeros(sched.n_c * 4)
    du[free] = z
    return uk + du.reshape(sched.n_c, 4)


def body_errors(log: trial.TrialLog, body_ref: np.ndarray, n: int) -> np.ndarray:
    """e_{k,t} = x_ref,t - x_{k,t} for t = 0..n (n+1, 6); x measured from the trial's start."""
    x = log.body_state()[: n + 1].copy()
    if len(x) < n + 1:
        raise ILCError(f"trial log has {len(x)} samples, the schedule needs {n + 1}")
    x[:, 0] -= log.x[0]
    return body_ref[: n + 1] - x


def learning_errors(log: trial.TrialLog, body_ref: np.ndarray, n: int, ballistic: bool = True) -> np.ndarray:
    """The errors the learner uses (n+1, 6): :func:`body_errors`, continued ballistically after an early touch-down.

    The SRB model holds the robot in flight until t = N. When trial k touches down before N, the
    measured state after touch-down is the landing's (legs compressing, impact pitch rates), not
    anything the force profile can steer through the flight model; for t at or after the touch-down
    sample the state is replaced by the ballistic continuation of the last airborne sample (gravity
    on z, constant velocities otherwise). A trial that lands at or after N is unchanged.
    """
    e = body_errors(log, body_ref, n)
    td = log.touchdown_t
    if not ballistic or td is None or log.takeoff_t is None:
        return e
    i_td = int(np.searchsorted(log.t, td - 1e-9))
    if i_td > n or i_td < 1:
        return e
    x = log.body_state()[: n + 1].copy()
    x[:, 0] -= log.x[0]
    last = x[i_td - 1]
    s = log.t[i_td: n + 1] - log.t[i_td - 1]
    cont = np.empty((len(s), 6))
    cont[:, 0] = last[0] + last[3] * s
    cont[:, 1] = last[1] + last[4] * s - 0.5 * srb.GRAVITY * s ** 2
    cont[:, 2] = last[2] + last[5] * s
    cont[:, 3] = last[3]
    cont[:, 4] = last[4] - srb.GRAVITY * s
    cont[:, 5] = last[5]
    e[i_td:] = body_ref[i_td: n + 1] - cont
    return e


def ilc_update(log: trial.TrialLog, u_k: np.ndarray, body_ref: np.ndarray, sched: Schedule, stage: int,
               cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None,
               trial_index: int | None = None) -> tuple[np.ndarray, dict]:
    """One learning step: the next force profile u_{k+1} (n_c, 4) and a report (errors, solve time, checks)."""
    import qpsolvers
    import scipy.sparse as sp

    name = f"trial {trial_index}" if trial_index is not None else "this trial"
    t0 = time.perf_counter()
    n, n_c, dt = sched.n, sched.n_c, sched.dt
    e = learning_errors(log, body_ref, n, cfg.ballistic_after_touchdown)
    B = srb.input_matrices(log, n_c, model, dt, params)
    mask = sched.stance_mask()
    free = np.flatnonzero(mask.ravel())  # indices into u.ravel() (t-major, 4 columns)
    nu = len(free)
    col_of = -np.ones(n_c * 4, int)
    col_of[free] = np.arange(nu)
    win = sched.window(stage)
    Qe = np.asarray(cfg.qe, float)
    # chain of predicted state changes over the contact part of the window: Delta_x_t, t = t_a..N_c
    # leg-workspace limits need every stance instant
    t_a = 1 if (cfg.reach_margin, cfg.knee_margin) != (None, None) else int(min(win.min(), n_c))
    chain = np.arange(t_a, n_c + 1)
    nx = 6 * len(chain)
    ix = lambda t: nu + 6 * (np.asarray(t) - t_a)  # noqa: E731  column of Delta_x_t

    rows, cols, vals = [], [], []
    # Delta_x_{t_a} = G_{t_a} Delta_u: the lifted matrix's row block, built by recursion
    G = srb.lifted_matrix(B, [t_a], dt)[0][:, free]
    gr, gc = np.nonzero(G)
    rows.append(gr)
    cols.append(gc)
    vals.append(-G[gr, gc])
    for i in range(6):
        rows.append(np.array([i]))
        cols.append(np.array([ix(t_a) + i]))
        vals.append(np.array([1.0]))
    # chain: Delta_x_{t+1} - A Delta_x_t - B_t Delta_u_t = 0 for t = t_a..N_c-1
    tt = chain[:-1]
    r0 = 6 + 6 * (tt - t_a)
    for i in range(6):
        rows += [r0 + i, r0 + i]
        cols += [ix(tt + 1) + i, ix(tt) + i]
        vals += [np.ones(len(tt)), -np.ones(len(tt))]
    for i in range(3):
        rows.append(r0 + i)
        cols.append(ix(tt) + 3 + i)
        vals.append(-dt * np.ones(len(tt)))
    tb, ib, jb = np.nonzero(B[t_a:n_c])
    tb = tb + t_a
    keep = mask[tb, jb]
    tb, ib, jb = tb[keep], ib[keep], jb[keep]
    rows.append(6 + 6 * (tb - t_a) + ib)
    cols.append(col_of[4 * tb + jb])
    vals.append(-B[tb, ib, jb])
    n_eq = 6 * len(chain)
    Aeq = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n_eq, nu + nx))
    beq = np.zeros(n_eq)

    # cost: window instants in contact weigh their own Delta_x_t; flight instants weigh
    # A^(t - N_c) Delta_x_{N_c} (no input in flight), summed into one 6x6 block
    P = sp.lil_matrix((nu + nx, nu + nx))
    P.setdiag(np.r_[np.full(nu, 2 * cfg.qu_at(dt)), np.zeros(nx)])
    qvec = np.zeros(nu + nx)
    in_c = win[win <= n_c]
    for i in range(6):
        idx = ix(in_c) + i
        P[idx, idx] = 2 * Qe[i]
        qvec[idx] = -2 * Qe[i] * e[in_c, i]
    if cfg.stance_trust > 0:  # keep the stance motion near the one the trial showed the legs can make
        for i in range(3):
            idx = ix(chain) + i
            P[idx, idx] = P[idx, idx].toarray().ravel() + 2 * cfg.stance_trust
    fl = win[win > n_c]
    if len(fl):
        H = np.zeros((6, 6))
        g = np.zeros(6)
        Am = srb.state_matrix(dt)
        Apow = np.eye(6)
        want = set(fl.tolist())
        for t in range(n_c + 1, int(fl.max()) + 1):  # A^(t - N_c), one step at a time
            Apow = Am @ Apow
            if t in want:
                H += Apow.T @ np.diag(Qe) @ Apow
                g += Apow.T @ (Qe * e[t])
        blk = ix(n_c) + np.arange(6)
        P[np.ix_(blk, blk)] = P[np.ix_(blk, blk)].toarray() + 2 * H
        qvec[blk] += -2 * g
    P = P.tocsc()

    # inequalities on u_{k+1} = u_k + Delta_u (columns of Delta_u; the Delta_x columns are free)
    uk = np.asarray(u_k, float).reshape(n_c, 4)
    Gu, hin, lb_u, ub_u, families = input_constraints(log, uk, sched, cfg, params)
    Gin = sp.hstack([Gu, sp.csc_matrix((Gu.shape[0], nx))]).tocsc()
    if cfg.reach_margin is not None:
        rt, rc, rr = reach_constraints(log, sched, cfg.reach_margin, params)
        m = len(rt)
        Gx = sp.csc_matrix((rc.ravel(), (np.repeat(np.arange(m), 3), (ix(rt)[:, None] + np.arange(3)).ravel())),
                           shape=(m, nu + nx))
        Gin = sp.vstack([Gin, Gx]).tocsc()
        hin = np.r_[hin, rr]
        families = list(families) + ["leg reach"] * m
    if cfg.knee_margin is not None:
        rt, rc, rr = knee_constraints(log, sched, cfg.knee_margin, params)
        m = len(rt)
        Gx = sp.csc_matrix((rc.ravel(), (np.repeat(np.arange(m), 3), (ix(rt)[:, None] + np.arange(3)).ravel())),
                           shape=(m, nu + nx))
        Gin = sp.vstack([Gin, Gx]).tocsc()
        hin = np.r_[hin, rr]
        families = list(families) + ["knee clearance"] * m
    lb = np.r_[lb_u, np.full(nx, -np.inf)]
    ub = np.r_[ub_u, np.full(nx, np.inf)]
    if np.any(lb > ub + 1e-12):
        raise ILCError(f"{name}: normal-force bounds are empty (f_min > f_max)")
    build_s = time.perf_counter() - t0
    opts = {"osqp": dict(eps_abs=1e-9, eps_rel=1e-9, polishing=True, max_iter=200000, verbose=False),
            "clarabel": dict(tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10, verbose=False)}
    t1 = time.perf_counter()

    almost = {}  # Clarabel's reduced-accuracy iterate of the last attempt, if any (checked below like any other)

    def solve(solver, h):
        with warnings.catch_warnings():  # a failed attempt is handled (relaxed, retried or reported) below
            warnings.simplefilter("ignore", UserWarning)
            res = qpsolvers.solve_problem(qpsolvers.Problem(P, qvec, Gin, h, Aeq, beq, lb, ub), solver=solver,
                                          **opts.get(solver, {}))
        x = None if res.x is None else np.asarray(res.x, float)
        finite = x is not None and x.shape == (P.shape[0],) and np.all(np.isfinite(x))
        if not res.found and finite and solver == "clarabel" and str((res.extras or {}).get("status")) == "AlmostSolved":
            almost["x"] = x
        return x if res.found and finite else None

    ok = lambda zz: zz is not None  # noqa: E731
    used = cfg.solver
    z = solve(cfg.solver, hin)
    band = np.array([f == "torque/voltage" for f in families])
    relax = band & (hin < 0)
    n_relaxed = 0
    h_used = hin
    if not ok(z) and relax.any():
        # u_k itself is outside some motors' band at the speeds trial k reached (typically near
        # lift-off, where back-EMF leaves the motor no driving torque): those rows may stay as
        # far outside as u_k, on the same side, instead of failing the update (reported)
        n_relaxed = int(relax.sum())
        h_used = np.where(relax, 0.0, hin)
        z = solve(cfg.solver, h_used)
    if not ok(z):  # the interior-point solver can stall on badly scaled trials: the other solver once
        used = "osqp" if cfg.solver == "clarabel" else "clarabel"
        z = solve(used, h_used)
    if not ok(z) and "x" in almost:
        # both stalled short of their tolerances: Clarabel's "almost solved" iterate is used if it
        # passes the same independent constraint checks (1e-6) as any solution (reported)
        z, used = almost["x"], "clarabel (almost solved)"
    solve_s = time.perf_counter() - t1
    if not ok(z):
        # name the family that cannot be met at the current u_k (a quick feasibility probe)
        worst = families[int(np.argmin(hin))] if len(hin) else "unknown"
        raise ILCError(f"{name}: the {STAGES[stage]} QP failed with {cfg.solver} and {used} (infeasible or not "
                       f"converged); tightest constraint family at the current profile: {worst}")
    du = np.zeros(n_c * 4)
    du[free] = z[:nu]
    u_next = uk + du.reshape(n_c, 4)
    u_next[~mask] = 0.0
    checks = check_force_profile(u_next, log, sched, cfg, params, u_relax=uk if n_relaxed else None)
    bad = {k: v for k, v in checks.items() if v > cfg.check_tol}
    if bad:
        raise ILCError(f"{name}: the QP solution violates {', '.join(f'{k} by {v:.3g}' for k, v in bad.items())}")
    dxn = z[nu:].reshape(-1, 6)[-1].copy()  # Delta_x at N_c, carried through the flight
    dxn[:3] += (n - n_c) * dt * dxn[3:]
    report = {"stage": stage, "qp_build_s": build_s, "qp_solve_s": solve_s, "n_variables": int(nu + nx),
              "n_input_variables": int(nu), "checks": checks, "band_rows_relaxed": n_relaxed, "predicted_final_error": (dxn - e[n]).tolist(),
              "solver": used}
    return u_next, report


def joint_reference_change(log: trial.TrialLog, du: np.ndarray, sched: Schedule, model: srb.SRBParams,
                           params: robot.RobotParams | None = None, blend_s: float = 0.06) -> np.ndarray:
    """Delta q_d (n_c + blend, 4) at 1 ms, rad: stance legs follow the SRB-predicted body change of ``du``.

    The SRB model predicts the body's change Delta x_t (t <= N_c) under the force change; with each
    stance foot where trial k measured it, the leg angles that put the trunk there are found by the
    URDF leg's inverse kinematics (clamped to the calf range), and Delta q = q' - q is their change
    from trial k's measured posture. After each leg's scheduled lift-off (front: N_dc, rear: N_c)
    the offset fades linearly to zero over ``blend_s``. Logs only: feet, pose and joints as measured.
    """
    n_c, n_dc, dt = sched.n_c, sched.n_dc, sched.dt
    B = srb.input_matrices(log, n_c, model, dt, params)
    dx = srb.predict_state_change(B, np.asarray(du, float).reshape(n_c, 4), n_c, dt)
    g = robot.leg_geometry(params)
    feet = srb.foot_positions(log, params)
    nb = int(round(blend_s / dt))
    out = np.zeros((n_c + nb, 4))
    q = log.sagittal_q()
    for i, (pair, end) in enumerate((("front", n_dc), ("rear", n_c))):
        t = np.arange(end)
        dbx, dbz = _com_in_trunk(log, t)
        th = log.pitch[t] + dx[t, 2]
        c, s = np.cos(th), np.sin(th)
        ox = log.x[t] + dx[t, 0] - (c * dbx + s * dbz)
        oz = log.z[t] + dx[t, 1] - (-s * dbx + c * dbz)
        rx, rz = feet[t, i, 0] - ox, feet[t, i, 1] - oz
        q1n, q2n = g.inverse(pair, c * rx - s * rz, s * rx + c * rz)
        # the measured posture through the same (clamped) inverse, so Delta q is zero for zero Delta x
        q1o, q2o = g.inverse(pair, *g.foot(pair, q[t, 2 * i], q[t, 2 * i + 1]))
        out[t, 2 * i], out[t, 2 * i + 1] = q1n - q1o, q2n - q2o
        fade = np.linspace(1.0, 0.0, nb + 1)[1:, None]
        out[end:end + nb, 2 * i:2 * i + 2] = out[end - 1, 2 * i:2 * i + 2] * fade
    return out


def next_command(log: trial.TrialLog, command: control.JumpCommand, body_ref: np.ndarray, sched: Schedule,
                 stage: int, cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None,
                 trial_index: int | None = None) -> tuple[control.JumpCommand, dict]:
    """Trial k+1's command from trial k's log and command: the QP's force profile (and joint reference)."""
    u_k = np.asarray(command.u, float)[: sched.n_c]
    u_next, report = ilc_update(log, u_k, body_ref, sched, stage, cfg, model, params, trial_index)
    nxt = command.with_u(u_next, trial=None if trial_index is None else trial_index + 1)
    if cfg.follow_reference:
        dq = joint_reference_change(log, u_next - u_k, sched, model, params, cfg.follow_blend_s)
        nxt = nxt.with_joint_offset(dq)
        report["max_abs_dq_rad"] = float(np.abs(dq).max())
    return nxt, report


# ============================================================================================
# Targets, starts, skills
# ============================================================================================
@dataclass(frozen=True)
class Target:
    """A jump target in the paper's (x, z) notation: forward distance x (m), landing height z (m), pitch (rad)."""

    x: float
    z: float = 0.0
    pitch: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready dict (SI units)."""
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class Start:
    """What a learning run starts from: a command (joint reference, u_1), the body reference, its own target."""

    command: control.JumpCommand
    body_ref: np.ndarray  # (N+1, 6) at 1 ms, x from the start
    source_target: Target
    kind: str  # 'reference' or 'skill'
    source: str  # file it came from
    digest: str

    @classmethod
    def from_reference(cls, path: str | Path) -> "Start":
        """From a trajectory-optimised reference file (``to.Reference``)."""
        from . import to

        ref = to.Reference.load(path)
        body = ref.body_1ms()
        body[:, 0] -= body[0, 0]
        task = ref.meta["task"]
        surface = task["z"] if task.get("box_height") is None else task["box_height"]
        return cls(ref.to_command(), body, Target(task["x"], surface, task.get("pitch", 0.0)), "reference",
                   str(path), ref.meta.get("digest", ""))

    @classmethod
    def from_skill(cls, path: str | Path) -> "Start":
        """From a skill exported by :func:`export_skill`."""
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta_json"]))
            cmd = control.JumpCommand.from_arrays(z, name=meta.get("name", "skill"), meta={"source": "skill"})
            body = np.array(z["body_ref"])
        t = meta["target"]
        return cls(cmd, body, Target(t["x"], t["z"], t["pitch"]), "skill", str(path), meta["digest"])

    @classmethod
    def from_config(cls, start: dict) -> "Start":
        """From a run's ``config.json`` 'start' entry ({'kind': 'reference'|'skill', 'path': ...})."""
        return cls.from_reference(start["path"]) if start["kind"] == "reference" else cls.from_skill(start["path"])

    def target_state(self, target: Target) -> np.ndarray:
        """The body reference with its final state moved to ``target``: (N+1, 6), SI units.

        x and z are shifted by the difference between the targets and the pitch is set to the target's.
        The final velocities change by the same differences divided by the scheduled flight time
        (from the end of contact to N). A ballistic flight of that length ends displaced by
        Delta p when it starts with Delta v = Delta p / T_flight; the flight keeps that velocity
        change, and it holds for pitch too (constant pitch rate). Without it, the goal stage weighs a
        final velocity that belongs to the source jump. The learner then settles where the velocity
        and position errors balance, e.g. about 0.8 cm short on forward 60 cm from a 40 cm skill.
        """
        sched = Schedule.of(self.command)
        t_flight = (sched.n - sched.n_c) * sched.dt
        body = self.body_ref.copy()
        d = np.array([target.x - self.source_target.x, target.z - self.source_target.z,
                      target.pitch - body[-1, 2]])
        body[-1, :3] += d
        if t_flight > 0:
            body[-1, 3:] += d / t_flight
        return body


def export_skill(run: str | Path, out: str | Path) -> Path:
    """Save a run's learned jump (last trial's force profile, joint reference, body trajectories) as a skill."""
    run = Path(run)
    cfg = json.loads((run / "config.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    rows = summary["trials"]
    if not rows:
        raise ILCError(f"{run}: no trials to export")
    k = summary.get("reached_at_trial") or rows[-1]["k"]
    start = Start.from_config(cfg["start"])
    cmd = load_command(run, k)
    log = trial.TrialLog.load(run / "trials" / f"trial_{k:03d}.npz")
    target = Target(**cfg["target"])
    body_ref = start.target_state(target)
    meta = {"name": Path(out).stem, "target": target.to_dict(), "from_run": str(run), "trial": k,
            "reached": summary.get("reached_at_trial") is not None, "source": cfg["start"],
            "code_version": files.code_version()}
    arrays = {**cmd.to_arrays(), "body_ref": body_ref, "body_actual": log.body_state()}
    h = hashlib.sha256(cmd.digest().encode())  # the learned profile and joint reference
    h.update(files.to_json(meta).encode())
    meta["digest"] = h.hexdigest()[:16]  # content hash of the learned profile and its provenance
    arrays["meta_json"] = np.array(files.to_json(meta))
    files.atomic_write_npz(out, arrays)
    files.atomic_write_json(Path(out).with_suffix(".json"), meta)
    return Path(out)


# ============================================================================================
# Learning runs
# ============================================================================================
def plant_for(target: Target, ground=None, payload_kg: float = 0.0, mode: str = "3d", params=None):
    """The plant configuration of a target: ground, payload, and a box under the landing for z > 0."""
    from . import sim, to

    ground = ground or sim.Ground.hard()
    box = to.box_for(to.JumpTask(target.x, target.z, target.pitch), to.TOConfig(), params) if target.z > 0 else None
    return sim.PlantConfig(mode=mode, ground=ground, boxes=() if box is None else (box,),
                           payload=sim.Payload(payload_kg) if payload_kg > 0 else None,
                           robot=params or robot.RobotParams.default())


def summary_row(k: int, stage: int, log: trial.TrialLog, body_target: np.ndarray, n: int,
                report: dict | None) -> dict:
    """One summary row of trial k: errors at t = N (actual - target; cm, deg) and safety figures."""
    e = -body_errors(log, body_target, n)[n]
    ratio = trial.max_friction_ratio(log.foot_force, min_normal=1.0)
    lp = log.meta.get("landing_pitch")
    return {"k": k, "stage": stage, "e_x_cm": 100 * float(e[0]), "e_z_cm": 100 * float(e[1]),
            "e_theta_deg": float(np.rad2deg(e[2])), "landing_pitch_deg": None if lp is None else float(np.rad2deg(lp)),
            "bad_landing": log.bad_landing, "crashed": log.crashed,
            "qp_solve_s": None if report is None else report["qp_solve_s"],
            "max_abs_torque_nm": float(np.abs(log.tau_applied).max()),
            "max_abs_voltage_v": float(np.abs(log.voltage).max()), "max_friction_ratio": ratio}


def reached(row: dict, cfg: ILCConfig) -> bool:
    """Whether a trial's errors are within the tolerances."""
    return (abs(row["e_x_cm"]) <= 100 * cfg.tol_x and abs(row["e_z_cm"]) <= 100 * cfg.tol_z
            and abs(row["e_theta_deg"]) <= np.rad2deg(cfg.tol_pitch))


METHODS = ("proposed", "ilc-mpc", "pd-ilc")
"""Learning methods of :func:`learn`: this module's three-stage ILC and the two baselines of
:mod:`jumpilc_core.baselines` (ILC-MPC: the same QP, one whole-trajectory window; PD-type ILC)."""


def learn(start: Start, target: Target, out: str | Path, plant_config=None, cfg: ILCConfig | None = None,
          controller_config: control.ControllerConfig | None = None, max_trials: int = 20,
          duration: float = 1.5, method: str = "proposed", on_trial=None, pd_config=None,
          stop_when_reached: bool = True) -> dict:
    """Run (or resume) a learning run into folder ``out``; return its summary dict.

    ``method``: one of :data:`METHODS` ("ilc-mpc" forces ``cfg.stages = "whole"``; "pd-ilc" learns
    a joint-torque feed-forward with ``pd_config``, a :class:`jumpilc_core.baselines.PDILCConfig`).
    ``on_trial(row)`` is called after each trial (progress reporting). With ``stop_when_reached``
    False the run goes on to ``max_trials`` (the comparison tables report trials 1, 5, ..., 20);
    ``reached_at_trial`` is still the first trial within the tolerances.
    """
    from . import baselines, sim

    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; one of {', '.join(METHODS)}")
    out = Path(out)
    cfg = cfg or ILCConfig()
    if method == "ilc-mpc":
        cfg = dataclasses.replace(cfg, stages="whole")
    pd_config = pd_config or baselines.PDILCConfig()
    plant_config = plant_config or plant_for(target)
    controller_config = controller_config or control.ControllerConfig()
    model_params = robot.RobotParams.default()  # the learner's model: the nominal robot
    config = {"method": method, "target": target.to_dict(),
              "start": {"kind": start.kind, "path": start.source, "digest": start.digest},
              "plant": plant_config.to_dict(), "ilc": cfg.to_dict(), "controller": controller_config.to_dict(),
              "duration_s": duration}
    if method == "pd-ilc":
        config["pd_ilc"] = pd_config.to_dict()
    cfg_path = out / "config.json"
    if cfg_path.exists():
        old = json.loads(cfg_path.read_text())
        old_cmp = {k: v for k, v in old.items() if k != "code_version"}
        if files.to_json(old_cmp) != files.to_json(config):
            raise ILCError(f"{out} holds a run with a different configuration; use another --out")
    else:
        files.atomic_write_json(cfg_path, {**config, "code_version": files.code_version()})
    (out / "trials").mkdir(parents=True, exist_ok=True)
    sched = Schedule.of(start.command)
    body_target = start.target_state(target)
    model = srb.SRBParams.from_robot(start.command.q_ref[0], model_params)
    plant = sim.Plant(plant_config)
    rows: list[dict] = []
    reports = _load_reports(out)
    if not command_path(out, 1).exists():  # absent or half-written (killed before the npz): same content
        save_command(out, 1, start.command.with_u(start.command.u[: sched.n_c], trial=1), sched, overwrite=True)
    reached_at = None
    for k in range(1, max_trials + 1):
        cmd = load_command(out, k)
        log_path = out / "trials" / f"trial_{k:03d}.npz"
        stage = cfg.stage(k)
        if log_path.exists():
            log = trial.TrialLog.load(log_path)
        else:
            log = sim.run_trial(plant, cmd, duration, controller_config,
                                meta={"run": str(out), "trial": k, "method": method})
            log.save(log_path)
        row = summary_row(k, stage, log, body_target, sched.n, None)
        if method == "pd-ilc":
            row["stage"] = None  # no stages
            row["joint_err_rad"] = baselines.tracking_criterion(log, cmd, sched.n)
        done = reached(row, cfg)
        if reached_at is None and done:
            reached_at = k
        if (not done or not stop_when_reached) and k < max_trials:
            if command_path(out, k + 1).exists() and str(k) in reports:
                report = reports[str(k)]
            else:
                if method == "pd-ilc":
                    tau, report = baselines.pd_ilc_update(log, cmd, sched.n, pd_config, model_params)
                    nxt = cmd.with_tau_j(tau, trial=k + 1)
                else:
                    nxt, report = next_command(log, cmd, body_target, sched, stage, cfg, model, model_params,
                                               trial_index=k)
                save_command(out, k + 1, nxt, sched, overwrite=True)
                reports[str(k)] = report
                files.atomic_write_json(out / "updates.json", reports)
            row["qp_solve_s"] = report["qp_solve_s"]
        rows.append(row)
        if on_trial is not None:
            on_trial(row)
        if done and stop_when_reached:
            break
    summary = {"method": method, "target": target.to_dict(), "reached_at_trial": reached_at, "trials": rows,
               "tolerances": {"x_cm": 100 * cfg.tol_x, "z_cm": 100 * cfg.tol_z,
                              "theta_deg": float(np.rad2deg(cfg.tol_pitch))},
               "source": "simulation", "start": config["start"]}
    files.atomic_write_json(out / "summary.json", summary)
    return summary


def command_path(run: str | Path, k: int) -> Path:
    """``commands/trial_NNN.npz`` of a run folder: what trial k executes."""
    return Path(run) / "commands" / f"trial_{k:03d}.npz"


def save_command(run: str | Path, k: int, cmd: control.JumpCommand, sched: Schedule, overwrite: bool = False,
                 csv: bytes | None = None) -> None:
    """Write trial k's command: ``forces/u_NNN.npy``, the optional 1 kHz csv, then the npz (marks it complete).

    A half-written set from a killed call is replaced by the same (deterministic) content.
    """
    run = Path(run)
    files.atomic_write_npy(run / "forces" / f"u_{k:03d}.npy", np.asarray(cmd.u)[: sched.n_c], overwrite=overwrite)
    if csv is not None:
        files.atomic_write_bytes(run / "commands" / f"trial_{k:03d}.csv", csv, overwrite=overwrite)
    files.atomic_write_npz(command_path(run, k), cmd.to_arrays(), overwrite=overwrite)


def load_command(run: str | Path, k: int) -> control.JumpCommand:
    """Trial k's command from a run folder."""
    with np.load(command_path(run, k)) as z:
        return control.JumpCommand.from_arrays(z, name=f"trial_{k}", meta={"trial": k})


def _load_reports(out: Path) -> dict:
    p = out / "updates.json"
    return json.loads(p.read_text()) if p.exists() else {}
