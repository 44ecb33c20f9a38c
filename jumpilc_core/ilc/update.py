"""One learning update: trial k's log and command -> trial k+1's force profile (and joint reference).

:func:`ilc_update` builds the QP (:func:`jumpilc_core.ilc.build_problem`, or with ``ILCConfig.formulation =
"knots"`` the knot QP of :mod:`jumpilc_core.ilc.knots`, falling back to the 1 ms QP where it finds no solution),
solves it with the fallback policy (:func:`jumpilc_core.ilc.solve.solve`), checks the result independently
(:mod:`jumpilc_core.ilc.check`) and returns u_{k+1} with a report. :func:`next_command` adds the
joint-reference change (:func:`joint_reference_change`). :func:`condensed_update` is the paper's
dense compact QP, kept as the reference formulation for tests and benchmarks.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from .. import control
from ..io import trial_log
from ..model import legs, robot, srb
from .check import check_solution
from .config import ILCConfig, ILCError, STAGES
from .schedule import Schedule
from .constraints import input_constraints
from .error_signal import learning_errors
from .kernels import slew_limit
from .knot_solve import solve_knot_qp
from .knots import build_knot_problem
from .problem import build_problem
from .solve import solve


def ilc_update(log: trial_log.TrialLog, u_k: np.ndarray, body_ref: np.ndarray, sched: Schedule, stage: int,
               cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None,
               trial_index: int | None = None, step_scale: float = 1.0,
               final_error: np.ndarray | None = None) -> tuple[np.ndarray, dict]:
    """One learning step: the next force profile u_{k+1} (n_c, 4) and a report (errors, solve time, checks).

    ``step_scale`` > 0: the QP is asked to remove that multiple of the trial's errors (its cost is built
    from ``step_scale`` e_k; per state component: Stage III's goal gain), so a scaled step is still the
    solution of a QP under every constraint and checked as any other; 1 is the paper's update.
    """
    name = f"trial {trial_index}" if trial_index is not None else "this trial"
    t0 = time.perf_counter()
    if not np.all(np.isfinite(step_scale) & (np.asarray(step_scale) > 0.0)):
        raise ValueError(f"{name}: step_scale must be positive numbers, got {step_scale!r}")
    n, n_c, dt = sched.n, sched.n_c, sched.dt
    uk = np.asarray(u_k, float).reshape(n_c, 4)

    def checked(problem, out):
        t1 = time.perf_counter()
        checks, dx = check_solution(problem, out.z, uk, log, sched, cfg, model, params, relaxed=out.n_relaxed > 0,
                                    relaxed_workspace=out.n_relaxed_workspace > 0)
        bad = {k: v for k, v in checks.items() if not v <= cfg.check_tol}  # NaN counts as a violation
        if bad:
            raise ILCError(f"{name}: the QP solution ({out.status}, {out.solver}) violates "
                           f"{', '.join(f'{k} by {v:.3g}' for k, v in bad.items())}")
        return checks, dx, time.perf_counter() - t1

    formulation, knot_failure = cfg.formulation, None
    if formulation == "knots":
        try:
            problem = build_knot_problem(log, u_k, body_ref, sched, stage, cfg, model, params, error_scale=step_scale,
                                         final_error=final_error)
            build_s = time.perf_counter() - t0
            out = solve_knot_qp(problem, cfg, name)
            checks, dx, check_s = checked(problem, out)
        except ILCError as exc:  # no checked knot solution (the knot QP is a restriction of the 1 ms QP): the 1 ms QP
            if not cfg.fallback_solver:
                raise
            formulation, knot_failure, t0 = "1ms", str(exc), time.perf_counter()
    if formulation == "1ms":
        problem = build_problem(log, u_k, body_ref, sched, stage, cfg, model, params, name, error_scale=step_scale,
                                final_error=final_error)
        build_s = time.perf_counter() - t0
        out = solve(problem, cfg, name)
        checks, dx, check_s = checked(problem, out)
    u_next = uk + problem.input_change(out.z)
    u_next[~sched.stance_mask()] = 0.0
    sizes = {"n_variables": int(problem.n_variables), "n_input_variables": int(problem.n_input_variables)}
    if formulation == "knots":
        active, motors = problem.active_rows(out.z, out.bound, values=out.values)
        sizes.update(qp_rounds=out.rounds, qp_working_rows=out.working_rows)
    else:
        active, motors = problem.active_rows(out.z, out.h)
    dxn = dx[n_c].copy()  # the checked Delta x at N_c, carried through the flight
    dxn[:3] += (n - n_c) * dt * dxn[3:]
    status = out.status if knot_failure is None else f"{out.status}; 1 ms QP (knot QP: {knot_failure})"
    report = {"stage": stage, "qp_build_s": build_s, "qp_solve_s": out.solve_s, "qp_check_s": check_s,
              "formulation": formulation, **sizes, "checks": checks,
              "band_rows_relaxed": out.n_relaxed, "workspace_rows_relaxed": out.n_relaxed_workspace,
              "predicted_final_error": (dxn - problem.errors[n]).tolist(),
              "predicted_final_change": dxn.tolist(),
              "solver": out.solver, "qp_status": status,
              "step_scale": np.asarray(step_scale, float).tolist(),
              "qp_iterations": list(out.iterations),
              "active_rows": active, "active_torque_rows": {robot.JOINT_NAMES[m]: c for m, c in motors.items()}}
    return u_next, report


def condensed_update(log: trial_log.TrialLog, u_k: np.ndarray, body_ref: np.ndarray, sched: Schedule, stage: int,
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
    rows = input_constraints(log, uk, sched, cfg, params)
    z = qpsolvers.solve_qp(sp.csc_matrix(W), h, rows.G, rows.h, lb=rows.lb, ub=rows.ub, solver="clarabel")
    if z is None:
        raise ILCError(f"the condensed {STAGES[stage]} QP failed")
    du = np.zeros(sched.n_c * 4)
    du[free] = z
    return uk + du.reshape(sched.n_c, 4)


def joint_reference_change(log: trial_log.TrialLog, du: np.ndarray, sched: Schedule, model: srb.SRBParams,
                           params: robot.RobotParams | None = None, blend_s: float = 0.06) -> np.ndarray:
    """Delta q_d (n_c + blend, 4) at 1 ms, rad: stance legs follow the SRB-predicted body change of ``du``.

    The SRB model predicts the body's change Delta x_t (t <= N_c) under the force change; with each
    stance foot where trial k measured it, the leg angles that put the trunk there are found by the
    URDF leg's inverse kinematics (clamped to the calf range), and Delta q = q' - q is their change
    from trial k's measured posture. After each leg's scheduled lift-off (front: N_dc, rear: N_c)
    the offset fades linearly to zero over ``blend_s``. Logs only: feet, pose and joints as measured.
    """
    n_c, dt = sched.n_c, sched.dt
    B = srb.input_matrices(log, n_c, model, dt, params)
    dx = srb.predict_state_change(B, np.asarray(du, float).reshape(n_c, 4), n_c, dt)
    g = legs.leg_geometry(params)
    feet = srb.foot_positions(log, params)
    nb = int(round(blend_s / dt))
    out = np.zeros((n_c + nb, 4))
    q = log.sagittal_q()
    for i, pair, end in sched.stance_legs():
        t = np.arange(end)
        q1n, q2n, _, _, _ = srb.stance_leg_angles(log, t, dx[t], pair, feet[t, i], g)
        # the measured posture through the same (clamped) inverse, so Delta q is zero for zero Delta x
        q1o, q2o = g.inverse(pair, *g.foot(pair, q[t, 2 * i], q[t, 2 * i + 1]))
        # the smallest rotation between the two postures: the inverse returns angles in (-pi, pi], a leg's
        # reference may be beyond pi (a 2 pi jump between two samples was a 3000 rad/s reference rate)
        out[t, 2 * i], out[t, 2 * i + 1] = _wrap(q1n - q1o), _wrap(q2n - q2o)
        fade = np.linspace(1.0, 0.0, nb + 1)[1:, None]
        out[end:end + nb, 2 * i:2 * i + 2] = out[end - 1, 2 * i:2 * i + 2] * fade
    return out


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles (rad) into [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def next_command(log: trial_log.TrialLog, command: control.JumpCommand, body_ref: np.ndarray, sched: Schedule,
                 stage: int, cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None,
                 trial_index: int | None = None, step_scale: float = 1.0,
                 final_error: np.ndarray | None = None) -> tuple[control.JumpCommand, dict]:
    """The next trial's command from one trial's log and command: the QP's force profile (and joint reference).

    ``trial_index``: the trial after which the update is made (the command is for the one after it);
    ``step_scale`` as in :func:`ilc_update`.
    """
    u_k = np.asarray(command.u, float)[: sched.n_c]
    u_next, report = ilc_update(log, u_k, body_ref, sched, stage, cfg, model, params, trial_index, step_scale,
                                final_error)
    nxt = command.with_u(u_next, trial=None if trial_index is None else trial_index + 1)
    if cfg.follow_reference:
        dq = joint_reference_change(log, u_next - u_k, sched, model, params, cfg.follow_blend_s)
        moved = nxt.with_joint_offset(dq)
        nxt, clipped = within_joint_range(moved, command, params)
        report["max_abs_dq_rad"] = float(np.abs(dq).max())
        report["joint_reference_clipped_samples"] = clipped
    return nxt, report


def within_joint_range(moved: control.JumpCommand, before: control.JumpCommand,
                       params: robot.RobotParams | None = None) -> tuple[control.JumpCommand, int]:
    """``moved`` (a command whose joint reference the follow offset moved from ``before``'s) with no reference sample
    moved beyond its joint's URDF range or faster than its URDF speed limit, and how many (sample, joint) entries
    were held (a range-held sample's rate set to 0, a rate-held one's to the held reference's own slope).

    A reference that was already beyond (a lab file may be, within the import's margin) or already faster is not
    moved further out. The offset never writes a command that leaves a joint's range (issue 41, stop 51: on the
    hardware regime the rear calf's reference walked from -0.92 to +1.03 rad in four updates, past the calf's -0.92
    rad stop, and the joint PD asked 384 N m) nor one whose reference outruns the joint (stop 52: where the leg's
    inverse kinematics for the predicted stance turns by half a revolution, the offset's wrap into [-pi, pi) flipped
    the rear thigh's reference by 4.8 rad in 1 ms, a 3085 rad/s reference rate, and the PD's damping asked 6098 N m).
    Range first, then rate: a forward slew limit from the first sample, each step at most the joint's speed limit
    times the sample time (or the old reference's own step there, if larger); a slew between two in-range samples
    stays in range."""
    lo, hi = legs.sagittal_joint_limits(params)
    t = moved.t_ref
    old = np.stack([np.interp(t, before.t_ref, before.q_ref[:, j]) for j in range(4)], axis=1)
    old_qd = np.stack([np.interp(t, before.t_ref, before.qd_ref[:, j]) for j in range(4)], axis=1)
    q = np.clip(moved.q_ref, np.minimum(lo, old), np.maximum(hi, old))  # range
    range_held = q != moved.q_ref
    p = params or robot.RobotParams.default()
    vmax = p.per_sagittal(p.joint_speed_limit)
    cap = np.maximum(vmax[None, :] * np.diff(t)[:, None], np.abs(np.diff(old, axis=0)))
    if (np.abs(np.diff(q, axis=0)) > cap * (1 + 1e-9)).any():  # rate
        q = slew_limited(q, cap)
    moved_held = q != moved.q_ref
    qd = np.where(range_held, 0.0, moved.qd_ref)
    top = np.maximum(vmax[None, :], np.abs(old_qd))
    redo = (moved_held & ~range_held) | (np.abs(qd) > top * (1 + 1e-9))  # slewed, or a rate the offset's step made
    qd = np.where(redo, np.clip(np.gradient(q, t, axis=0), -top, top), qd)
    held = moved_held | redo
    if not held.any():
        return moved, 0
    return dataclasses.replace(moved, q_ref=q, qd_ref=qd), int(held.sum())


def slew_limited(q: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """(M, J) ``q`` with each step from sample i-1 to i at most ``cap[i-1]`` (M-1, J) in size, from the first one on."""
    q = np.ascontiguousarray(q, dtype=float)
    out = np.empty_like(q)
    slew_limit(q, np.ascontiguousarray(cap, dtype=float), out)
    return out
