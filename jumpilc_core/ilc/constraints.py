"""The constraint rows of the learner's QP, one builder per family.

On the free input changes Delta_u (stance legs, t-major; see :class:`jumpilc_core.ilc.Layout`):
force bounds f_min <= f_z <= f_max (variable bounds), the friction cone |f_x| <= mu f_z, and per
motor the feed-forward torque within the torque limit and the battery band at the measured joint
speed (family "torque/voltage"). On the predicted state changes Delta_x_t: the leg reach
(:func:`reach_constraints`) and the knee clearance (:func:`knee_constraints`), both linearised at
trial k. The SRB dynamics rows (equalities) are built in :mod:`jumpilc_core.ilc.problem`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..io import trial_log
from ..model import legs, robot, srb
from .config import ILCConfig
from .schedule import Schedule


def torque_map(log: trial_log.TrialLog, n_c: int, params: robot.RobotParams | None = None) -> np.ndarray:
    """(n_c, 4 legs, 3 joints, 2) coefficients C with tau_ff[leg] = C[leg] @ (u_pair_x, u_pair_z), N*m per N.

    The controller's map: each foot gets half its pair's force, tau = -J(q)^T R^T (u/2), with the
    log's measured joint angles and trunk orientation (compiled: :func:`jumpilc_core.ilc.kernels.torque_map_kernel`).
    """
    from .kernels import torque_map_kernel

    desc = robot.load_description(params)
    g = legs.leg_geometry(params)
    ly = np.array([desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS], float)
    out = np.empty((n_c, 4, 3, 2))
    torque_map_kernel(np.ascontiguousarray(log.q[:n_c], float), np.ascontiguousarray(log.base_quat[:n_c], float), ly,
                      float(g.thigh_length), float(g.calf_length), out)
    return out


def torque_bounds(log: trial_log.TrialLog, n_c: int, params: robot.RobotParams | None = None):
    """(lo, hi) per motor (n_c, 12), N*m: torque limit and battery band at the log's joint speeds."""
    p = params or robot.RobotParams.default()
    qd = log.qd[:n_c]
    t_max, rho, sigma = p.per_joint(p.torque_limit), p.per_joint(p.rho_kind), p.per_joint(p.sigma_kind)
    lo = np.maximum(-t_max, (-p.battery_voltage - sigma * qd) / rho)
    hi = np.minimum(t_max, (p.battery_voltage - sigma * qd) / rho)
    return lo, np.maximum(hi, lo)


def motor_feedforward(C: np.ndarray, uk: np.ndarray) -> np.ndarray:
    """(n_c, 12) N*m: the feed-forward motor torques of force profile ``uk`` (n_c, 4) through :func:`torque_map`'s ``C``."""
    uk = np.asarray(uk, float).reshape(len(C), 4)
    ff = np.empty((len(C), 12))
    for leg in range(4):
        pair = 0 if leg < 2 else 1
        for j in range(3):
            ff[:, 3 * leg + j] = C[:, leg, j, 0] * uk[:, 2 * pair] + C[:, leg, j, 1] * uk[:, 2 * pair + 1]
    return ff


def within_force_limits(u: np.ndarray, mask: np.ndarray, mu: float, f_min: float, f_max: float) -> np.ndarray:
    """Force profile ``u`` (n_c, 4: f_x, f_z per 2D leg) brought into the force set the learner holds every profile to:
    at each stance instant (``mask``, :meth:`Schedule.stance_mask`) f_z clipped to [f_min, f_max], then f_x to
    [-mu f_z, mu f_z]; zero outside stance. A profile already in the set comes back unchanged."""
    out = np.array(u, float)
    fz = np.clip(out[:, 1::2], f_min, f_max)
    out[:, 0::2] = np.clip(out[:, 0::2], -mu * fz, mu * fz)
    out[:, 1::2] = fz
    return np.where(mask, out, 0.0)


