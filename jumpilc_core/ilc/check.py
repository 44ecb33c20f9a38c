"""Independent check of the learner's QP solution: every constraint family re-derived with this module's own code.

Nothing here reads the QP's matrices. From the trial log, the solution z (through the problem's
``input_change`` and ``predicted_states``: the 1 ms QP's variable layout or the knot QP's interpolation,
:mod:`jumpilc_core.ilc.knots`), the learner's model and the rows' own metadata (family, instant, leg), each family the QP
holds is re-checked, and a family without a check here is an error:

* swing legs: zero force where the schedule has no stance; force bounds f_min <= f_z <= f_max;
  friction |f_x| <= mu f_z (:func:`check_force_profile`), each at every (instant, leg) in stance;
* torque/voltage: per motor tau = -J(q)^T R^T f / 2 from the controller's own compiled kernel
  (:func:`jumpilc_core.control.feedforward_torques`: its rotation and
  :func:`jumpilc_core.control.leg_jacobian`) at every (instant, leg) in stance, within the torque
  limit, and V = rho tau + sigma qd within the battery band (a relaxed row may stay as far outside
  as u_k, on the same side);
* SRB dynamics: the solution's Delta x_t equals this module's own forward simulation of the
  single-rigid-body model under Delta u (:func:`srb_prediction`: feet from the logged joints by
  planar leg kinematics, accelerations summed by cumulative sums), residual in SI units;
* leg reach and knee clearance: the QP's rows are first-order models at trial k, so the check
  re-derives that first-order model from its own nonlinear geometry (hip of the moved body by a
  rigid transform; knee by the intersection of the thigh and calf circles, in the world frame),
  differentiated numerically (central differences, compiled row by row: :func:`_workspace_kernel`), and evaluates it at the
  simulated Delta x (with the workspace rows relaxed, an instant where trial k's own stance is beyond
  the limit is bounded by trial k's own distance or knee height, evaluated here);
* row coverage: the rows' metadata covers exactly the instants, legs, motors and sides the
  schedule and the configuration require (:func:`row_coverage`: per family the rows' (t, leg,
  motor, side) as a set against a table of the required ones; missing or extra rows count as
  violations; a duplicated row counts once).

All violations are >= 0 and in the family's unit (N, N*m, V, m, rad, m/s); the update accepts a
solution only if every one is within ``ILCConfig.check_tol`` (1e-6).
"""

from __future__ import annotations

import functools

import numba
import numpy as np

from .. import control
from ..io import trial_log
from ..model import legs, robot, srb
from .config import ILCConfig, ILCError
from .schedule import Schedule


def _feedforward(u: np.ndarray, log: trial_log.TrialLog, n_c: int, ly: np.ndarray, g: legs.LegGeometry) -> np.ndarray:
    """(n_c, 12) motor torques (N*m) of force profile ``u`` by the controller's own kernel, at the log's q and attitude."""
    u, q, quat = (np.ascontiguousarray(a[:n_c], float) for a in (u, log.q, log.base_quat))
    if u.shape != (n_c, 4) or q.shape != (n_c, 12) or quat.shape != (n_c, 4):  # the compiled kernel checks no bounds
        raise ValueError(f"need {n_c} instants of u (4), q (12) and quaternions (4), got {u.shape}, {q.shape}, "
                         f"{quat.shape}")
    out = np.empty((n_c, 12))
    control.feedforward_torques(q, quat, u, ly, float(g.thigh_length), float(g.calf_length), out)
    return out


