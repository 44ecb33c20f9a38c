"""Full-body 2D trajectory optimisation of a jump (paper Sec. III-C) with CasADi + IPOPT.

Design (Crocoddyl's split: a model, a problem, a solver, a result)
------------------------------------------------------------------
* :class:`SagittalDynamics` — the 7-DoF sagittal A1 (x, z, pitch, front hip/knee, rear hip/knee; left
  and right legs lumped) as CasADi expressions, derived here by Newton-Euler from the parameters of
  :func:`jumpilc_core.robot.sagittal_model` (the one robot source): a forward pass gives every
  body's CoM acceleration and angular acceleration, each joint's generalised force is the moment
  of its subtree's inertial and gravity wrenches about the joint (the root's: their sum), i.e.
  M(q) a + h(q, v). M = d(ID)/da, h = ID(q, v, 0). Tests compare them and the foot Jacobians with
  Pinocchio. The NLP uses the inverse dynamics directly (compact, no matrix inverse).
* :class:`JumpTask` — what to jump: forward distance x of the trunk CoM and height z of the landing
  surface (0: flat ground; z > 0: a box whose top the four feet land on), final pitch.
* :class:`TOConfig` — the problem's knobs: phases N_dc, N_sc, N_fl at dt = 10 ms (defaults 0.4 s,
  0.2 s, 0.4 s: about 400 ms of flight), postures, limits, weights, IPOPT options.
* :func:`solve` — builds the NLP (Opti, semi-implicit Euler transcription) and solves it with IPOPT
  (MUMPS): M(q_k)(v_{k+1}-v_k)/dt + h(q_k, v_k) = S tau_k + J_c(q_k)^T f_k, q_{k+1} = q_k + dt v_{k+1}.
  Constraints: initial configuration at rest; stance feet fixed on the ground, swing feet and flight
  without force; final trunk x, z, pitch and the pre-landing joint posture; joint angle, speed
  (21 rad/s) and torque limits (33.5 N*m per motor, doubled for a lumped pair); the motor voltage
  |rho*tau/2 + sigma*qd| <= 21.5 V per motor; friction cone mu = 0.6 and f_z >= f_min on stance feet;
  clearance of feet, knees and trunk corners from the ground and the box. Cost: torque, torque and
  force rates (smoothness), joint speeds. Warm start: a hand-made guess (crouch, extend, ballistic arc).
* :class:`Reference` — the result at 10 ms and at 1 ms (linear interpolation): trunk CoM body
  trajectory p_d, pitch, joint q_d, qd_d, forces f_d per 2D leg (ground force on the robot), tau_d,
  schedule, solver status; :meth:`Reference.to_command` gives the controller's first-trial command.
  :func:`check_reference` re-checks every constraint with independent code (Pinocchio, numpy).
* :func:`reference` — cached entry point: ``data/references/<name>.npz`` + ``.json``; the same inputs
  (task, config, code of this module and the robot parameters) reuse the file.

Units: SI (m, rad, N, N*m, s). Forces ``f`` are (front x, front z, rear x, rear z).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import control, files, robot

FORCE_COLS = ("front_x", "front_z", "rear_x", "rear_z")
JOINT_COLS = ("front_hip", "front_knee", "rear_hip", "rear_knee")
STATE_COLS = ("x", "z", "pitch", "xd", "zd", "pitchd")


# ============================================================================================
# Model
# ============================================================================================
class SagittalDynamics:
    """CasADi functions of the 2D lumped A1: inverse dynamics, mass matrix, bias forces, kinematics (SI)."""

    def __init__(self, params: robot.RobotParams | None = None):
        import casadi as ca

        self.params = params = params or robot.RobotParams.default()
        pm = robot.sagittal_model(params)
        self.nq = nq = pm.nq
        grav = ca.DM([0.0, -9.81])
        q, v, a = (ca.SX.sym(n_, nq) for n_ in ("q", "v", "a"))

        def cross(w, r):  # (w about +y) x r, for r = (x, z)
            return w * ca.vertcat(r[1], -r[0])

        # forward pass: joint-frame origin, angle, angular rate/acceleration, origin velocity/acceleration
        pos, ang, om, al, vel, acc = {}, {}, {}, {}, {}, {}
        pos[1], ang[1], om[1], al[1] = ca.vertcat(q[0], q[1]), q[2], v[2], a[2]
        vel[1], acc[1] = ca.vertcat(v[0], v[1]), ca.vertcat(a[0], a[1])
        for j in range(2, pm.njoints):
            par = pm.parents[j]
            t = pm.jointPlacements[j].translation
            r = _rot(ang[par]) @ ca.DM([t[0], t[2]])
            pos[j] = pos[par] + r
            vel[j] = vel[par] + cross(om[par], r)
            acc[j] = acc[par] + cross(al[par], r) - om[par] ** 2 * r
            iq = j + 1  # joint j >= 2 has configuration index j + 1 (the root takes 0..2)
            ang[j], om[j], al[j] = ang[par] + q[iq], om[par] + v[iq], al[par] + a[iq]
        # body CoMs, their accelerations, and the inertial + gravity wrench of each body
        com, force, moment = {}, {}, {}
        for j in range(1, pm.njoints):
            I = pm.inertias[j]
            rc = _rot(ang[j]) @ ca.DM([I.lever[0], I.lever[2]])
            com[j] = pos[j] + rc
            ac = acc[j] + cross(al[j], rc) - om[j] ** 2 * rc
            force[j] = I.mass * (ac - grav)
            moment[j] = I.inertia[1, 1] * al[j]

        def subtree(j):
            out = [j]
            for c in range(j + 1, pm.njoints):
                if pm.parents[c] in out:
                    out.append(c)
            return out

        def moment_about(o, bodies):  # sum of (c - o) x F + I alpha, about +y
            tot = 0
            for b_ in bodies:
                r = com[b_] - o
                tot += r[1] * force[b_][0] - r[0] * force[b_][1] + moment[b_]
            return tot

        everyone = list(range(1, pm.njoints))
        gen = [sum(force[b_][0] for b_ in everyone), sum(force[b_][1] for b_ in everyone),
               moment_about(pos[1], everyone)]
        gen += [moment_about(pos[j], subtree(j)) for j in range(2, pm.njoints)]
        tau_id = ca.vertcat(*gen)
        self.inverse_dynamics = ca.Function("rnea", [q, v, a], [tau_id])  # = M(q) a + h(q, v)
        self.M = ca.Function("M", [q], [ca.jacobian(tau_id, a)])
        self.h = ca.Function("h", [q, v], [ca.substitute(tau_id, a, ca.SX.zeros(nq))])
        pts = {}
        for f in pm.frames:
            if f.name in ("front_foot", "rear_foot", "front_knee", "rear_knee"):
                t = f.placement.translation
                pts[f.name] = pos[f.parentJoint] + _rot(ang[f.parentJoint]) @ ca.DM([t[0], t[2]])
        trunk_com = np.array(robot.load_description(params).links["trunk"].com)
        pts["trunk_com"] = pos[1] + _rot(ang[1]) @ ca.DM([trunk_com[0], trunk_com[2]])
        hx, hz = params.trunk_box[0] / 2, params.trunk_box[2] / 2
        for i, (sx, sz) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
            pts[f"trunk_corner{i}"] = pos[1] + _rot(ang[1]) @ ca.DM([sx * hx, sz * hz])
        self.points = {k: ca.Function(k, [q], [p]) for k, p in pts.items()}
        self.foot_jacobian = {k: ca.Function(f"J_{k}", [q], [ca.jacobian(pts[k], q)])
                              for k in ("front_foot", "rear_foot")}
        self.pin_model = pm


def _rot(a):
    """2D rotation (x, z) of a right-hand rotation by ``a`` about +y."""
    import casadi as ca

    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, s), ca.horzcat(-s, c))


# ============================================================================================
# Problem
# ============================================================================================
@dataclass(frozen=True)
class JumpTask:
    """A jump target: trunk-CoM forward distance ``x`` (m), landing-surface height ``z`` (m), final pitch (rad).

    For ``z > 0`` (or ``box_height``) a box is placed so that all four feet land on its top: its front
    edge ``box_margin`` behind the rear feet's landing point.
    """

    x: float
    z: float = 0.0
    pitch: float = 0.0
    box_height: float | None = None
    box_margin: float = 0.06

    @property
    def surface(self) -> float:
        """Height of the landing surface, m."""
        return self.z if self.box_height is None else self.box_height

    @property
    def name(self) -> str:
        """File-friendly name, e.g. 'fwd60' or 'box50x20' (cm)."""
        if self.surface > 0:
            return f"box{round(self.x * 100)}x{round(self.surface * 100)}"
        return f"fwd{round(self.x * 100)}"


@dataclass(frozen=True)
class TOConfig:
    """Settings of the trajectory optimisation (SI units; postures are (front hip, knee, rear hip, knee))."""

    dt: float = 0.01
    n_dc: int = 40
    n_sc: int = 20
    n_fl: int = 40
    start_height: float = 0.20  # trunk origin height of the initial crouch, m
    landing_height: float = 0.26  # trunk origin height above the surface at touch-down (pre-landing posture)
    mu: float = 0.6
    f_min: float = 10.0  # N per stance 2D leg
    clearance: float = 0.02  # m, feet, knees and trunk corners above terrain
    max_pitch: float = 0.45  # rad, |pitch| bound over the whole jump
    weight_tau: float = 1e-3
    weight_dtau: float = 1e-2
    weight_df: float = 1e-4
    weight_qd: float = 1e-3
    max_iter: int = 1000
    tol: float = 1e-8

    @property
    def n(self) -> int:
        """Number of intervals N = N_dc + N_sc + N_fl."""
        return self.n_dc + self.n_sc + self.n_fl

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)


def initial_posture(cfg: TOConfig, params: robot.RobotParams | None = None) -> np.ndarray:
    """The crouch the jump starts from: feet under the hips, trunk origin at ``cfg.start_height``."""
    s = robot.standing_configuration(cfg.start_height, params)
    return np.array([s["hip"], s["knee"]] * 2)


def landing_posture(cfg: TOConfig, params: robot.RobotParams | None = None) -> np.ndarray:
    """The pre-landing posture: feet under the hips with the trunk origin ``cfg.landing_height`` above them."""
    s = robot.standing_configuration(cfg.landing_height, params)
    return np.array([s["hip"], s["knee"]] * 2)


def box_for(task: JumpTask, cfg: TOConfig, params: robot.RobotParams | None = None):
    """The box of a task (``sim.Box``) or None: front edge ``box_margin`` behind the rear feet's landing x."""
    from . import sim

    if task.surface <= 0:
        return None
    g = robot.leg_geometry(params)
    rear_landing_x = task.x + g.hip_x["rear"]
    return sim.Box(front_x=rear_landing_x - task.box_margin, height=task.surface)


