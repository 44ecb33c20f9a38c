"""The learner's QP on the reference's 10 ms knot grid, states at the knots: the fast formulation.

Why: the 1 ms QP (:mod:`.problem`) has 2000 force and 3600 state variables and 16 000 rows, and an
interior-point solve of it costs 50-120 ms; our TO references are sampled at 10 ms and interpolated
linearly to 1 ms within each contact phase (the phase's last knot held to its end,
:class:`jumpilc_core.to.Reference`), as the paper's are. Here the force change is a linear
interpolation of knots on that grid, and the QP is built and solved in those terms:

* **Variables** z = (X_0..X_J, w): the SRB state change X_j at the shooting nodes tau_j = 10 j (and N_c),
  and the force-change knots w (per 2D leg, one (f_x, f_z) every :data:`STEP` samples of its stance and one at
  its last stance sample: :class:`KnotGrid`). Delta u_t = (1 - a_t) w_k + a_t w_{k+1}.
* **Dynamics**: X_{j+1} = L_j(end) (X_j, w_loc(j)) exactly (the 1 ms chain Delta x_{t+1} = A Delta x_t +
  B_{k,t} Delta u_t summed over the interval; A is a double integrator, so the interval's map is two
  cumulative sums of B_{k,t} Delta u_t), and every 1 ms state change is Delta x_{tau_j + s} = L_s (X_j, w_loc(j)).
* **Cost**: the 1 ms problem's, summed exactly over the 1 ms instants of each interval into a 14 x 14 block
  (window errors, stance trust, Q^u per 1 ms sample), the flight instants in closed form on X_J.
* **Rows, exact and few**: friction and force bounds at the knots (when u_k is linear between the knots of
  each leg's stance, as every profile this learner writes from a TO reference is, the cone and the bounds
  then hold at every 1 ms sample: the force set is convex), else at every 1 ms sample; torque/voltage rows
  at every 1 ms instant, less those the force set itself implies (the row's largest value over the four
  vertices of {f_min <= f_z <= f_max, |f_x| <= mu f_z} is within its bound); leg reach and knee clearance
  at every 1 ms instant. Those 1 ms rows enter by **constraint generation**: solve with the rows held so
  far (first: the knots' rows), evaluate every candidate row at the solution, add the violated ones,
  solve again, until none is violated. The last solution is then the optimum of the whole knot problem
  (optimal with a subset of its rows, feasible for all of them).

Solve (:mod:`.knot_solve`): the states eliminated (:attr:`KnotProblem.condensed`: X_j = T[j] w, a dense Hessian on
the knots) and Goldfarb-Idnani's dual active set over the rows held, each round adding the rows its solution breaks
and continuing from where it stood (a fast kernel on the rows' Gram matrix, a robust one on a QR factor where that
cannot settle, which also decides infeasibility and solves with the relaxations of :mod:`.solve`); where both fail,
:func:`jumpilc_core.ilc.ilc_update` uses the 1 ms QP.

What it is not: the knot problem is a restriction of the 1 ms problem (Delta u piecewise linear on the
grid), so its optimum differs from the 1 ms one where the 1 ms optimum uses sharper changes, mostly in the
last 10 ms before lift-off; ``tests/test_knots.py`` bounds that difference on recorded tuning-set QPs,
and the 1 ms QP stays the reference formulation (``ILCConfig.formulation = "1ms"``, and the paper's:
:meth:`ILCConfig.paper_literal`). Every solution passes the same independent check at every 1 ms sample
(:mod:`.check`) before it is used.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..io import trial_log
from ..model import robot, srb
from . import constraints, kernels
from .config import ILCConfig, ILCError
from .error_signal import learning_errors
from .problem import RowFamilies
from .schedule import Schedule

STEP = 10
"""1 ms samples per knot interval: the reference's 10 ms grid."""

LINEAR_TOL = 1e-9
"""N: largest deviation of u_k from its knots' interpolation for the knots' friction and bound rows to stand for
every 1 ms sample (else those rows are 1 ms candidates too)."""


