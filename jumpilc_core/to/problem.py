"""The problem (not the solver): the jump NLP as CasADi SX expressions, variables, constraints and their bounds.

Semi-implicit Euler transcription: M(q_k)(v_{k+1}-v_k)/dt + h(q_k, v_k) = S tau_k + J_c(q_k)^T f_k,
q_{k+1} = q_k + dt v_{k+1}. Constraints: initial configuration at rest; stance feet fixed on the
ground, swing feet and flight without force; final trunk x, z, pitch and the pre-landing joint
posture; joint angle, speed and torque limits of the robot's URDF per joint kind (A1: 21 rad/s, 33.5 N*m
per motor, doubled for a lumped pair; times ``TOConfig.torque_margin``); the motor voltage |rho*tau/2 + sigma*qd| <= the battery's (A1: 21.5 V); friction cone mu = 0.6 and
f_z >= f_min on stance feet; clearance of feet, knees and trunk corners from the ground and the box.
Cost: torque, torque and force rates (smoothness), joint speeds. The task enters as bounds (final
height, pitch, CoM x; set by :func:`jumpilc_core.to.solve`) and parameters (box edge and height),
so one problem serves every task of a configuration. The expressions are built in a fixed order: IPOPT's
iterates depend on the exact expression graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import legs, robot
from .dynamics import SagittalDynamics
from .task import TOConfig, _schedule, initial_posture, landing_posture

TERRAIN_SHARPNESS = 0.004  # m, width of the smooth step at a box's front edge in the NLP
_POINTS = ("front_foot", "rear_foot", "front_knee", "rear_knee", "trunk_com", "trunk_corner0", "trunk_corner1",
           "trunk_corner2", "trunk_corner3")


def _terrain(x, edge, height):
    """Smooth terrain height (m) for the NLP: ``height`` past ``edge`` (tanh step), else 0."""
    import casadi as ca

    return height * 0.5 * (1 + ca.tanh((x - edge) / TERRAIN_SHARPNESS))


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


@dataclass
class JumpProblem:
    """The transcribed jump: variables and constraints with bounds (``nlp``), cost, parameters and indices."""

    nlp: _NLP
    cost: object  # SX scalar
    p: object  # SX (2,): box front edge x, box height (0: flat ground)
    dyn: SagittalDynamics
    q0: np.ndarray  # initial configuration (7,)
    i_target: int  # constraint index of the final trunk-CoM x


def build_problem(cfg: TOConfig, params: robot.RobotParams) -> JumpProblem:
    """Build the NLP of configuration ``cfg``; every expression in the same order (bit-identical solves)."""
    import casadi as ca

    dyn = SagittalDynamics(params)
    n = cfg.n
    front, rear = _schedule(cfg)
    lo_q, hi_q = legs.sagittal_joint_limits(params)
    q0 = np.r_[0.0, cfg.start_height, 0.0, initial_posture(cfg, params)]
    ql = landing_posture(cfg, params)
    P = ca.SX.sym("p", 2)  # box front edge x, box height (0: flat ground)
    edge, height = P[0], P[1]
    nlp = _NLP()
    X, V, Tau, F = _add_variables(nlp, cfg, params, front, rear, lo_q, hi_q, q0, ql)
    _add_dynamics(nlp, dyn, cfg, X, V, Tau, F)
    pts = {k: dyn.points[k].map(n + 1)(X) for k in _POINTS}
    _add_contact(nlp, dyn, cfg, pts, F, q0, front, rear)
    # ---- final trunk-CoM x (its bound is the task's; height and pitch are variable bounds)
    i_target = sum(len(gi) for gi in nlp.lbg)
    nlp.eq(pts["trunk_com"][0, n])
    _add_voltage(nlp, params, V, Tau)
    _add_clearance(nlp, cfg, params, pts, edge, height, front, rear)
    J = _cost(cfg, V, Tau, F)
    return JumpProblem(nlp, J, P, dyn, q0, i_target)


def _add_variables(nlp: _NLP, cfg: TOConfig, params: robot.RobotParams, front, rear, lo_q, hi_q, q0, ql):
    """Decision variables X, V (7, N+1), Tau, F (4, N) with bounds: joint angles, pitch, speeds, torques;
    initial state; final posture; stance legs f_z >= f_min, swing legs fixed at zero force."""
    n = cfg.n
    tau_max = np.tile(cfg.torque_margin * 2 * params.per_sagittal(params.torque_limit)[:, None], (1, n))
    inf = np.inf
    lbx = np.tile(np.r_[-inf, -inf, -cfg.max_pitch, lo_q][:, None], (1, n + 1))
    ubx = np.tile(np.r_[inf, inf, cfg.max_pitch, hi_q][:, None], (1, n + 1))
    lbx[:, 0] = ubx[:, 0] = q0
    lbx[3:, n] = ubx[3:, n] = ql
    lbv = np.tile(np.r_[-inf, -inf, -inf, -params.per_sagittal(params.joint_speed_limit)][:, None], (1, n + 1))
    ubv = -lbv
    lbv[:, 0] = ubv[:, 0] = 0.0
    lbf = np.zeros((4, n))
    ubf = np.zeros((4, n))
    for leg, stance in ((0, front), (2, rear)):
        lbf[leg, stance], ubf[leg, stance] = -inf, inf
        lbf[leg + 1, stance], ubf[leg + 1, stance] = cfg.f_min, inf
    X = nlp.var("X", (7, n + 1), lbx, ubx, 0.0)
    V = nlp.var("V", (7, n + 1), lbv, ubv, 0.0)
    Tau = nlp.var("Tau", (4, n), -tau_max, tau_max, 0.0)
    F = nlp.var("F", (4, n), lbf, ubf, 0.0)
    return X, V, Tau, F


def _add_dynamics(nlp: _NLP, dyn: SagittalDynamics, cfg: TOConfig, X, V, Tau, F) -> None:
    """Semi-implicit Euler dynamics and integration, mapped over the intervals."""
    import casadi as ca

    n, dt = cfg.n, cfg.dt
    q, v, vn, tau, f = (ca.SX.sym(s_, d) for s_, d in (("q", 7), ("v", 7), ("vn", 7), ("tau", 4), ("f", 4)))
    Jf = dyn.foot_jacobian["front_foot"](q)
    Jr = dyn.foot_jacobian["rear_foot"](q)
    S = ca.vertcat(ca.SX.zeros(3, 4), ca.SX.eye(4))
    res = dyn.inverse_dynamics(q, v, (vn - v) / dt) - S @ tau - Jf.T @ f[0:2] - Jr.T @ f[2:4]
    F_dyn = ca.Function("dyn", [q, v, vn, tau, f], [res]).map(n)
    nlp.eq(F_dyn(X[:, :-1], V[:, :-1], V[:, 1:], Tau, F))
    nlp.eq(X[:, 1:] - X[:, :-1] - dt * V[:, 1:])


def _add_contact(nlp: _NLP, dyn: SagittalDynamics, cfg: TOConfig, pts: dict, F, q0, front, rear) -> None:
    """Stance feet stay where they started; friction cone on the stance legs."""
    import casadi as ca

    n = cfg.n
    inf = np.inf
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


def _add_voltage(nlp: _NLP, params: robot.RobotParams, V, Tau) -> None:
    """Motor voltage per motor (lumped torque split in two), at both ends of each interval."""
    import casadi as ca

    n = Tau.shape[1]
    rho = ca.DM(np.tile(params.per_sagittal(params.rho_kind)[:, None], (1, n)))
    sigma = ca.DM(np.tile(params.per_sagittal(params.sigma_kind)[:, None], (1, n)))
    for vv in (V[3:, :-1], V[3:, 1:]):
        nlp.add(rho * Tau / 2 + sigma * vv, -params.battery_voltage, params.battery_voltage)


def _add_clearance(nlp: _NLP, cfg: TOConfig, params: robot.RobotParams, pts: dict, edge, height,
                   front, rear) -> None:
    """Clearance from the (smooth) terrain: swing feet, knees (capsule surface), trunk corners."""
    n = cfg.n
    inf = np.inf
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


def _cost(cfg: TOConfig, V, Tau, F):
    """Cost: effort, smoothness (torque and force rates), joint speeds."""
    import casadi as ca

    dt = cfg.dt
    J = cfg.weight_tau * ca.sumsqr(Tau) * dt
    J += cfg.weight_dtau * ca.sumsqr(Tau[:, 1:] - Tau[:, :-1])
    J += cfg.weight_df * ca.sumsqr(F[:, 1:] - F[:, :-1])
    J += cfg.weight_qd * ca.sumsqr(V[3:, :]) * dt
    return J