# ============================================================================================
# Result
# ============================================================================================
@dataclass(frozen=True, eq=False)
class Reference:
    """A solved jump reference: 10 ms knots (``t``, N+1) and the force/torque per interval (N)."""

    t: np.ndarray  # (N+1,) s
    q: np.ndarray  # (N+1, 7) x, z, pitch (trunk frame) and the 4 joints
    v: np.ndarray  # (N+1, 7)
    body: np.ndarray  # (N+1, 6) trunk CoM x, z, pitch and rates
    f: np.ndarray  # (N, 4) ground force on the robot per 2D leg
    tau: np.ndarray  # (N, 4) lumped joint torques
    n_dc: int
    n_sc: int
    n_fl: int
    dt: float
    meta: dict = field(default_factory=dict)

    @property
    def joints(self) -> np.ndarray:
        """(N+1, 4) joint angles, rad."""
        return self.q[:, 3:]

    @property
    def joint_speeds(self) -> np.ndarray:
        """(N+1, 4) joint speeds, rad/s."""
        return self.v[:, 3:]

    def motor_torque_voltage(self, params: robot.RobotParams | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per-motor torque (N*m; the 2D model lumps a left/right pair) and voltage rho*tau + sigma*qd (V), (N, 4)."""
        p = params or robot.RobotParams.default()
        tau = self.tau / 2
        return tau, p.rho * tau + p.sigma * self.joint_speeds[:-1]

    def force_1ms(self) -> np.ndarray:
        """f_d at 1 ms over the contact phases, (N_c * 10, 4), N: linear between knots of the same phase,
        the phase's last knot held to its end (no ramp towards the next phase's zero)."""
        n_c = self.n_dc + self.n_sc
        steps = int(round(self.dt / 0.001))
        t1 = np.arange(n_c * steps) * 0.001
        out = np.zeros((len(t1), 4))
        for cols, n_end in (((0, 1), self.n_dc), ((2, 3), n_c)):
            tk = self.t[:n_end]
            sel = t1 < n_end * self.dt - 1e-9
            for j in cols:
                out[sel, j] = np.interp(t1[sel], tk, self.f[:n_end, j])  # np.interp holds the last knot
        return out

    def body_1ms(self) -> np.ndarray:
        """Body trajectory (trunk CoM x, z, pitch and rates) interpolated to 1 ms, (N*10+1, 6)."""
        t1 = np.arange(int(round(self.t[-1] / 0.001)) + 1) * 0.001
        return np.stack([np.interp(t1, self.t, self.body[:, j]) for j in range(6)], axis=1)

    def to_command(self) -> control.JumpCommand:
        """The first trial's command: PD on q_d, qd_d (10 ms) and the TO force f_d as feed-forward."""
        return control.JumpCommand(self.t, self.joints, self.joint_speeds, self.force_1ms(),
                                   self.n_dc * self.dt, self.n_sc * self.dt, self.n_fl * self.dt,
                                   self.joints[-1].copy(), name=self.meta.get("name", "reference"),
                                   meta={"source": "trajectory optimisation", "reference": self.meta.get("name")})

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (.npz) and its JSON metadata beside it (``.json``), atomically."""
        path = Path(path)
        arrays = {k: getattr(self, k) for k in ("t", "q", "v", "body", "f", "tau")}
        arrays["schedule"] = np.array([self.n_dc, self.n_sc, self.n_fl, self.dt])
        arrays["meta_json"] = np.array(files.to_json(self.meta))
        arrays["t_1ms"] = np.arange(len(self.body_1ms())) * 0.001
        arrays["body_1ms"] = self.body_1ms()
        arrays["f_1ms"] = self.force_1ms()
        files.atomic_write_npz(path, arrays)
        files.atomic_write_json(path.with_suffix(".json"), self.meta)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Reference":
        """Read a reference written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            n_dc, n_sc, n_fl, dt = z["schedule"]
            return cls(z["t"], z["q"], z["v"], z["body"], z["f"], z["tau"], int(n_dc), int(n_sc), int(n_fl),
                       float(dt), json.loads(str(z["meta_json"])))


