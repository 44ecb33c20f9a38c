"""SRB convex MPC baseline (paper Sec. IV-A): track the TO body reference with an online force QP.

Design. Every ``period_s`` inside the 1 kHz loop, a condensed QP over a horizon of ``horizon``
steps (25 ms while the schedule has a leg in contact, 100 ms in flight; the authors' hardware MPC)
chooses the ground forces per 2D leg (front x, front z, rear x, rear z) that make the single rigid
body (:mod:`jumpilc_core.model.srb`: URDF mass, composite pitch inertia) follow the TO body trajectory:

    min sum_i (x_i - x_ref,i)^T Q (x_i - x_ref,i) + (u_i - u_ref,i)^T R (u_i - u_ref,i)
    s.t. x_{i+1} = A_i x_i + B_i u_i + c_i (zero-order hold, gravity in c_i),
         |f_x| <= mu f_z, f_min <= f_z <= f_max on scheduled stance legs, f = 0 otherwise.

The stance feet stay where they are measured at the call; the moment arms use the reference CoM
at each horizon step (the usual convex-MPC linearisation). u_ref is the TO force profile. The
first step's force goes to the joint controller (:mod:`jumpilc_core.control`, joint PD on the TO
joint reference underneath), which applies it as -J^T R^T u until the next call.

OSQP is set up once per trial with a fixed sparsity: the constraint matrix never changes (the
schedule only moves bounds), and P, q and the bounds are updated at each call. Solves are
warm-started. The solve time of every call is logged (``mpc_solve_ms`` in the summary).
Everything the MPC reads is the sensor row (trunk pose and twist, joint angles) as on hardware.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import control, ilc, sim
from ..ilc import constraints
from ..io import files, trial_log
from ..model import robot, srb
from ..model.legs import LegGeometry, leg_geometry


@dataclass(frozen=True)
class MPCConfig:
    """Settings of the SRB-MPC baseline (SI units); weights chosen on the tuning set (jumpilc_core.experiments.tuning)."""

    horizon: int = 10
    dt_contact: float = 0.025  # s per horizon step while a leg is scheduled in contact
    dt_flight: float = 0.1  # s per horizon step in flight
    period_s: float = 0.005  # s between MPC calls in the 1 kHz loop
    q: tuple[float, ...] = (1000.0, 1000.0, 500.0, 2.0, 2.0, 1.0)  # weights on (x, z, pitch, xd, zd, pitchd)
    r: float = 1e-5  # weight on (u - u_ref), per N^2 (q[:3], r: chosen on the tuning set, jumpilc_core.experiments.tuning.mpc_study)
    mu: float = 0.6
    f_min: float = 0.0  # N per 2D leg
    f_max: float = 400.0  # N per 2D leg
    eps: float = 1e-5  # OSQP tolerance

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)


def body_state(sensor: np.ndarray, com_b: np.ndarray) -> np.ndarray:
    """(x, z, pitch, xd, zd, pitchd) of the trunk CoM from one sensor row (m, rad, m/s, rad/s)."""
    L = control.SENSOR_LAYOUT
    pos, q = sensor[L["pos"][0]:L["pos"][1]], sensor[L["quat"][0]:L["quat"][1]]
    v, w = sensor[L["linvel"][0]:L["linvel"][1]], sensor[L["angvel"][0]:L["angvel"][1]]
    R = trial_log.quat_to_matrix(q[None])[0]
    rc = R @ com_b
    com, vcom = pos + rc, v + np.cross(w, rc)
    return np.array([com[0], com[2], np.arctan2(R[0, 2], R[2, 2]), vcom[0], vcom[2], w[1]])


def feet_world(sensor: np.ndarray, geom: LegGeometry) -> np.ndarray:
    """(2, 2) world (x, z) of the front and rear foot centres (left/right mean) from one sensor row, m."""
    L = control.SENSOR_LAYOUT
    pos, q4 = sensor[L["pos"][0]:L["pos"][1]], sensor[L["quat"][0]:L["quat"][1]]
    R = trial_log.quat_to_matrix(q4[None])[0]
    th = np.arctan2(R[0, 2], R[2, 2])
    c, s = np.cos(th), np.sin(th)
    q = sensor[L["q"][0]:L["q"][1]].reshape(4, 3)
    out = np.empty((2, 2))
    for i, (pair, legs) in enumerate((("front", (0, 1)), ("rear", (2, 3)))):
        q1, q2 = q[list(legs), 1].mean(), q[list(legs), 2].mean()
        bx, bz = geom.foot(pair, q1, q2)
        out[i] = (pos[0] + c * bx + s * bz, pos[2] - s * bx + c * bz)
    return out


class SRBMPC:
    """The MPC of one trial: call :meth:`__call__` as ``sim.run_trial``'s ``on_step`` hook."""

    def __init__(self, command: control.JumpCommand, body_ref: np.ndarray, cfg: MPCConfig | None = None,
                 model: srb.SRBParams | None = None, params: robot.RobotParams | None = None):
        import osqp
        import scipy.sparse as sp

        self.cmd, self.cfg = command, cfg or MPCConfig()
        self.body_ref = np.asarray(body_ref, float)  # (N+1, 6) at 1 ms, x from the start
        self.model = model or srb.SRBParams.from_robot(command.q_ref[0], params)
        self.geom = leg_geometry(params)
        self.com_b = np.array(robot.load_description(params).links["trunk"].com)
        self.u_ref = np.asarray(command.u, float)
        self.n_u = 4 * self.cfg.horizon
        self.period = max(1, int(round(self.cfg.period_s / command.u_dt)))
        self.x0 = None
        self.solve_ms: list[float] = []
        self.status: list[str] = []
        # fixed constraint rows per (step, pair): fx - mu fz, -fx - mu fz, fz, fx
        rows, cols, vals = [], [], []
        for i in range(self.cfg.horizon):
            for pair in (0, 1):
                jx, jz, r = 4 * i + 2 * pair, 4 * i + 2 * pair + 1, 4 * (2 * i + pair)
                rows += [r, r, r + 1, r + 1, r + 2, r + 3]
                cols += [jx, jz, jx, jz, jz, jx]
                vals += [1.0, -self.cfg.mu, -1.0, -self.cfg.mu, 1.0, 1.0]
        self.A = sp.csc_matrix((vals, (rows, cols)), shape=(8 * self.cfg.horizon, self.n_u))
        self._triu = np.triu_indices(self.n_u)
        P0 = sp.csc_matrix(np.triu(np.ones((self.n_u, self.n_u))))
        self.solver = osqp.OSQP()
        self.solver.setup(P=P0, q=np.zeros(self.n_u), A=self.A, l=-np.ones(self.A.shape[0]),
                          u=np.ones(self.A.shape[0]), eps_abs=self.cfg.eps, eps_rel=self.cfg.eps, warm_starting=True,
                          polishing=False, verbose=False, max_iter=4000)
        self._P_order = self._csc_order(P0)

    @staticmethod
    def _csc_order(P0) -> tuple[np.ndarray, np.ndarray]:
        """Row and column of each stored entry of the upper-triangular dense pattern (CSC order)."""
        P0 = P0.tocsc()
        cols = np.repeat(np.arange(P0.shape[1]), np.diff(P0.indptr))
        return P0.indices.copy(), cols

    def _steps(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Start times and lengths of the horizon steps from t (s)."""
        ts, dts = [], []
        tt = t
        for _ in range(self.cfg.horizon):
            dt = self.cfg.dt_contact if tt < self.cmd.t_contact else self.cfg.dt_flight
            ts.append(tt)
            dts.append(dt)
            tt += dt
        return np.array(ts), np.array(dts)

    def _ref_at(self, t: np.ndarray) -> np.ndarray:
        i = np.clip(np.rint(t / self.cmd.u_dt).astype(int), 0, len(self.body_ref) - 1)
        ref = self.body_ref[i].copy()
        ref[:, 0] += self.x0[0] - self.body_ref[0, 0]
        return ref

    def condensed(self, t: float, feet: np.ndarray):
        """Prediction X_i = Sx_i x + Su_i U + Sc_i over the horizon from t (s) with stance feet (2, 2), m.

        Returns (ts, dts, Sx (H, 6, 6), Su (H, 6, 4H), Sc (H, 6)), built by recursion over the steps.
        """
        H = self.cfg.horizon
        ts, dts = self._steps(t)
        com_r = self._ref_at(ts)[:, :2]
        Bc = srb.continuous_input_matrix(feet[None, :, :] - com_r[:, None, :], self.model)[:, 3:, :]  # (H, 3, 4)
        # condensed prediction: X_i = Sx_i x + Su_i U + Sc_i, by recursion
        Sx = np.zeros((H, 6, 6))
        Su = np.zeros((H, 6, self.n_u))
        Sc = np.zeros((H, 6))
        Xp, Up, cp = np.eye(6), np.zeros((6, self.n_u)), np.zeros(6)
        g = np.array([0.0, -srb.GRAVITY, 0.0])
        for i in range(H):
            dt = dts[i]
            A = np.eye(6)
            A[0, 3] = A[1, 4] = A[2, 5] = dt
            B = np.vstack([0.5 * dt ** 2 * Bc[i], dt * Bc[i]])
            c = np.r_[0.5 * dt ** 2 * g, dt * g]
            Xp, Up, cp = A @ Xp, A @ Up, A @ cp + c
            Up[:, 4 * i:4 * i + 4] += B
            Sx[i], Su[i], Sc[i] = Xp, Up, cp
        return ts, dts, Sx, Su, Sc

    def plan(self, t: float, x: np.ndarray, feet: np.ndarray) -> np.ndarray:
        """The horizon's forces (horizon, 4), N, from state x (6,) and stance feet (2, 2) at time t (s)."""
        cfg, H = self.cfg, self.cfg.horizon
        ts, dts, Sx, Su, Sc = self.condensed(t, feet)
        xr = self._ref_at(ts + dts)  # reference at the end of each step
        Q = np.asarray(cfg.q, float)
        free = Sx @ x + Sc - xr  # (H, 6)
        G = Su.reshape(6 * H, self.n_u)
        Qb = np.tile(Q, H)
        k_ref = np.clip(np.rint(ts / self.cmd.u_dt).astype(int), 0, len(self.u_ref) - 1)
        contact = np.stack([ts < self.cmd.t_dc, ts < self.cmd.t_contact], axis=1)  # (H, 2)
        ur = self.u_ref[k_ref] * np.repeat(contact, 2, axis=1)
        P = 2 * (G.T @ (Qb[:, None] * G) + cfg.r * np.eye(self.n_u))
        qv = 2 * G.T @ (Qb * free.ravel()) - 2 * cfg.r * ur.ravel()
        lo = np.empty(8 * H)
        hi = np.empty(8 * H)
        for i in range(H):
            for pair in (0, 1):
                r = 4 * (2 * i + pair)
                if contact[i, pair]:
                    lo[r:r + 4] = (-np.inf, -np.inf, cfg.f_min, -np.inf)
                    hi[r:r + 4] = (0.0, 0.0, cfg.f_max, np.inf)
                else:
                    lo[r:r + 4] = 0.0
                    hi[r:r + 4] = 0.0
        ri, ci = self._P_order
        self.solver.update(Px=P[ri, ci], q=qv, l=lo, u=hi)
        res = self.solver.solve(raise_error=False)
        self.status.append(str(res.info.status))
        U = res.x if res.x is not None and np.all(np.isfinite(res.x)) else ur.ravel()
        return self._within_limits(np.asarray(U, float).reshape(H, 4), contact)

    def _within_limits(self, U: np.ndarray, contact: np.ndarray) -> np.ndarray:
        """U projected onto the QP's own limits (OSQP meets them to its tolerance eps only, ~1e-3 N at 400 N).

        Swing legs get zero force, f_min <= f_z <= f_max and |f_x| <= mu f_z per 2D leg in contact.
        """
        return constraints.within_force_limits(U, np.repeat(contact, 2, axis=1), self.cfg.mu, self.cfg.f_min,
                                                   self.cfg.f_max)

    def __call__(self, k: int, t: float, sensor: np.ndarray, controller: control.JumpController) -> None:
        """``on_step`` hook: every ``period`` steps in contact, plan and write the forces into the controller."""
        x = body_state(sensor, self.com_b)
        if self.x0 is None:
            self.x0 = x.copy()
        if k % self.period or t >= self.cmd.t_contact or k >= len(controller.u):
            return
        t0 = time.perf_counter()
        U = self.plan(t, x, feet_world(sensor, self.geom))
        self.solve_ms.append(1e3 * (time.perf_counter() - t0))
        end = min(k + self.period, len(controller.u))
        controller.u[k:end] = U[0]


def run(start: ilc.Start, target: ilc.Target, out: str | Path, plant_config=None, cfg: MPCConfig | None = None,
        controller_config: control.ControllerConfig | None = None, duration: float = 1.5) -> dict:
    """One SRB-MPC jump into folder ``out`` (trial log, summary.json with the learner's row + mpc_solve_ms)."""

    out = Path(out)
    cfg = cfg or MPCConfig()
    plant_config = plant_config or sim.plant_for(target, params=start.robot_params)
    controller_config = controller_config or control.ControllerConfig()
    config = {"method": "srb-mpc", "target": target.to_dict(), "start": {"kind": start.kind, "path": start.source},
              "plant": plant_config.to_dict(), "mpc": cfg.to_dict(), "controller": controller_config.to_dict(),
              "duration_s": duration, "code_version": files.code_version()}
    log_path = out / "trials" / "trial_001.npz"
    if (out / "summary.json").exists() and log_path.exists():
        return files.read_json(out / "summary.json")
    files.atomic_write_json(out / "config.json", config, overwrite=True)
    body = start.target_state(target)
    mpc = SRBMPC(start.command, body, cfg, params=start.robot_params.nominal())
    cmd = start.command.with_u(np.array(start.command.u, float, copy=True))
    log = sim.run_trial(sim.Plant(plant_config), cmd, duration, controller_config, on_step=mpc,
                        meta={"method": "srb-mpc", "run": str(out)})
    log.save(log_path, overwrite=True)
    sched = ilc.Schedule.of(start.command)
    row = ilc.summary_row(1, None, log, body, sched.n, None)
    ms = np.asarray(mpc.solve_ms)
    row["mpc_solve_ms"] = {"median": float(np.median(ms)), "p95": float(np.percentile(ms, 95)),
                           "max": float(ms.max()), "calls": int(len(ms)),
                           "not_solved": int(sum(s != "solved" for s in mpc.status))}
    row["x_cm_reached"] = 100 * float(log.eval_state[0] - log.x[0])  # how far the jump got, at t = N
    summary = {"method": "srb-mpc", "target": target.to_dict(), "trials": [row],
               "reached_at_trial": 1 if ilc.reached(row, ilc.ILCConfig()) else None, "source": "simulation",
               "start": config["start"]}
    files.atomic_write_json(out / "summary.json", summary, overwrite=True)
    return summary
