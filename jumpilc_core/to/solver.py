"""The solver: IPOPT (MUMPS) on the jump problem, the warm start, and :func:`solve` (task -> :class:`Reference`)."""

from __future__ import annotations

import dataclasses
import time
from functools import lru_cache

import numpy as np

from ..io import files
from ..model import robot
from .dynamics import SagittalDynamics
from .problem import build_problem
from .result import Reference
from .task import JumpTask, TOConfig, _schedule, box_for, initial_posture, landing_posture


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


@lru_cache(maxsize=8)
def _solver(cfg: TOConfig, params: robot.RobotParams):
    """Build (once per process and configuration) the NLP and its IPOPT solver; the task enters as bounds
    (final height, pitch, posture, CoM x) and parameters (box edge and height)."""
    import casadi as ca

    pb = build_problem(cfg, params)
    nlp, J, dyn, n = pb.nlp, pb.cost, pb.dyn, cfg.n
    prob = {"x": ca.vertcat(*nlp.w), "f": J, "g": ca.vertcat(*nlp.g), "p": pb.p}
    opts = {"ipopt.max_iter": cfg.max_iter, "ipopt.tol": cfg.tol, "ipopt.constr_viol_tol": 1e-9,
            "ipopt.linear_solver": "mumps", "ipopt.print_level": 0, "print_time": False,
            "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive"}
    solver = ca.nlpsol("jump_to", "ipopt", prob, opts)
    bounds = {"lbx": np.concatenate(nlp.lbw), "ubx": np.concatenate(nlp.ubw), "lbg": np.concatenate(nlp.lbg),
              "ubg": np.concatenate(nlp.ubg)}
    idx = {"i_target": pb.i_target, "z_N": 7 * n + 1, "pitch_N": 7 * n + 2, "com0_x": float(
        np.array(dyn.points["trunk_com"](pb.q0)).ravel()[0])}
    return solver, bounds, idx, dyn, J


def solve(task: JumpTask, cfg: TOConfig | None = None, params: robot.RobotParams | None = None,
          verbose: bool = False) -> Reference:
    """Solve the jump TO for ``task``; raise RuntimeError when IPOPT fails to converge."""
    params = params or robot.RobotParams.default()
    cfg = (cfg or TOConfig()).for_robot(params)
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