# ============================================================================================
# Solver
# ============================================================================================
def _schedule(cfg: TOConfig) -> tuple[np.ndarray, np.ndarray]:
    """Per interval k: front in stance, rear in stance."""
    k = np.arange(cfg.n)
    front = k < cfg.n_dc
    rear = k < cfg.n_dc + cfg.n_sc
    return front, rear


TERRAIN_SHARPNESS = 0.004  # m, width of the smooth step at a box's front edge in the NLP


def _terrain(x, edge, height):
    """Smooth terrain height (m) for the NLP: ``height`` past ``edge`` (tanh step), else 0."""
    import casadi as ca

    return height * 0.5 * (1 + ca.tanh((x - edge) / TERRAIN_SHARPNESS))


def initial_guess(task: JumpTask, cfg: TOConfig, dyn: SagittalDynamics) -> dict:
    """A simple warm start: crouch, extend, a ballistic arc of the trunk to the target, land."""
    n, dt = cfg.n, cfg.dt
    params = dyn.params
    q0 = initial_posture(cfg, params)
    ql = landing_posture(cfg, params)
    ext = np.array([0.35, -0.9, 0.55, -0.9])
    t = np.arange(n + 1) * dt
    t_to = (cfg.n_dc + cfg.n_sc) * dt
    t_end = n * dt
    z0 = cfg.start_height
    z1 = task.surface + cfg.landing_height
    x_to = 0.12 * task.x
    z_to = z0 + 0.12
    T = t_end - t_to
    vx = (task.x - x_to) / T
    vz = (z1 - z_to + 0.5 * 9.81 * T**2) / T
    X = np.zeros((7, n + 1))
    for k, tk in enumerate(t):
        if tk <= t_to:
            s = tk / t_to
            X[0, k] = x_to * s**2
            X[1, k] = z0 + (z_to - z0) * s**2
            X[3:, k] = q0 + (ext - q0) * s
        else:
            tau = tk - t_to
            X[0, k] = x_to + vx * tau
            X[1, k] = z_to + vz * tau - 0.5 * 9.81 * tau**2
            s = tau / T
            X[3:, k] = ext + (ql - ext) * min(1.0, 2 * s)
    V = np.gradient(X, dt, axis=1)
    V[:, 0] = 0.0
    m = robot.load_description(params).total_mass
    front, rear = _schedule(cfg)
    F = np.zeros((4, n))
    W = m * 9.81
    F[1] = np.where(front, W / 2, 0.0)
    F[3] = np.where(front, W / 2, np.where(rear, W, 0.0))
    return {"X": X, "V": V, "F": F, "Tau": np.zeros((4, n))}