def check_force_profile(u: np.ndarray, log: trial_log.TrialLog, sched: Schedule, cfg: ILCConfig,
                        params: robot.RobotParams | None = None, u_relax: np.ndarray | None = None) -> dict:
    """Largest violation (>= 0) per constraint family of force profile ``u`` (n_c, 4) for the next trial.

    Independent of the QP's matrices: the motor torques of every instant come from the controller's
    own compiled kernel (:func:`jumpilc_core.control.feedforward_torques`: its rotation and
    :func:`jumpilc_core.control.leg_jacobian`), and each family's largest violation is taken over the
    (instant, leg) pairs in scheduled stance. With ``u_relax`` (the relaxed band of :func:`ilc_update`),
    a motor whose torque under ``u_relax`` is outside its torque or voltage band may stay as far
    outside as that, on the same side.
    """
    p = params or robot.RobotParams.default()
    desc = robot.load_description(params)
    g = legs.leg_geometry(params)
    ly = np.array([desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS], float)
    n_c = sched.n_c
    mask = sched.stance_mask()
    viol = {"swing_zero": 0.0, "normal_force": 0.0, "friction": 0.0, "torque": 0.0, "voltage": 0.0}
    swing = np.abs(u[~mask]).max() if (~mask).any() else 0.0
    viol["swing_zero"] = float(swing)
    pair_on = mask[:, 0::2]  # (n_c, 2 pairs): the pair is in scheduled stance
    fx, fz = u[:, 0::2][pair_on], u[:, 1::2][pair_on]
    viol["normal_force"] = float(np.max(np.r_[cfg.f_min - fz, fz - cfg.f_max], initial=0.0))
    viol["friction"] = float(np.max(np.abs(fx) - cfg.mu * fz, initial=0.0))
    motor_on = np.repeat(pair_on[:, [0, 0, 1, 1]], 3, axis=1)  # (n_c, 12): the motor's leg is in stance
    qd = log.qd[:n_c]
    rho, sigma = p.per_joint(p.rho_kind), p.per_joint(p.sigma_kind)
    t_hi, v_hi = np.tile(p.per_joint(p.torque_limit), (n_c, 1)), np.full((n_c, 12), float(p.battery_voltage))
    t_lo, v_lo = -t_hi, -v_hi
    tau = _feedforward(u, log, n_c, ly, g)
    volt = rho * tau + sigma * qd
    if u_relax is not None:  # as far outside as the relaxed profile, on the same side
        tau_r = _feedforward(u_relax, log, n_c, ly, g)
        volt_r = rho * tau_r + sigma * qd
        t_hi, t_lo = np.maximum(t_hi, tau_r), np.minimum(t_lo, tau_r)
        v_hi, v_lo = np.maximum(v_hi, volt_r), np.minimum(v_lo, volt_r)
    viol["torque"] = float(np.max(np.maximum(tau - t_hi, t_lo - tau)[motor_on], initial=0.0))
    viol["voltage"] = float(np.max(np.maximum(volt - v_hi, v_lo - volt)[motor_on], initial=0.0))
    return {k: max(0.0, float(v)) for k, v in viol.items()}


# ============================================================================================
# The SRB prediction, re-derived
# ============================================================================================
def _sagittal_feet(log: trial_log.TrialLog, n: int, g: legs.LegGeometry) -> np.ndarray:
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


def srb_prediction(log: trial_log.TrialLog, du: np.ndarray, sched: Schedule, model: srb.SRBParams,
                   params: robot.RobotParams | None = None, feet: np.ndarray | None = None) -> np.ndarray:
    """Delta x_t (t = 0..N_c; (N_c + 1, 6)) of the SRB model under Delta u (N_c, 4), feet where trial k had them.

    m dv = (f_front + f_rear) dt, I d(pitch rate) = sum_i (r_iz f_ix - r_ix f_iz) dt (pitch nose-down),
    dp = v dt; first order at the log's 1 ms, gravity cancels in the difference.
    """
    n_c, dt = sched.n_c, sched.dt
    r = (_sagittal_feet(log, n_c, legs.leg_geometry(params)) if feet is None else feet[:n_c]).copy()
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
def _leg_rows(problem, family: str, leg: int) -> np.ndarray:
    """Instants of the problem's rows of ``family`` for 2D leg ``leg`` (from the rows' metadata)."""
    m = problem.rows_of(family) & (problem.meta["leg"] == leg)
    return problem.meta["t"][m]


@numba.njit(cache=True)
def _hip(pitch, x, z, vx, vz, d0, d1, d2):
    """World x, z of a hip of the body moved by (d0, d1, d2): CoM + R(pitch + d2) (hip - CoM)_trunk."""
    c, s = np.cos(pitch + d2), np.sin(pitch + d2)
    return x + d0 + c * vx + s * vz, z + d1 - s * vx + c * vz