@dataclass(frozen=True, eq=False)
class InputRows:
    """Rows G du <= h on the free input changes, bounds lb <= du <= ub, and each row's family and metadata.

    ``meta`` holds one integer array per key, aligned with the rows: ``t`` (instant), ``leg`` (2D leg:
    0 front, 1 rear), ``motor`` (0..11, :data:`jumpilc_core.model.robot.JOINT_NAMES`; -1 for friction rows)
    and ``side`` (+1: upper limit or +f_x, -1: lower limit or -f_x).
    """

    G: object
    h: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    families: list
    meta: dict


def input_constraints(log: trial_log.TrialLog, uk: np.ndarray, sched: Schedule, cfg: ILCConfig,
                      params: robot.RobotParams | None = None) -> InputRows:
    """Constraints on the free input changes (:class:`InputRows`): G du <= h and lb <= du <= ub.

    Columns are the free entries of u (stance legs, t-major); rows: friction cone (2 per stance leg
    and instant, family "friction") and per-motor feed-forward torque within the torque limit and
    battery band (2 per motor of a stance leg and instant, family "torque/voltage"); bounds
    ("force bounds"): f_min <= f_z <= f_max.
    """
    import scipy.sparse as sp

    n_c = sched.n_c
    mask = sched.stance_mask()
    free = np.flatnonzero(mask.ravel())
    nu = len(free)
    col_of = -np.ones(n_c * 4, int)
    col_of[free] = np.arange(nu)
    G_rows, G_cols, G_vals, h, families = [], [], [], [], []
    meta = {"t": [], "leg": [], "motor": [], "side": []}
    r = 0
    lb = np.full(nu, -np.inf)
    ub = np.full(nu, np.inf)

    def add_rows(cx, cz, ax, az, rhs, family, ts, leg2d, motor, side):
        nonlocal r
        k = len(rhs)
        G_rows.extend([r + np.arange(k)] * 2)
        G_cols.extend([cx, cz])
        G_vals.extend([ax, az])
        h.append(rhs)
        families.extend([family] * k)
        for key, v in (("t", ts), ("leg", leg2d), ("motor", motor), ("side", side)):
            meta[key].append(np.broadcast_to(np.asarray(v, int), (k,)))
        r += k

    for pair in (0, 1):
        ts = np.flatnonzero(mask[:, 2 * pair])
        cx, cz = col_of[4 * ts + 2 * pair], col_of[4 * ts + 2 * pair + 1]
        ux, uz = uk[ts, 2 * pair], uk[ts, 2 * pair + 1]
        lb[cz] = cfg.f_min - uz
        ub[cz] = cfg.f_max - uz
        for sgn in (1.0, -1.0):  # sgn*ux - mu*uz <= 0
            add_rows(cx, cz, np.full(len(ts), sgn), np.full(len(ts), -cfg.mu), -(sgn * ux - cfg.mu * uz), "friction",
                     ts, pair, -1, sgn)
    C = torque_map(log, n_c, params)
    ff_k = motor_feedforward(C, uk)
    lo, hi = torque_bounds(log, n_c, params)
    for leg in range(4):
        pair = 0 if leg < 2 else 1
        ts = np.flatnonzero(mask[:, 2 * pair])
        cx, cz = col_of[4 * ts + 2 * pair], col_of[4 * ts + 2 * pair + 1]
        for j in range(3):
            ax, az, m = C[ts, leg, j, 0], C[ts, leg, j, 1], 3 * leg + j
            for sgn, bound in ((1.0, hi[ts, m]), (-1.0, -lo[ts, m])):
                add_rows(cx, cz, sgn * ax, sgn * az, bound - sgn * ff_k[ts, m], "torque/voltage", ts, pair, m, sgn)
    G = sp.csc_matrix((np.concatenate(G_vals), (np.concatenate(G_rows), np.concatenate(G_cols))), shape=(r, nu))
    return InputRows(G, np.concatenate(h), lb, ub, families, {k: np.concatenate(v) for k, v in meta.items()})


@dataclass(frozen=True, eq=False)
class StateRows:
    """Linearised rows c . Delta_x_t[:3] <= r on the predicted state change, one per (instant t, 2D leg)."""

    t: np.ndarray
    leg: np.ndarray  # 0 front, 1 rear
    c: np.ndarray  # (rows, 3): coefficients on Delta x, Delta z, Delta pitch
    r: np.ndarray