class _NLP:
    """Collects SX decision variables with bounds, constraints with bounds, and a cost."""

    def __init__(self):
        self.w, self.lbw, self.ubw, self.w0 = [], [], [], []
        self.g, self.lbg, self.ubg = [], [], []

    def var(self, name: str, shape: tuple[int, int], lb, ub, init):
        import casadi as ca

        x = ca.SX.sym(name, *shape)
        self.w.append(ca.vec(x))
        for store, val in ((self.lbw, lb), (self.ubw, ub), (self.w0, init)):
            store.append(np.broadcast_to(np.asarray(val, float), shape).ravel(order="F"))
        return x

    def eq(self, expr, value=0.0):
        self.add(expr, value, value)

    def add(self, expr, lb, ub):
        import casadi as ca

        e = ca.vec(expr)
        self.g.append(e)
        self.lbg.append(np.broadcast_to(np.asarray(lb, float), (e.shape[0],)).copy())
        self.ubg.append(np.broadcast_to(np.asarray(ub, float), (e.shape[0],)).copy())


@lru_cache(maxsize=8)
def _solver(cfg: TOConfig, params: robot.RobotParams):
    """Build (once per process and configuration) the NLP and its IPOPT solver; the task enters as bounds
    (final height, pitch, posture, CoM x) and parameters (box edge and height)."""
    import casadi as ca

    dyn = SagittalDynamics(params)
    n, dt = cfg.n, cfg.dt
    front, rear = _schedule(cfg)
    desc = robot.load_description(params)
    tau_max = 2 * params.torque_limit
    inf = np.inf
    lo_q = np.array([desc.joint("FR_thigh_joint").lower, desc.joint("FR_calf_joint").lower] * 2)
    hi_q = np.array([desc.joint("FR_thigh_joint").upper, desc.joint("FR_calf_joint").upper] * 2)
    q0 = np.r_[0.0, cfg.start_height, 0.0, initial_posture(cfg, params)]
    ql = landing_posture(cfg, params)
    P = ca.SX.sym("p", 2)  # box front edge x, box height (0: flat ground)
    edge, height = P[0], P[1]

    # ---- variables with bounds: joint angles, pitch, speeds; initial state; final posture
    lbx = np.tile(np.r_[-inf, -inf, -cfg.max_pitch, lo_q][:, None], (1, n + 1))
    ubx = np.tile(np.r_[inf, inf, cfg.max_pitch, hi_q][:, None], (1, n + 1))
    lbx[:, 0] = ubx[:, 0] = q0
    lbx[3:, n] = ubx[3:, n] = ql
    lbv = np.tile(np.r_[-inf, -inf, -inf, -np.full(4, params.joint_speed_limit)][:, None], (1, n + 1))
    ubv = -lbv
    lbv[:, 0] = ubv[:, 0] = 0.0
    # forces: stance legs f_z >= f_min, swing legs fixed at zero
    lbf = np.zeros((4, n))
    ubf = np.zeros((4, n))
    for leg, stance in ((0, front), (2, rear)):
        lbf[leg, stance], ubf[leg, stance] = -inf, inf
        lbf[leg + 1, stance], ubf[leg + 1, stance] = cfg.f_min, inf
    nlp = _NLP()
    X = nlp.var("X", (7, n + 1), lbx, ubx, 0.0)
    V = nlp.var("V", (7, n + 1), lbv, ubv, 0.0)
    Tau = nlp.var("Tau", (4, n), -tau_max, tau_max, 0.0)
    F = nlp.var("F", (4, n), lbf, ubf, 0.0)

    # ---- dynamics (semi-implicit Euler), mapped over the intervals
    q, v, vn, tau, f = (ca.SX.sym(s_, d) for s_, d in (("q", 7), ("v", 7), ("vn", 7), ("tau", 4), ("f", 4)))
    Jf = dyn.foot_jacobian["front_foot"](q)
    Jr = dyn.foot_jacobian["rear_foot"](q)
    S = ca.vertcat(ca.SX.zeros(3, 4), ca.SX.eye(4))
    res = dyn.inverse_dynamics(q, v, (vn - v) / dt) - S @ tau - Jf.T @ f[0:2] - Jr.T @ f[2:4]
    F_dyn = ca.Function("dyn", [q, v, vn, tau, f], [res]).map(n)
    nlp.eq(F_dyn(X[:, :-1], V[:, :-1], V[:, 1:], Tau, F))
    nlp.eq(X[:, 1:] - X[:, :-1] - dt * V[:, 1:])

    # ---- contact: stance feet stay where they started; friction cone
    pts = {k: dyn.points[k].map(n + 1)(X) for k in ("front_foot", "rear_foot", "front_knee", "rear_knee",
                                                     "trunk_com", "trunk_corner0", "trunk_corner1",
                                                     "trunk_corner2", "trunk_corner3")}
    pf0 = np.array(dyn.points["front_foot"](q0)).ravel()
    pr0 = np.array(dyn.points["rear_foot"](q0)).ravel()
    kf = [k for k in range(1, n + 1) if front[k - 1]]
    kr = [k for k in range(1, n + 1) if rear[k - 1]]
    nlp.eq(pts["front_foot"][:, kf] - np.tile(pf0[:, None], (1, len(kf))))
    nlp.eq(pts["rear_foot"][:, kr] - np.tile(pr0[:, None], (1, len(kr))))
    for leg, stance in ((0, front), (2, rear)):
        ks = np.nonzero(stance)[0].tolist()
        fx, fz = F[leg, ks], F[leg + 1, ks]
        nlp.add(ca.horzcat(fx - cfg.mu * fz, -fx - cfg.mu * fz), -inf, 0.0)

    # ---- final trunk-CoM x (its bound is the task's; height and pitch are variable bounds)
    i_target = sum(len(gi) for gi in nlp.lbg)
    nlp.eq(pts["trunk_com"][0, n])

    # ---- motor voltage per motor (lumped torque split in two), at both ends of each interval
    for vv in (V[3:, :-1], V[3:, 1:]):
        nlp.add(params.rho * Tau / 2 + params.sigma * vv, -params.battery_voltage, params.battery_voltage)

    # ---- clearance from the (smooth) terrain: swing feet, knees (capsule surface), trunk corners
    r = params.foot_radius
    for name, stance in (("front_foot", front), ("rear_foot", rear)):
        kk = [k for k in range(1, n + 1) if not stance[k - 1]]
        if kk:
            p = pts[name][:, kk]
            margin = np.array([cfg.clearance if k < n else 0.0 for k in kk])[None, :]
            nlp.add(p[1, :] - _terrain(p[0, :], edge, height) - r - margin, 0.0, inf)
    for name in ("front_knee", "rear_knee"):
        p = pts[name][:, 1:]
        nlp.add(p[1, :] - _terrain(p[0, :], edge, height), params.thigh_capsule_radius + cfg.clearance, inf)
    for i in range(4):
        p = pts[f"trunk_corner{i}"][:, 1:]
        nlp.add(p[1, :] - _terrain(p[0, :], edge, height), cfg.clearance, inf)

    # ---- cost: effort, smoothness, joint speeds
    J = cfg.weight_tau * ca.sumsqr(Tau) * dt
    J += cfg.weight_dtau * ca.sumsqr(Tau[:, 1:] - Tau[:, :-1])
    J += cfg.weight_df * ca.sumsqr(F[:, 1:] - F[:, :-1])
    J += cfg.weight_qd * ca.sumsqr(V[3:, :]) * dt

    prob = {"x": ca.vertcat(*nlp.w), "f": J, "g": ca.vertcat(*nlp.g), "p": P}
    opts = {"ipopt.max_iter": cfg.max_iter, "ipopt.tol": cfg.tol, "ipopt.constr_viol_tol": 1e-9,
            "ipopt.linear_solver": "mumps", "ipopt.print_level": 0, "print_time": False,
            "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive"}
    solver = ca.nlpsol("jump_to", "ipopt", prob, opts)
    bounds = {"lbx": np.concatenate(nlp.lbw), "ubx": np.concatenate(nlp.ubw), "lbg": np.concatenate(nlp.lbg),
              "ubg": np.concatenate(nlp.ubg)}
    idx = {"i_target": i_target, "z_N": 7 * n + 1, "pitch_N": 7 * n + 2, "com0_x": float(
        np.array(dyn.points["trunk_com"](q0)).ravel()[0])}
    return solver, bounds, idx, dyn, J