@numba.njit(cache=True)
def _knee_point(hx, hz, fx, fz, l1, l2, branch):
    """World x, z of the knee: the thigh circle (hip, l1) and the calf circle (foot, l2) intersected on ``branch``."""
    rx, rz = fx - hx, fz - hz
    dist = np.sqrt(rx ** 2 + rz ** 2)
    ex, ez = rx / dist, rz / dist
    a = (l1 ** 2 - l2 ** 2 + dist ** 2) / (2 * dist)
    bh = branch * np.sqrt(max(l1 ** 2 - a ** 2, 0.0))
    return hx + a * ex - bh * ez, hz + a * ez + bh * ex


@numba.njit(cache=True)
def _workspace_kernel(kind, pitch, x, z, bx, bz, fx, fz, dx, hip_x, hip_z, q1, l1, l2, h, bound, relaxed):
    """Largest violation over rows of the first-order reach (kind 0: distance - bound) or knee (kind 1: bound -
    height), each row's value f(0) + sum_j (f(+h e_j) - f(-h e_j)) / (2 h) dx_j (central differences); relaxed: the
    bound moved to f(0) where f(0) is beyond it (the bound is trial k's own distance or knee height there)."""
    worst = 0.0
    d = np.zeros(3)
    vals = np.empty(7)
    for r in range(len(pitch)):
        c0, s0 = np.cos(pitch[r]), np.sin(pitch[r])
        wx, wz = x[r] - bx[r], z[r] - bz[r]
        vx = hip_x - (c0 * wx - s0 * wz)
        vz = hip_z - (s0 * wx + c0 * wz)
        branch = 1.0
        if kind == 1:  # the measured knee picks the circles' intersection
            hx0, hz0 = _hip(pitch[r], x[r], z[r], vx, vz, 0.0, 0.0, 0.0)
            kbx, kbz = hip_x - l1 * np.sin(q1[r]), hip_z - l1 * np.cos(q1[r])
            kx0, kz0 = bx[r] + c0 * kbx + s0 * kbz, bz[r] - s0 * kbx + c0 * kbz
            ux, uz = _knee_point(hx0, hz0, fx[r], fz[r], l1, l2, 1.0)
            nx, nz = _knee_point(hx0, hz0, fx[r], fz[r], l1, l2, -1.0)
            if np.sqrt((ux - kx0) ** 2 + (uz - kz0) ** 2) > np.sqrt((nx - kx0) ** 2 + (nz - kz0) ** 2):
                branch = -1.0
        for k in range(7):
            d[:] = 0.0
            if k > 0:
                d[(k - 1) % 3] = h if k <= 3 else -h
            hx, hz = _hip(pitch[r], x[r], z[r], vx, vz, d[0], d[1], d[2])
            if kind == 0:
                vals[k] = np.sqrt((hx - fx[r]) ** 2 + (hz - fz[r]) ** 2)
            else:
                vals[k] = _knee_point(hx, hz, fx[r], fz[r], l1, l2, branch)[1]
        val = vals[0]
        for j in range(3):
            val = val + (vals[1 + j] - vals[4 + j]) / (2 * h) * dx[r, j]
        b = bound[r]
        if kind == 0:
            if relaxed:
                b = max(b, vals[0])
            worst = max(worst, val - b)
        else:
            if relaxed:
                b = min(b, vals[0])
            worst = max(worst, b - val)
    return worst


def reach_violation(problem, log: trial_log.TrialLog, dx: np.ndarray, margin: float,
                    params: robot.RobotParams | None = None, relaxed: bool = False,
                    feet: np.ndarray | None = None) -> float:
    """Largest excess (m) of the first-order hip-to-foot distance over the leg's reach minus ``margin``.

    ``relaxed`` (the workspace rows relaxed, :mod:`jumpilc_core.ilc.solve`): at an instant where trial k's own
    distance (dx = 0, re-derived here) is beyond the limit, the bound is trial k's distance instead.
    """
    g = legs.leg_geometry(params)
    q2 = g.calf_range[1]  # the most extended calf angle the joint allows
    d_max = float(np.hypot(g.calf_length * np.sin(q2), g.thigh_length + g.calf_length * np.cos(q2)))
    feet = _sagittal_feet(log, problem.n_c, g) if feet is None else feet
    worst = 0.0
    for i, pair in ((0, "front"), (1, "rear")):
        t = _leg_rows(problem, "leg reach", i)
        if len(t):
            worst = max(worst, _workspace_kernel(
                0, log.pitch[t], log.x[t], log.z[t], log.base_pos[t, 0], log.base_pos[t, 2], feet[t, i, 0],
                feet[t, i, 1], np.ascontiguousarray(dx[t, :3]), g.hip_x[pair], g.hip_z[pair], np.zeros(len(t)),
                g.thigh_length, g.calf_length, 1e-6, np.full(len(t), d_max - margin), relaxed))
    return worst