def _stance_instants(sched: Schedule):
    """Per 2D leg: (index, name, the instants 1 <= t < end of its scheduled stance)."""
    return [(i, pair, np.arange(1, end)) for i, pair, end in sched.stance_legs()]


def reach_constraints(log: trial_log.TrialLog, sched: Schedule, margin: float,
                      params: robot.RobotParams | None = None) -> StateRows:
    """Linearised leg-reach limits on the predicted state change (family "leg reach").

    For every scheduled stance instant 1 <= t < end of each 2D leg, the hip-to-foot distance of the
    predicted body (feet where trial k measured them) stays ``margin`` (m) inside the leg's reach at
    the calf-joint limit: n_t . (Delta_p + d hip/d pitch Delta_pitch) <= d_max - margin - |h_t|, with
    h_t the measured hip-to-foot vector and n_t = h_t / |h_t| (world x, z). Without it the learner can
    ask for a stance motion the leg cannot make, and the foot leaves the ground before the schedule.
    """
    g = legs.leg_geometry(params)
    l1, l2 = g.thigh_length, g.calf_length
    d_max = float(np.sqrt(l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * np.cos(g.calf_range[1])))
    from .kernels import reach_kernel

    feet = srb.foot_positions(log, params)
    T, L, C, R = [], [], [], []
    for i, pair, t in _stance_instants(sched):
        c, r = np.empty((len(t), 3)), np.empty(len(t))
        reach_kernel(log.pitch[t], log.x[t], log.z[t], log.base_pos[t, 0], log.base_pos[t, 2], feet[t, i, 0],
                     feet[t, i, 1], float(g.hip_x[pair]), float(g.hip_z[pair]), d_max - margin, c, r)
        T.append(t)
        L.append(np.full(len(t), i))
        C.append(c)
        R.append(r)
    return StateRows(np.concatenate(T), np.concatenate(L), np.concatenate(C), np.concatenate(R))


def knee_constraints(log: trial_log.TrialLog, sched: Schedule, margin: float,
                     params: robot.RobotParams | None = None) -> StateRows:
    """Linearised knee clearance on the predicted state change (family "knee clearance").

    For every scheduled stance instant of each 2D leg, the knee (thigh capsule) of the predicted
    body, with the foot where trial k measured it and the leg posture from the inverse kinematics,
    stays ``margin`` (m) above the ground under the foot (foot centre minus foot radius): the deep
    crouch a longer jump asks for must not put the knees on the ground. Derivatives by the chain rule
    (:func:`jumpilc_core.model.srb.knee_gradients`; they were central differences of
    :func:`jumpilc_core.model.srb.knee_heights` at 1e-5 m, rad, which they match to 2e-9: ``tests/test_ilc.py``).
    """
    p = params or robot.RobotParams.default()
    feet = srb.foot_positions(log, params)
    T, L, C, R = [], [], [], []
    for i, pair, t in _stance_instants(sched):
        foot = feet[t, i]
        z0 = srb.knee_heights(log, t, np.zeros((len(t), 3)), pair, foot, params)
        grad = srb.knee_gradients(log, t, pair, foot, params)
        floor = foot[:, 1] - p.foot_radius + p.thigh_capsule_radius + margin
        T.append(t)
        L.append(np.full(len(t), i))
        C.append(-grad)
        R.append(z0 - floor)
    return StateRows(np.concatenate(T), np.concatenate(L), np.concatenate(C), np.concatenate(R))


def state_rows(layout, t: np.ndarray, c: np.ndarray, nvar: int):
    """Sparse rows c . Delta_x_t[:3] on the QP variables (one row per entry of t)."""
    import scipy.sparse as sp

    m = len(t)
    return sp.csc_matrix((c.ravel(), (np.repeat(np.arange(m), 3), (layout.ix(t)[:, None] + np.arange(3)).ravel())),
                         shape=(m, nvar))