def solve(task: JumpTask, cfg: TOConfig | None = None, params: robot.RobotParams | None = None,
          verbose: bool = False) -> Reference:
    """Solve the jump TO for ``task``; raise RuntimeError when IPOPT fails to converge."""
    cfg = cfg or TOConfig()
    params = params or robot.RobotParams.default()
    t_build = time.perf_counter()
    solver, bounds, idx, dyn, _ = _solver(cfg, params)
    build_s = time.perf_counter() - t_build
    n, dt = cfg.n, cfg.dt
    box = box_for(task, cfg, params)
    b = {k: v.copy() for k, v in bounds.items()}
    b["lbx"][idx["z_N"]] = b["ubx"][idx["z_N"]] = task.surface + cfg.landing_height
    b["lbx"][idx["pitch_N"]] = b["ubx"][idx["pitch_N"]] = task.pitch
    b["lbg"][idx["i_target"]] = b["ubg"][idx["i_target"]] = idx["com0_x"] + task.x
    guess = initial_guess(task, cfg, dyn)
    w0 = np.concatenate([guess[k].ravel(order="F") for k in ("X", "V", "Tau", "F")])
    w0 = np.clip(w0, b["lbx"], b["ubx"])
    p = [box.front_x, box.height] if box is not None else [0.0, 0.0]
    t0 = time.perf_counter()
    sol = solver(x0=w0, p=p, **b)
    solve_s = time.perf_counter() - t0
    stats = solver.stats()
    if not stats.get("success", False):
        raise RuntimeError(f"trajectory optimisation of {task.name} failed: {stats.get('return_status')} "
                           f"after {stats.get('iter_count')} iterations")
    w = np.array(sol["x"]).ravel()
    shapes = ((7, n + 1), (7, n + 1), (4, n), (4, n))
    sizes = [a * c for a, c in shapes]
    Xs, Vs, Ts, Fs = (a.reshape(shape, order="F") for a, shape in zip(np.split(w, np.cumsum(sizes)[:-1]), shapes))
    body = _body_states(dyn, Xs.T, Vs.T)
    meta = {"name": task.name, "task": dataclasses.asdict(task), "config": cfg.to_dict(),
            "robot": params.to_dict(), "solver": "ipopt (mumps) via casadi", "status": stats.get("return_status"),
            "iterations": int(stats.get("iter_count", -1)), "solve_s": solve_s, "build_s": build_s,
            "cost": float(sol["f"]), "box": None if box is None else dataclasses.asdict(box),
            "code_version": files.code_version(),
            "phases_s": {"dc": cfg.n_dc * dt, "sc": cfg.n_sc * dt, "fl": cfg.n_fl * dt}}
    return Reference(np.arange(n + 1) * dt, Xs.T, Vs.T, body, Fs.T, Ts.T, cfg.n_dc, cfg.n_sc, cfg.n_fl, dt, meta)