def knee_violation(problem, log: trial_log.TrialLog, dx: np.ndarray, margin: float,
                   params: robot.RobotParams | None = None, relaxed: bool = False,
                   feet: np.ndarray | None = None) -> float:
    """Largest depth (m) of the first-order knee (thigh capsule) height below the foot's ground plus ``margin``.

    ``relaxed``: at an instant where trial k's own knee (dx = 0) is below that floor, the floor is trial k's knee.
    """
    p = params or robot.RobotParams.default()
    g = legs.leg_geometry(params)
    l1, l2 = g.thigh_length, g.calf_length
    feet = _sagittal_feet(log, problem.n_c, g) if feet is None else feet
    q = log.q.reshape(len(log), 4, 3)
    worst = 0.0
    for i, pair, (a, b) in ((0, "front", (0, 1)), (1, "rear", (2, 3))):
        t = _leg_rows(problem, "knee clearance", i)
        if not len(t):
            continue
        fz = feet[t, i, 1]
        q1 = 0.5 * (q[t, a, 1] + q[t, b, 1])
        floor = fz - p.foot_radius + p.thigh_capsule_radius + margin
        worst = max(worst, _workspace_kernel(
            1, log.pitch[t], log.x[t], log.z[t], log.base_pos[t, 0], log.base_pos[t, 2], feet[t, i, 0], fz,
            np.ascontiguousarray(dx[t, :3]), g.hip_x[pair], g.hip_z[pair], q1, l1, l2, 1e-6, floor, relaxed))
    return worst


# ============================================================================================
# Row coverage and the whole check
# ============================================================================================
ROW_KEYS = ("t", "leg", "motor", "side")
"""The rows' metadata keys, in the order of :func:`_required_rows`' axes 1-4."""