@dataclass(frozen=True, eq=False)
class KnotGrid:
    """The force-change basis: per 1 ms instant t < N_c and 2D leg, the columns of its two knots' f_x and weights.

    Knots per leg: every ``step`` samples from 0, and the leg's last stance sample (so the segment before lift-off
    is linear too: a TO reference holds its last knot there, a constant, which stays linear). w is ordered per leg
    (front, rear), per knot, (f_x, f_z). ``col0``/``col1`` (n_c, 2): the column of the f_x entry of the knots k0, k0 + 1
    around t; ``a0``/``a1``: their weights (1 - a, a; both 0 outside the leg's stance).
    """

    n_c: int
    step: int
    nw: int
    col0: np.ndarray
    col1: np.ndarray
    a0: np.ndarray
    a1: np.ndarray
    knot_cols: tuple[np.ndarray, np.ndarray]  # per leg: the f_x column of each knot
    knot_t: tuple[np.ndarray, np.ndarray]  # per leg: each knot's instant

    @classmethod
    @functools.lru_cache(maxsize=16)
    def of(cls, sched: Schedule, step: int = STEP) -> "KnotGrid":
        """The grid of a schedule (one per schedule and step: it does not depend on the trial)."""
        n_c = sched.n_c
        col0, col1 = np.zeros((n_c, 2), int), np.zeros((n_c, 2), int)
        a0, a1 = np.zeros((n_c, 2)), np.zeros((n_c, 2))
        off, kc, kt = 0, [], []
        t = np.arange(n_c)
        for leg, _, end in sched.stance_legs():
            knot_t = step * np.arange((end - 1) // step + 1)
            if knot_t[-1] < end - 1:  # a knot at the last stance sample: the lift-off ramp is free
                knot_t = np.r_[knot_t, end - 1]
            last = len(knot_t) - 1
            k0 = np.clip(np.searchsorted(knot_t, t, side="right") - 1, 0, max(last - 1, 0))
            k1 = np.minimum(k0 + 1, last)
            span = np.maximum(knot_t[k1] - knot_t[k0], 1)
            a = np.where(k1 > k0, np.clip((t - knot_t[k0]) / span, 0.0, 1.0), 0.0)
            on = t < end
            col0[:, leg], col1[:, leg] = off + 2 * k0, off + 2 * k1
            a0[:, leg], a1[:, leg] = np.where(on, 1.0 - a, 0.0), np.where(on, a, 0.0)
            kc.append(off + 2 * np.arange(last + 1))
            kt.append(knot_t)
            off += 2 * (last + 1)
        return cls(n_c, step, off, col0, col1, a0, a1, tuple(kc), tuple(kt))

    def input_change(self, w: np.ndarray) -> np.ndarray:
        """Delta u (n_c, 4) of knots ``w``."""
        du = np.empty((self.n_c, 4))
        for leg in range(2):
            for c in range(2):
                du[:, 2 * leg + c] = self.a0[:, leg] * w[self.col0[:, leg] + c] + self.a1[:, leg] * w[self.col1[:, leg] + c]
        return du

    def knot_values(self, u: np.ndarray) -> np.ndarray:
        """The knots (nw,) a 1 ms profile ``u`` (n_c, 4) takes at the knot instants."""
        w = np.empty(self.nw)
        for leg in range(2):
            for c in range(2):
                w[self.knot_cols[leg] + c] = u[self.knot_t[leg], 2 * leg + c]
        return w

    def linear_legs(self, u: np.ndarray, tol: float = LINEAR_TOL) -> tuple[bool, bool]:
        """Per 2D leg: whether ``u`` is its knots' interpolation over the leg's stance (within ``tol`` N)."""
        dev = np.abs(self.input_change(self.knot_values(u)) - u)
        on = (self.a0 + self.a1) > 0
        return tuple(bool(np.all(dev[on[:, leg], 2 * leg:2 * leg + 2] <= tol)) for leg in range(2))


@dataclass(frozen=True, eq=False)
class Intervals:
    """The shooting intervals [tau_j, tau_{j+1}) and each one's exact 1 ms maps.

    ``L`` (J, step + 1, 6, 14): Delta x_{tau_j + s} = L[j, s] @ (X_j, w_loc(j)); ``cols`` (J, 8): the z columns of
    w_loc(j) (per leg: knot k0 f_x, f_z, knot k1 f_x, f_z); ``D`` (J, step, 4, 8): Delta u_{tau_j + s} = D[j, s] w_loc;
    ``length`` (J,): samples per interval; ``valid`` (J, step + 1): s <= length.
    """

    tau: np.ndarray
    length: np.ndarray
    cols: np.ndarray
    D: np.ndarray
    L: np.ndarray
    valid: np.ndarray
    w_offset: int
    nw: int

    @property
    def n(self) -> int:
        return len(self.tau)


@functools.lru_cache(maxsize=16)
def _interval_layout(grid: KnotGrid, dt: float, w_offset: int):
    """What the intervals of ``grid`` share across trials: (tau, length, cols, D, inside, tc, L with its fixed
    entries: identities and s dt); read-only."""
    n_c, step = grid.n_c, grid.step
    J = -(-n_c // step)
    tau = step * np.arange(J)
    length = np.minimum(step, n_c - tau)
    t = tau[:, None] + np.arange(step)  # (J, step)
    inside = t < n_c
    tc = np.minimum(t, n_c - 1)
    # w_loc(j): the columns of the interval's first instant (constant over the interval)
    c0, c1 = grid.col0[tau], grid.col1[tau]  # (J, 2)
    cols = np.stack([c0[:, 0], c0[:, 0] + 1, c1[:, 0], c1[:, 0] + 1, c0[:, 1], c0[:, 1] + 1, c1[:, 1], c1[:, 1] + 1],
                    axis=1) + w_offset
    D = np.zeros((J, step, 4, 8))
    for leg in range(2):
        for c in range(2):
            D[:, :, 2 * leg + c, 4 * leg + c] = np.where(inside, grid.a0[tc, leg], 0.0)
            D[:, :, 2 * leg + c, 4 * leg + 2 + c] = np.where(inside, grid.a1[tc, leg], 0.0)
    L0 = np.zeros((J, step + 1, 6, 14))
    s = np.arange(step + 1)
    for i in range(3):
        L0[:, :, i, i] = 1.0
        L0[:, :, i, 3 + i] = s * dt
        L0[:, :, 3 + i, 3 + i] = 1.0
    out = (tau, length, cols, D, inside, tc, L0)
    for a in out:
        a.flags.writeable = False
    return out


def intervals(grid: KnotGrid, B: np.ndarray, dt: float, w_offset: int) -> Intervals:
    """The intervals of ``grid`` with the log's input matrices ``B`` (n_c, 6, 4); w's columns start at ``w_offset``."""
    tau, length, cols, D, inside, tc, L0 = _interval_layout(grid, dt, w_offset)
    J, step = D.shape[:2]
    M = np.where(inside[..., None, None], B[tc, 3:6, :], 0.0) @ D  # (J, step, 3, 8)
    cum = np.zeros((J, step + 1, 3, 8))
    np.cumsum(M, axis=1, out=cum[:, 1:])
    L = L0.copy()
    np.cumsum(cum[:, :-1], axis=1, out=L[:, 1:, 0:3, 6:])
    L[:, :, 0:3, 6:] *= dt
    L[:, :, 3:6, 6:] = cum
    s = np.arange(step + 1)
    return Intervals(tau, length, cols, D, L, s[None, :] <= length[:, None], w_offset, grid.nw)


@dataclass(frozen=True, eq=False)
class Candidates:
    """The 1 ms rows the knot problem holds, as arrays (one entry per row): a row is ``coef . y <= bound``.

    ``kind``: 0 torque/voltage (``motor``, ``side``), 1 friction at a 1 ms sample, 2 force bound at a 1 ms
    sample, 3 leg reach, 4 knee clearance. ``bound`` is the right-hand side on the change
    (:func:`jumpilc_core.ilc.knot_solve.solve_knot_qp` relaxes it where the policy of :mod:`.solve` does);
    :meth:`value` evaluates the rows' left-hand sides.
    """

    kind: np.ndarray
    t: np.ndarray
    leg: np.ndarray  # 2D leg
    motor: np.ndarray  # -1 where none
    side: np.ndarray
    a: np.ndarray  # (rows, 3): torque rows: (C_x, C_z, 0) on the pair's Delta u; friction: (sgn, -mu, 0); bound:
    #                (0, side, 0); workspace: c on Delta x_t[:3]
    bound: np.ndarray

    @functools.cached_property
    def _terms(self):
        """(rows on Delta u, their flat Delta u index of f_x, coefficients; rows on Delta x, flat Delta x index, c)."""
        ws = self.kind >= 3
        iu, ix = np.flatnonzero(~ws), np.flatnonzero(ws)
        fu = 4 * self.t[iu] + 2 * self.leg[iu]
        return iu, fu, self.a[iu, 0].copy(), self.a[iu, 1].copy(), ix, 6 * self.t[ix], self.a[ix].copy()

    def value(self, dx: np.ndarray, du: np.ndarray) -> np.ndarray:
        """Each row's left-hand side at the state change ``dx`` (n_c + 1, 6) and input change ``du`` (n_c, 4)."""
        iu, fu, ax, az, ix, fx, ac = self._terms
        out = np.empty(len(self.kind))
        d, x = du.ravel(), dx.ravel()
        out[iu] = ax * d[fu] + az * d[fu + 1]
        out[ix] = ac[:, 0] * x[fx] + ac[:, 1] * x[fx + 1] + ac[:, 2] * x[fx + 2]
        return out


@functools.lru_cache(maxsize=16)
def _row_table_families(families: tuple[str, ...]) -> frozenset[str]:
    """The distinct families of a :func:`_row_table` (one per row there; the table is shared by a schedule's problems)."""
    return frozenset(families)


@functools.lru_cache(maxsize=16)
def _row_table(sched: Schedule, reach: bool, knee: bool) -> tuple[tuple[str, ...], dict]:
    """Families and metadata (t, leg, motor, side) of every 1 ms row the knot problem holds (for the check's coverage)."""
    mask = sched.stance_mask()
    fam, meta = [], {"t": [], "leg": [], "motor": [], "side": []}

    def add(family, t, leg, motor, side):
        fam.extend([family] * len(t))
        for key, v in (("t", t), ("leg", leg), ("motor", motor), ("side", side)):
            meta[key].append(np.broadcast_to(np.asarray(v, int), t.shape))

    for leg4 in range(4):
        ts = np.flatnonzero(mask[:, 2 * (leg4 // 2)])
        for j in range(3):
            for side in (1, -1):
                add("torque/voltage", ts, leg4 // 2, 3 * leg4 + j, side)
    for pair in (0, 1):
        ts = np.flatnonzero(mask[:, 2 * pair])
        for side in (1, -1):
            add("friction", ts, pair, -1, side)
    for family, on in (("leg reach", reach), ("knee clearance", knee)):
        if on:
            for leg, _, end in sched.stance_legs():
                add(family, np.arange(1, end), leg, -1, 1)
    return tuple(fam), {k: np.concatenate(v) for k, v in meta.items()}


def _candidates(log: trial_log.TrialLog, uk: np.ndarray, sched: Schedule, cfg: ILCConfig, grid: KnotGrid,
                linear: tuple[bool, bool], params: robot.RobotParams | None) -> Candidates:
    """Every 1 ms row the knot rows do not already hold (module docstring), as :class:`Candidates`."""
    n_c, mask = sched.n_c, sched.stance_mask()
    C = constraints.torque_map(log, n_c, params)  # (n_c, 4 legs, 3 joints, 2)
    ff = constraints.motor_feedforward(C, uk).reshape(n_c, 4, 3)
    lo, hi = (b.reshape(n_c, 4, 3) for b in constraints.torque_bounds(log, n_c, params))
    cx, cz = C[..., 0], C[..., 1]  # (n_c, 4, 3)
    on = np.repeat(mask[:, 0::2], 2, axis=1)[:, :, None]  # (n_c, 4, 1): the leg's pair is in scheduled stance
    parts = []
    for side, bound in ((1.0, hi), (-1.0, -lo)):
        # the largest side * torque over the force set {f_min <= f_z <= f_max, |f_x| <= mu f_z}: at f_z = f_max or
        # f_min (whichever the sign of its slope asks for) with f_x = +-mu f_z
        a = cfg.mu * np.abs(cx) + side * cz
        keep = on & (np.where(a > 0, cfg.f_max * a, cfg.f_min * a) > bound)  # rows the force set does not imply
        t, leg4, j = np.nonzero(keep)
        coef = np.zeros((len(t), 3))
        coef[:, 0], coef[:, 1] = side * cx[t, leg4, j], side * cz[t, leg4, j]
        parts.append((0, t, leg4 // 2, 3 * leg4 + j, side, coef, bound[t, leg4, j] - side * ff[t, leg4, j]))
    for pair in (0, 1):
        if linear[pair]:
            continue
        ts = np.flatnonzero(mask[:, 2 * pair])
        ts = ts[~np.isin(ts, grid.knot_t[pair])]  # at the knots: the knots' own rows
        ux, uz = uk[ts, 2 * pair], uk[ts, 2 * pair + 1]
        z0, one = np.zeros(len(ts)), np.ones(len(ts))
        for sgn in (1.0, -1.0):
            parts.append((1, ts, pair, -1, sgn, np.stack([sgn * one, -cfg.mu * one, z0], 1), -(sgn * ux - cfg.mu * uz)))
        parts.append((2, ts, pair, -1, 1.0, np.stack([z0, one, z0], 1), cfg.f_max - uz))
        parts.append((2, ts, pair, -1, -1.0, np.stack([z0, -one, z0], 1), uz - cfg.f_min))
    for kind, margin, build in ((3, cfg.reach_margin, constraints.reach_constraints),
                                (4, cfg.knee_margin, constraints.knee_constraints)):
        if margin is not None:
            sr = build(log, sched, margin, params)
            parts.append((kind, sr.t, sr.leg, -1, 1.0, sr.c, sr.r))
    lens = [len(p[1]) for p in parts]
    full = [np.concatenate([np.full(n, p[i]) if np.ndim(p[i]) == 0 else p[i] for p, n in zip(parts, lens)])
            for i in (0, 1, 2, 3, 4)]
    return Candidates(full[0].astype(int), full[1].astype(int), full[2].astype(int), full[3].astype(int),
                      full[4].astype(float), np.concatenate([p[5] for p in parts]), np.concatenate([p[6] for p in parts]))


@dataclass(frozen=True, eq=False)
class KnotProblem(RowFamilies):
    """The knot QP (module docstring): min 1/2 z^T P z + q^T z s.t. Aeq z = beq, knot rows and bounds, 1 ms candidates.

    For the independent check it offers what :func:`jumpilc_core.ilc.check.check_solution` reads of any problem:
    the families and metadata of every 1 ms row it holds (:attr:`families`, :attr:`meta`), :meth:`input_change`,
    :meth:`predicted_states` and :attr:`chain_blocks`.
    """

    grid: KnotGrid
    iv: Intervals
    n_x: int
    Hb: np.ndarray  # (J, 14, 14): each interval's cost Hessian block on y_j = (X_j, w_loc(j)) (the 1/2 z^T P z form)
    qb: np.ndarray  # (J, 14): its linear term
    idx: np.ndarray  # (J, 14): the z columns of y_j
    Hf: np.ndarray  # (6, 6): the flight instants' block on X_J
    qf: np.ndarray  # (6,)
    Lend: np.ndarray  # (J, 6, 14): X_{j+1} = Lend[j] y_j
    G0: object  # the knots' friction rows on w (always held)
    h0: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    cand: Candidates
    families: tuple[str, ...]
    meta: dict
    errors: np.ndarray
    stage: int
    t_a: int
    dt: float

    # ------------------------------------------------------------------ the sparse QP (PIQP's form)
    @functools.cached_property
    def P(self):
        """The cost Hessian on z (sparse; every diagonal entry present)."""
        import scipy.sparse as sp

        J, nz, idx = self.iv.n, self.n_variables, self.idx
        blk = 6 * J + np.arange(6)
        rows = np.concatenate([np.repeat(idx, 14, axis=1).ravel(), np.repeat(blk, 6), np.arange(nz)])
        cols = np.concatenate([np.tile(idx, (1, 14)).ravel(), np.tile(blk, 6), np.arange(nz)])
        vals = np.concatenate([self.Hb.ravel(), self.Hf.ravel(), np.zeros(nz)])
        return sp.csc_matrix((vals, (rows, cols)), shape=(nz, nz))

    @functools.cached_property
    def q(self) -> np.ndarray:
        """The cost's linear term on z."""
        q = np.zeros(self.n_variables)
        np.add.at(q, self.idx.ravel(), self.qb.ravel())
        q[6 * self.iv.n + np.arange(6)] += self.qf
        return q

    @functools.cached_property
    def Aeq(self):
        """The dynamics rows: X_0 = 0, X_{j+1} - Lend[j] y_j = 0."""
        import scipy.sparse as sp

        J, idx = self.iv.n, self.idx
        r0 = 6 + 6 * np.arange(J)
        rows = [np.arange(6), (r0[:, None] + np.arange(6)).ravel(), np.repeat((r0[:, None] + np.arange(6)).ravel(), 14)]
        cols = [np.arange(6), (6 * (np.arange(J) + 1))[:, None].repeat(6, 1).ravel() + np.tile(np.arange(6), J),
                np.repeat(idx[:, None, :], 6, axis=1).ravel()]
        vals = [np.ones(6), np.ones(6 * J), -self.Lend.ravel()]
        return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(6 * (J + 1), self.n_variables))

    @property
    def beq(self) -> np.ndarray:
        return np.zeros(6 * (self.iv.n + 1))

    # ------------------------------------------------------------------ the QP on w alone (states eliminated)
    @functools.cached_property
    def condensed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T, Pw, qw): the nodes' states X_j = T[j] w (j = 0..J; (J + 1, 6, nw)) and the cost on the knots,
        1/2 w^T Pw w + qw^T w (the same cost as 1/2 z^T P z + q^T z on the z of those states).

        T by the nodes' recursion (:func:`jumpilc_core.ilc.kernels.node_maps`), then Pw = sum_j Y_j^T Hb_j Y_j with
        Y_j = (T[j]; the selection of w_loc(j)), and the flight block on X_J.
        """
        J, nw, nx, dt = self.iv.n, self.grid.nw, self.n_x, self.dt
        cols = self.iv.cols - nx  # (J, 8): the knots of each interval
        T = np.empty((J + 1, 6, nw))
        kernels.node_maps(self.Lend, cols, self.iv.length, dt, nw, T)
        T0 = T[:J]
        Hb = self.Hb
        BSA, BSB = np.empty((J, cols.shape[1], 6)), np.empty((J, cols.shape[1], cols.shape[1]))
        kernels.state_cost_to_go(np.ascontiguousarray(Hb[:, :6, :6]), self.Hf, self.Lend, self.iv.length, dt, BSA, BSB)
        Pw, K = np.zeros((nw, nw)), np.zeros((nw, nw))
        qw = T0.reshape(J * 6, nw).T @ self.qb[:, :6].ravel() + T[J].T @ self.qf
        kernels.scatter_knot_blocks(cols, (Hb[:, 6:, :6] + BSA) @ T0, np.ascontiguousarray(Hb[:, 6:, 6:] + BSB),
                                    np.ascontiguousarray(self.qb[:, 6:]), K, Pw, qw)
        Pw += K + K.T
        return T, 0.5 * (Pw + Pw.T), qw

    def z_of(self, w: np.ndarray) -> np.ndarray:
        """The z of knots ``w`` with the nodes' states they imply."""
        T = self.condensed[0]
        return np.r_[T.reshape(-1, self.grid.nw) @ w, w]

    # ------------------------------------------------------------------ the check's interface
    @property
    def chain(self) -> np.ndarray:
        """Instants whose predicted state change the check compares with its own simulation (as the 1 ms chain's)."""
        return np.arange(self.t_a, self.grid.n_c + 1)

    @property
    def chain_blocks(self) -> int:
        """Instants of :attr:`chain` the intervals' maps predict (every one, for a sound problem)."""
        iv = self.iv
        t = (iv.tau[:, None] + np.arange(iv.L.shape[1]))[iv.valid]
        return int(np.count_nonzero(np.isin(self.chain, t)))

    @property
    def n_c(self) -> int:
        """Instants of the contact phase."""
        return self.grid.n_c

    @property
    def n_input_variables(self) -> int:
        """Force-change variables (the knots' f_x, f_z)."""
        return self.grid.nw

    def active_rows(self, z: np.ndarray, bound: np.ndarray, tol: float = 1e-6,
                    values: np.ndarray | None = None) -> tuple[dict, dict]:
        """As :meth:`jumpilc_core.ilc.QPProblem.active_rows`: ({family: rows at their bound}, {motor: torque/voltage
        rows at theirs}), the knots' friction rows and the 1 ms candidates at ``bound`` (the right-hand sides used;
        ``values``: the candidates' left-hand sides at z, if known)."""
        w = self.knots(z)
        k_at = (self.h0 - self.G0w @ w) <= tol * (1.0 + np.abs(self.h0))
        c = self.cand
        values = c.value(self.state_path(z), self.input_change(z)) if values is None else values
        at = (bound - values) <= tol * (1.0 + np.abs(bound))
        fams = {"friction": int(np.count_nonzero(k_at)) + int(np.count_nonzero(at & (c.kind == 1)))}
        held = set(_row_table_families(self.families))
        for kind, family in ((0, "torque/voltage"), (3, "leg reach"), (4, "knee clearance")):
            if family in held:
                fams[family] = int(np.count_nonzero(at & (c.kind == kind)))
        lb, ub = self.lb[self.n_x:], self.ub[self.n_x:]
        near = (np.abs(w - lb) <= tol * (1 + np.abs(lb))) | (np.abs(w - ub) <= tol * (1 + np.abs(ub)))
        fams["force bounds"] = int(np.count_nonzero(near & (np.isfinite(lb) | np.isfinite(ub)))) + \
            int(np.count_nonzero(at & (c.kind == 2)))
        motors = c.motor[at & (c.kind == 0)]
        return fams, {int(m): int(n) for m, n in zip(*np.unique(motors, return_counts=True))}

    @property
    def n_variables(self) -> int:
        return self.n_x + self.grid.nw

    @functools.cached_property
    def G0w(self) -> np.ndarray:
        """The knots' friction rows on w, dense."""
        return self.G0[:, self.n_x:].toarray()

    def knots(self, z: np.ndarray) -> np.ndarray:
        return z[self.n_x:]

    def input_change(self, z: np.ndarray) -> np.ndarray:
        """Delta u (n_c, 4) of solution ``z``."""
        return self.grid.input_change(self.knots(z))

    def state_path(self, z: np.ndarray) -> np.ndarray:
        """Delta x_t (t = 0..N_c; (N_c + 1, 6)) of solution ``z`` through the intervals' exact maps."""
        iv, n_c = self.iv, self.grid.n_c
        y = np.concatenate([z[6 * np.arange(iv.n)[:, None] + np.arange(6)], z[iv.cols]], axis=1)  # (J, 14)
        path = (iv.L.reshape(iv.n, -1, 14) @ y[..., None]).reshape(iv.L.shape[:3])  # (J, step + 1, 6)
        out = np.empty((n_c + 1, 6))
        t = iv.tau[:, None] + np.arange(iv.L.shape[1])
        sel = iv.valid & (t <= n_c)
        out[t[sel]] = path[sel]
        return out

    def predicted_states(self, z: np.ndarray) -> np.ndarray:
        """Delta x at :attr:`chain`'s instants."""
        return self.state_path(z)[self.chain]


def build_knot_problem(log: trial_log.TrialLog, u_k: np.ndarray, body_ref: np.ndarray, sched: Schedule, stage: int,
                       cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None,
                       error_scale: float = 1.0, final_error: np.ndarray | None = None,
                       step: int = STEP) -> KnotProblem:
    """The knot QP of the update after trial k (same inputs as :func:`jumpilc_core.ilc.build_problem`)."""
    import scipy.sparse as sp

    n, n_c, dt = sched.n, sched.n_c, sched.dt
    e = learning_errors(log, body_ref, n, cfg.ballistic_after_touchdown)
    ec = e.copy()
    if final_error is not None:
        ec[n, :3] = final_error
    ec = error_scale * ec
    uk = np.asarray(u_k, float).reshape(n_c, 4)
    grid = KnotGrid.of(sched, step)
    B = srb.input_matrices(log, n_c, model, dt, params)
    J = -(-n_c // step)
    n_x = 6 * (J + 1)
    iv = intervals(grid, B, dt, n_x)
    # ---- weights per instant 0..n: Q^e on the stage's window, the stance trust on the chain's positions
    win = sched.window(stage)
    qe = np.asarray(cfg.qe, float)
    W = np.zeros((n + 1, 6))
    W[win] += qe
    We = W.copy()  # the weights of the error terms (the trust region pulls towards no change, not towards e)
    reach_on = (cfg.reach_margin, cfg.knee_margin) != (None, None)
    t_a = 1 if reach_on else int(min(win.min(), n_c))
    if cfg.stance_trust > 0:
        W[t_a:n_c + 1, :3] += cfg.stance_trust
    # ---- interval blocks: instants tau_j + s, s = 1..length (the state at the interval's end is the next node's)
    s_idx = np.arange(1, step + 1)
    tt = iv.tau[:, None] + s_idx  # (J, step)
    ok = s_idx[None, :] <= iv.length[:, None]
    ttc = np.minimum(tt, n_c)
    Wt = np.where(ok[..., None], W[ttc], 0.0)  # (J, step, 6)
    Et = np.where(ok[..., None], We[ttc] * ec[ttc, :6], 0.0)
    Ls = iv.L[:, 1:].reshape(J, 6 * step, 14)  # (J, step * 6, 14): the interval's instants' maps, stacked
    LsT = Ls.transpose(0, 2, 1)
    H = LsT @ (Wt.reshape(J, -1, 1) * Ls)  # (J, 14, 14)
    g = (LsT @ Et.reshape(J, -1, 1))[..., 0]
    Dr = iv.D.reshape(J, 4 * step, 8)
    H[:, 6:, 6:] += cfg.qu_at(dt) * (Dr.transpose(0, 2, 1) @ Dr)
    idx = np.concatenate([6 * np.arange(J)[:, None] + np.arange(6), iv.cols], axis=1)  # (J, 14) columns of y_j
    # ---- flight instants: Delta x_t = A^(t - N_c) X_J (positions + (t - N_c) dt velocities), closed form
    fl = win[win > n_c]
    Hf, gf = np.zeros((6, 6)), np.zeros(6)
    if len(fl):
        k = (fl - n_c) * dt
        for i in range(3):
            wp, wv, ep, ev = qe[i], qe[3 + i], ec[fl, i], ec[fl, 3 + i]
            Hf[i, i] = wp * len(fl)
            Hf[i, 3 + i] = Hf[3 + i, i] = wp * k.sum()
            Hf[3 + i, 3 + i] = wp * (k ** 2).sum() + wv * len(fl)
            gf[i] = wp * ep.sum()
            gf[3 + i] = wp * (k * ep).sum() + wv * ev.sum()
    Lend = iv.L[np.arange(J), iv.length]  # (J, 6, 14): X_{j+1} = Lend[j] y_j
    # ---- knots' rows: friction cone and force bounds at each knot of each leg (on w)
    linear = grid.linear_legs(uk)
    wk = grid.knot_values(uk)
    fr, fc, fv, fh = [], [], [], []
    lb, ub = np.full(n_x + grid.nw, -np.inf), np.full(n_x + grid.nw, np.inf)
    r = 0
    for leg in range(2):
        cx = grid.knot_cols[leg] + n_x
        ux, uz = wk[grid.knot_cols[leg]], wk[grid.knot_cols[leg] + 1]
        lb[cx + 1], ub[cx + 1] = cfg.f_min - uz, cfg.f_max - uz
        for sgn in (1.0, -1.0):
            kk = len(cx)
            fr += [r + np.arange(kk)] * 2
            fc += [cx, cx + 1]
            fv += [np.full(kk, sgn), np.full(kk, -cfg.mu)]
            fh.append(-(sgn * ux - cfg.mu * uz))
            r += kk
    G0 = sp.csr_matrix((np.concatenate(fv), (np.concatenate(fr), np.concatenate(fc))), shape=(r, n_x + grid.nw))
    cand = _candidates(log, uk, sched, cfg, grid, linear, params)
    families, meta = _row_table(sched, cfg.reach_margin is not None, cfg.knee_margin is not None)
    if np.any(lb > ub + 1e-12):
        raise ILCError("normal-force bounds are empty (f_min > f_max)")
    return KnotProblem(grid, iv, n_x, 2 * H, -2 * g, idx, 2 * Hf, -2 * gf, Lend, G0, np.concatenate(fh), lb, ub,
                       cand, families, meta, e, stage, t_a, dt)


def row_entries(pb: KnotProblem, sel: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(row, z column, value) of the candidate rows ``sel`` on z: torque, friction and bound rows through the two
    knots of their instant (4 entries), workspace rows through the interval's map of Delta x_t[:3] (14)."""
    c, g, iv = pb.cand, pb.grid, pb.iv
    rr, cc, vv = [], [], []
    k = np.arange(len(sel))
    kind, t, leg, a = c.kind[sel], c.t[sel], c.leg[sel], c.a[sel]
    inp = kind < 3
    if inp.any():
        ki, ti, li, ai = k[inp], t[inp], leg[inp], a[inp]
        for col, wgt in ((g.col0, g.a0), (g.col1, g.a1)):
            base = col[ti, li] + pb.n_x
            for comp in range(2):
                rr.append(ki)
                cc.append(base + comp)
                vv.append(ai[:, comp] * wgt[ti, li])
    ws = ~inp
    if ws.any():
        kw, tw, aw = k[ws], t[ws], a[ws]
        j = np.minimum((tw - 1) // g.step, iv.n - 1)  # the interval whose instant tau_j + s (s >= 1) is t
        s = tw - iv.tau[j]
        rowmap = (aw[:, None, :] @ iv.L[j, s, :3, :])[:, 0]  # (rows, 14)
        idx = np.concatenate([6 * j[:, None] + np.arange(6), iv.cols[j]], axis=1)
        rr.append(np.repeat(kw, 14))
        cc.append(idx.ravel())
        vv.append(rowmap.ravel())
    cat = (np.concatenate(x) if x else np.zeros(0) for x in (rr, cc, vv))
    return tuple(cat)