def _body_states(dyn: SagittalDynamics, Q: np.ndarray, Vv: np.ndarray) -> np.ndarray:
    """Trunk-CoM x, z, pitch and rates for knot arrays Q, V (N+1, 7)."""
    import casadi as ca

    q = ca.SX.sym("q", 7)
    v = ca.SX.sym("v", 7)
    p = dyn.points["trunk_com"](q)
    pd = ca.jacobian(p, q) @ v
    f = ca.Function("body", [q, v], [ca.vertcat(p, q[2], pd, v[2])])
    out = np.array(f.map(len(Q))(Q.T, Vv.T)).T
    return out[:, [0, 1, 2, 3, 4, 5]]


# ============================================================================================
# Independent checks (Pinocchio + numpy, no CasADi)
# ============================================================================================
def check_reference(ref: Reference, params: robot.RobotParams | None = None) -> dict:
    """Largest violation (>= 0, SI units) of every constraint family of the TO, recomputed with Pinocchio."""
    import pinocchio as pin

    params = params or robot.RobotParams.default()
    cfg = TOConfig(**{k: v for k, v in ref.meta["config"].items()})
    task = JumpTask(**ref.meta["task"])
    box = box_for(task, cfg, params)
    pm = robot.sagittal_model(params)
    pd = pm.createData()
    n, dt = len(ref.f), ref.dt
    front, rear = _schedule(cfg)
    fid = {k: pm.getFrameId(k) for k in ("front_foot", "rear_foot", "front_knee", "rear_knee")}
    desc = robot.load_description(params)
    lo_q = np.array([desc.joint("FR_thigh_joint").lower, desc.joint("FR_calf_joint").lower] * 2)
    hi_q = np.array([desc.joint("FR_thigh_joint").upper, desc.joint("FR_calf_joint").upper] * 2)
    r = params.foot_radius

    def terrain(x):
        if box is None:
            return 0.0
        return box.height * 0.5 * (1 + np.tanh((x - box.front_x) / TERRAIN_SHARPNESS))

    def frames(q):
        pin.framesForwardKinematics(pm, pd, q)
        return {k: pd.oMf[i].translation[[0, 2]].copy() for k, i in fid.items()}

    viol = {k: 0.0 for k in ("dynamics", "integration", "initial", "stance_feet", "swing_force", "friction",
                             "min_normal_force", "final_target", "joint_angle", "joint_speed", "torque", "voltage",
                             "clearance", "pitch")}

    def up(key, val):
        viol[key] = max(viol[key], float(val))

    Q, Vv = ref.q, ref.v
    fr0 = frames(Q[0])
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
        up("dynamics", np.abs(res).max() * dt)  # as a velocity error per step, m/s or rad/s
        up("integration", np.abs(Q[k + 1] - Q[k] - dt * vn).max())
        for leg, stance in ((0, front[k]), (2, rear[k])):
            fx, fz = ref.f[k, leg], ref.f[k, leg + 1]
            if stance:
                up("min_normal_force", cfg.f_min - fz)
                up("friction", abs(fx) - cfg.mu * fz)
            else:
                up("swing_force", max(abs(fx), abs(fz)))
    for k in range(n + 1):
        fr = frames(Q[k])
        kk = min(k, n - 1)
        if front[kk]:
            up("stance_feet", np.abs(fr["front_foot"] - fr0["front_foot"]).max())
        if rear[kk]:
            up("stance_feet", np.abs(fr["rear_foot"] - fr0["rear_foot"]).max())
        if k >= 1:
            for name, stance in (("front_foot", front[k - 1]), ("rear_foot", rear[k - 1])):
                if not stance:
                    need = terrain(fr[name][0]) + r + (cfg.clearance if k < n else 0.0)
                    up("clearance", need - fr[name][1])
            for name in ("front_knee", "rear_knee"):
                up("clearance", terrain(fr[name][0]) + params.thigh_capsule_radius + cfg.clearance - fr[name][1])
            R = np.array([[np.cos(Q[k, 2]), np.sin(Q[k, 2])], [-np.sin(Q[k, 2]), np.cos(Q[k, 2])]])
            hx, hz = params.trunk_box[0] / 2, params.trunk_box[2] / 2
            for sx, sz in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                c = Q[k, :2] + R @ np.array([sx * hx, sz * hz])
                up("clearance", terrain(c[0]) + cfg.clearance - c[1])
    q0 = np.r_[0.0, cfg.start_height, 0.0, initial_posture(cfg, params)]
    up("initial", max(np.abs(Q[0] - q0).max(), np.abs(Vv[0]).max()))
    ql = landing_posture(cfg, params)
    up("final_target", max(abs(ref.body[-1, 0] - ref.body[0, 0] - task.x),
                           abs(Q[-1, 1] - (task.surface + cfg.landing_height)), abs(Q[-1, 2] - task.pitch),
                           np.abs(Q[-1, 3:] - ql).max()))
    up("joint_angle", max((lo_q - Q[:, 3:]).max(), (Q[:, 3:] - hi_q).max()))
    up("joint_speed", np.abs(Vv[:, 3:]).max() - params.joint_speed_limit)
    up("pitch", np.abs(Q[:, 2]).max() - cfg.max_pitch)
    up("torque", np.abs(ref.tau).max() - 2 * params.torque_limit)
    for vv in (Vv[:-1, 3:], Vv[1:, 3:]):
        up("voltage", np.abs(params.rho * ref.tau / 2 + params.sigma * vv).max() - params.battery_voltage)
    return viol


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