@functools.lru_cache(maxsize=16)
def _required_rows(families: tuple[str, ...], sched: Schedule) -> np.ndarray:
    """The rows the schedule requires of each of ``families``, as a table (read-only; one per schedule).

    Boolean (len(families), n_c, 2, 13, 3): [family, t, leg, motor + 1, side + 1] is True for a row
    (t, leg, motor, side) the family must have (motor -1: none; side +1 / -1).
    """
    mask = sched.stance_mask()
    req = np.zeros((len(families), sched.n_c, 2, 13, 3), bool)
    for i, family in enumerate(families):
        if family in ("leg reach", "knee clearance"):  # every instant 1..end-1 of the leg's stance, one side
            for leg, _, end in sched.stance_legs():
                req[i, 1:end, leg, 0, 2] = True
        elif family == "friction":  # every stance instant of the pair, both sides of the cone
            for pair in (0, 1):
                req[i, mask[:, 2 * pair], pair, 0, ::2] = True
        elif family == "torque/voltage":  # every stance instant of the leg's pair, its three motors, both sides
            for leg in range(4):
                req[i, mask[:, 2 * (leg // 2)], leg // 2, 1 + 3 * leg:4 + 3 * leg, ::2] = True
        else:
            raise ILCError(f"no independent check for the QP row family {family!r}")
    req.flags.writeable = False
    return req


def _distinct_rows(rows: np.ndarray) -> np.ndarray:
    """The distinct rows of ``rows`` ((k, n) int, one row per column), sorted lexicographically."""
    if not rows.shape[1]:
        return rows
    rows = rows[:, np.lexsort(rows[::-1])]
    return rows[:, np.r_[True, (rows[:, 1:] != rows[:, :-1]).any(axis=0)]]


@numba.njit(cache=True)
def _coverage_kernel(rows: np.ndarray, req: np.ndarray):
    """(entries of ``req`` that the rows do not mark or mark without being required, each row inside the table)."""
    shape = req.shape
    have = np.zeros(req.size, np.bool_)
    inside = np.ones(rows.shape[1], np.bool_)
    for r in range(rows.shape[1]):
        flat = 0
        for a in range(5):
            v = rows[a, r]
            if v < 0 or v >= shape[a]:
                inside[r] = False
                break
            flat = flat * shape[a] + v
        if inside[r]:
            have[flat] = True
    flat_req = req.ravel()
    n = 0
    for i in range(req.size):
        if have[i] != flat_req[i]:
            n += 1
    return n, inside


def row_coverage(problem, sched: Schedule, cfg: ILCConfig) -> float:
    """Number of rows missing from, or extra in, the problem against what the schedule and config require.

    Per family, the rows' (t, leg, motor, side) are compared as sets (a duplicated row counts once)
    with :func:`_required_rows`' table; a row outside the table is extra; a family the configuration
    does not ask for counts one.
    """
    wanted = ["friction", "torque/voltage"] + [f for f, m in (("leg reach", cfg.reach_margin),
                                                              ("knee clearance", cfg.knee_margin)) if m is not None]
    names, code = problem.family_index
    bad = sum(1 for f in names if f not in wanted)
    req = _required_rows(tuple(wanted), sched)
    label = np.array([wanted.index(f) if f in wanted else -1 for f in names], np.int64)[code]  # row -> wanted family
    rows = np.stack([label] + [np.asarray(problem.meta[k]) for k in ROW_KEYS], dtype=np.int64)
    rows[3:] += 1  # motor and side from -1
    mismatched, inside = _coverage_kernel(rows, req)
    extra = _distinct_rows(rows[:, ~inside & (label >= 0)]).shape[1]  # rows of a wanted family outside the table
    bad += mismatched + extra
    bad += abs(problem.chain_blocks - len(problem.chain))  # one predicted state per instant of the state chain
    return float(bad)


CHECKED = {"force bounds": ("normal_force",), "friction": ("friction",), "torque/voltage": ("torque", "voltage"),
           "SRB dynamics": ("srb_dynamics",), "leg reach": ("leg_reach",), "knee clearance": ("knee_clearance",)}
"""QP row family -> the check's keys (plus "swing_zero" and "row_coverage", always)."""


def check_solution(problem, z: np.ndarray, u_k: np.ndarray, log: trial_log.TrialLog, sched: Schedule, cfg: ILCConfig,
                   model: srb.SRBParams, params: robot.RobotParams | None = None,
                   relaxed: bool = False, relaxed_workspace: bool = False) -> tuple[dict, np.ndarray]:
    """Largest violation per check key (see :data:`CHECKED`) of solution ``z``, and the re-derived Delta x (N_c+1, 6).

    ``relaxed``: the band rows were relaxed to u_k's own side (:mod:`jumpilc_core.ilc.solve`);
    ``relaxed_workspace``: the leg-workspace rows to trial k's own stance (:func:`reach_violation`, :func:`knee_violation`).
    """
    missing = [f for f in problem.all_families if f not in CHECKED]
    if missing:
        raise ILCError(f"no independent check for the QP row families {missing}")
    u_next = u_k + problem.input_change(z)
    u_next[~sched.stance_mask()] = 0.0
    checks = check_force_profile(u_next, log, sched, cfg, params, u_relax=u_k if relaxed else None)
    feet = _sagittal_feet(log, sched.n_c, legs.leg_geometry(params))  # once, for the SRB and the workspace checks
    dx = srb_prediction(log, u_next - u_k, sched, model, params, feet)
    checks["srb_dynamics"] = float(np.abs(problem.predicted_states(z) - dx[problem.chain]).max())
    families = problem.family_index[0]
    if "leg reach" in families:
        checks["leg_reach"] = max(0.0, reach_violation(problem, log, dx, cfg.reach_margin, params, relaxed_workspace,
                                                       feet))
    if "knee clearance" in families:
        checks["knee_clearance"] = max(0.0, knee_violation(problem, log, dx, cfg.knee_margin, params,
                                                           relaxed_workspace, feet))
    checks["row_coverage"] = row_coverage(problem, sched, cfg)
    return checks, dx