# ============================================================================================
# Cached entry point
# ============================================================================================
def reference_digest(task: JumpTask, cfg: TOConfig, params: robot.RobotParams) -> str:
    """Content hash of everything a reference depends on: task, config, robot, and this module's source."""
    h = hashlib.sha256()
    h.update(files.to_json({"task": dataclasses.asdict(task), "config": cfg.to_dict(),
                            "robot": params.to_dict()}).encode())
    h.update(Path(__file__).read_bytes())
    h.update(Path(robot.__file__).read_bytes())
    return h.hexdigest()[:16]


def reference(x: float, z: float = 0.0, box_height: float | None = None, pitch: float = 0.0,
              out: str | Path | None = None, config: TOConfig | None = None,
              params: robot.RobotParams | None = None, verbose: bool = False) -> Reference:
    """Solve (or reuse from ``out``) the reference for a jump of ``x`` m onto a surface ``z`` m high."""
    task = JumpTask(x=x, z=z, pitch=pitch, box_height=box_height)
    cfg = config or TOConfig()
    params = params or robot.RobotParams.default()
    digest = reference_digest(task, cfg, params)
    if out is not None and Path(out).exists():
        try:
            ref = Reference.load(out)
            if ref.meta.get("digest") == digest:
                return ref
        except (OSError, ValueError, KeyError):
            pass
    ref = solve(task, cfg, params, verbose=verbose)
    ref.meta["digest"] = digest
    ref.meta["checks"] = check_reference(ref, params)
    if out is not None:
        ref.save(out)
    return ref
