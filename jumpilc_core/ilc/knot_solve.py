"""Solving the knot QP (:mod:`.knots`): Goldfarb-Idnani's dual active set on the knots, by constraint generation over
the 1 ms candidate rows (as :mod:`.solve` is to :mod:`.problem`).

:func:`solve_knot_qp` is the entry point. The nodes' states are eliminated (w alone, :attr:`KnotProblem.condensed`),
the Hessian factored once, and the rows near their bound held first; each round then adds the rows the solution
breaks, and the active set continues from where it stood, until no row of the whole problem is broken. Two kernels
(:mod:`.kernels`) run the active set:

1. :func:`~jumpilc_core.ilc.kernels.dual_active_set`, on the dual Gram matrix of the rows held: O(q^2 + m q) a step,
   the fast one;
2. where that does not settle (it judges dependent rows from a Cholesky Schur complement, which loses accuracy as the
   rows held approach the number of knots, as on QPs at a vertex), :func:`~jumpilc_core.ilc.kernels.qr_active_set`
   on a QR factor, O(n^2) a step, from scratch; it alone decides that a QP is infeasible and then solves it with the
   relaxations of :mod:`.solve` (band and workspace rows trial k itself breaks held at 0).

Where both fail, :func:`jumpilc_core.ilc.ilc_update` uses the 1 ms QP.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from . import kernels
from .config import ILCConfig, ILCError
from .knots import KnotProblem, row_entries

SEED_SLACK = {0: 1.0, 1: 1.0, 2: 1.0, 3: 0.005, 4: 0.005}
"""Candidate kind -> slack at Delta u = 0 (N*m, N, N, m, m) below which the row is held from the first round: the
rows near their bound at trial k's profile, which the step most often reaches (fewer rounds; the result does
not depend on it). The knots' own rows use kind 1's (N)."""


def _seed_slack(kind: np.ndarray) -> np.ndarray:
    """:data:`SEED_SLACK` of each candidate kind in ``kind``."""
    return np.array([SEED_SLACK[k] for k in range(5)])[kind]


def _relaxable(c, cfg: ILCConfig) -> tuple[np.ndarray, np.ndarray]:
    """The candidates :mod:`.solve`'s policy may relax to 0 (those trial k itself breaks, bound < 0): band rows
    (``relax_band``) and workspace rows (``relax_workspace``)."""
    return (c.kind == 0) & (c.bound < 0) & cfg.relax_band, (c.kind >= 3) & (c.bound < 0) & cfg.relax_workspace


@dataclass(frozen=True, eq=False)
class KnotOutcome:
    """A knot QP solution: z, the solver, the rows relaxed (band, workspace), rounds, working rows, time."""

    z: np.ndarray
    solver: str
    n_relaxed: int
    n_relaxed_workspace: int
    rounds: int
    working_rows: int
    iterations: tuple[int, ...]
    solve_s: float
    bound: np.ndarray  # the candidates' right-hand sides used (relaxed where relaxed)
    values: np.ndarray | None = None  # the candidates' left-hand sides at z

    @property
    def status(self) -> str:
        parts = [f"band relaxed: {self.n_relaxed} rows"] if self.n_relaxed else []
        if self.n_relaxed_workspace:
            parts.append(f"workspace relaxed: {self.n_relaxed_workspace} rows")
        return "; ".join(parts) or "solved"


# ============================================================================================
# The dual active set on the knots (states eliminated)
# ============================================================================================
DUAL_TOL = 1e-9
"""Relative tolerance of the dual active set: a row is violated when its slack is below -DUAL_TOL (1 + |bound|)."""

FAST_STEPS = 150
"""Active-set steps of :func:`~jumpilc_core.ilc.kernels.dual_active_set` before the QR kernel takes the QP over: about
four times the most the tuning set's updates need (39 steps over its 117 knot updates, plant copies 0-2, all settled
by this kernel). A QP that needs more is at or near a vertex, with more rows held than the Schur complement resolves,
where the QR kernel settles it; the steps spent here before that hand-over are lost time."""

QR_STEPS = 4000
"""Active-set steps of :func:`~jumpilc_core.ilc.kernels.qr_active_set` before the update uses the 1 ms QP."""

DUAL_MAX_ROUNDS = 30
"""Constraint-generation rounds of a solve."""

BLOW_UP = 1e3
"""A solution of the QR active set whose objective lies more than BLOW_UP (1 + |f(w0)|) above the unconstrained
minimum f(w0) counts as inconsistent rows (an infeasible QP). Every Goldfarb-Idnani iterate is the optimum of the
rows it holds, so its objective rises monotonically to the QP's optimum, and on an infeasible QP without bound.
Measured on 114 recorded map QPs: solved ones end at most 1.0 (1 + |f(w0)|) above f(w0) (the objective at Delta u = 0
is 0, below f(w0)'s magnitude), the numerically inconsistent ones 5e3 to 1e13 above, with knot changes of 1e6 N."""

WINDOW = 10
"""1 ms samples per window of :func:`_thin`: the knot spacing (the rows of one family in one knot interval move
together, the change being linear there)."""


class _Infeasible(ILCError):
    """An active set found the rows inconsistent: no solution at these right-hand sides. Only the QR kernel's verdict
    leads to the relaxed solve (:func:`solve_knot_qp`); the fast kernel's hands the QP to the QR kernel, as any of its
    failures does."""


def _thin(index: np.ndarray, score: np.ndarray, c, n_fixed: int) -> np.ndarray:
    """Of the rows ``index`` (the dual's index space: ``n_fixed`` knot rows, then the candidates ``c``), all the knot
    rows and, per candidate family, leg, motor and side, the row of largest ``score`` in each :data:`WINDOW` of 1 ms
    samples: the rows a round adds (or the seed holds). Adjacent 1 ms rows of one family are nearly parallel; the
    worst of a window most often pulls its neighbours in (those still broken join in a later round), and a smaller
    pool is a cheaper step. The optimum does not depend on it: the solve stops only when no row of the whole problem
    is broken."""
    fixed = index < n_fixed
    j = index[~fixed] - n_fixed
    if not len(j):
        return index
    key = np.stack([c.kind[j], c.leg[j], c.motor[j], c.side[j], c.t[j] // WINDOW])
    order = np.lexsort((-score[~fixed],) + tuple(key[::-1]))
    k = key[:, order]
    first = np.r_[True, np.any(k[:, 1:] != k[:, :-1], axis=0)]
    return np.r_[index[fixed], np.sort(index[~fixed][order[first]])]


def _w_rows(pb: KnotProblem, sel: np.ndarray) -> np.ndarray:
    """Dense rows on w of candidates ``sel``: their entries on z (:func:`jumpilc_core.ilc.knots.row_entries`) with the
    nodes' states eliminated (X_j = T[j] w; a workspace row's node part times T[j])."""
    nx, nw = pb.n_x, pb.grid.nw
    T = pb.condensed[0]
    rr, cc, vv = row_entries(pb, sel)
    rr, cc = rr.astype(int), cc.astype(int)
    out = np.zeros((len(sel), nw))
    on_w = cc >= nx
    np.add.at(out, (rr[on_w], cc[on_w] - nx), vv[on_w])
    for r in np.unique(rr[~on_w]):  # a workspace row: its 6 entries on one node's X_j
        k = np.flatnonzero((rr == r) & ~on_w)
        out[r] += vv[k] @ T[cc[k[0]] // 6]
    return out


def _status_error(name: str, kernel: str, status: int, budget: int) -> ILCError:
    if status == kernels.INFEASIBLE:
        return _Infeasible(f"{name}: the {kernel} active set found the rows inconsistent (an infeasible QP)")
    return ILCError(f"{name}: the {kernel} active set did not settle in {budget} steps")


class _Held:
    """The rows the active set may hold (the pool: its index into the right-hand sides and tolerances) and the
    kernel's state, continued as rows join (each kernel keeps the pool's rows in its own form). :meth:`add` returns
    the new knots."""

    kernel = ""

    def __init__(self, L: np.ndarray, w0: np.ndarray, h: np.ndarray, tol: np.ndarray):
        self.L, self.w0, self.h, self.tol = L, w0, h, tol  # P = L L^T, w0 = -P^-1 q
        self.index = np.zeros(0, int)
        self.steps, self.q = 0, 0
        self.w = w0

    def add(self, index: np.ndarray, rows: np.ndarray, name: str) -> np.ndarray:
        self.index = np.r_[self.index, index]
        return self._solve(rows, name)


class _RangeSpace(_Held):
    """:func:`~jumpilc_core.ilc.kernels.dual_active_set`'s state: V = L^-1 G^T and its Gram matrix S (grown a block at
    a time), the rows held, their multipliers and S's factor on them."""

    kernel = "dual"

    def __init__(self, L, w0, h, tol):
        super().__init__(L, w0, h, tol)
        self.G = np.zeros((0, len(w0)))  # the pool's rows, dense (their slacks at w0)
        self.V, self.S = np.zeros((len(w0), 0)), np.zeros((0, 0))
        self.act, self.u, self.Lc = np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 0))

    def _solve(self, rows, name):
        import scipy.linalg as sla

        m0, m = self.S.shape[0], len(self.index)
        self.G = np.vstack([self.G, rows])
        Vn = sla.solve_triangular(self.L, rows.T, lower=True, check_finite=False)
        S = np.empty((m, m))
        S[:m0, :m0] = self.S
        S[:m0, m0:] = self.V.T @ Vn
        S[m0:, :m0] = S[:m0, m0:].T
        S[m0:, m0:] = Vn.T @ Vn
        self.S, self.V = S, np.hstack([self.V, Vn])
        act, u, Lc = np.zeros(m, np.int64), np.zeros(m), np.zeros((m, m))
        act[:m0], u[:m0], Lc[:m0, :m0] = self.act, self.u, self.Lc
        c = self.h[self.index] - self.G @ self.w0
        self.q, k, status = kernels.dual_active_set(S, c, self.tol[self.index], act, u, Lc, self.q,
                                                    FAST_STEPS - self.steps)
        self.steps += k
        self.act, self.u, self.Lc = act, u, Lc
        if status != kernels.OK:
            raise _status_error(name, self.kernel, status, FAST_STEPS)
        lam = np.zeros(m)
        lam[act[:self.q]] = u[:self.q]
        self.w = self.w0 - sla.solve_triangular(self.L, self.V @ lam, lower=True, trans="T", check_finite=False)
        return self.w


class _QR(_Held):
    """:func:`~jumpilc_core.ilc.kernels.qr_active_set`'s state: the pool's rows in CSR, the knots, J^T and R, the rows
    held and their multipliers."""

    kernel = "QR"

    def __init__(self, L, w0, h, tol):
        import scipy.linalg as sla

        super().__init__(L, w0, h, tol)
        n = len(w0)
        self.w = w0.copy()
        self.JT = np.ascontiguousarray(sla.solve_triangular(L, np.eye(n), lower=True, check_finite=False))
        self.R, self.act, self.u = np.zeros((n, n)), np.zeros(n + 1, np.int64), np.zeros(n + 1)
        self.ptr, self.col, self.val = np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0)

    def _solve(self, rows, name):
        nz = np.nonzero(rows)
        self.ptr = np.r_[self.ptr, self.ptr[-1] + np.cumsum(np.bincount(nz[0], minlength=len(rows)))]
        self.col = np.r_[self.col, nz[1]].astype(np.int64)
        self.val = np.r_[self.val, rows[nz]]
        self.q, k, status = kernels.qr_active_set(self.ptr, self.col, self.val, self.h[self.index],
                                                  self.tol[self.index], self.w, self.JT, self.R, self.act, self.u,
                                                  self.q, QR_STEPS - self.steps)
        self.steps += k
        if status != kernels.OK:
            raise _status_error(name, self.kernel, status, QR_STEPS)
        # f(w) - f(w0) = 1/2 |L^T (w - w0)|^2; f(w0) = -1/2 |L^T w0|^2
        rise, f0 = 0.5 * np.sum((self.L.T @ (self.w - self.w0)) ** 2), 0.5 * np.sum((self.L.T @ self.w0) ** 2)
        if rise > BLOW_UP * (1.0 + f0):
            raise _Infeasible(f"{name}: the QR active set's objective rose {rise:.3g} above its unconstrained minimum "
                              f"(more than {BLOW_UP:g} (1 + {f0:.3g})): inconsistent rows (an infeasible QP)")
        return self.w


def compile_kernels() -> None:
    """Both active-set kernels run once, through the classes that call them (so at a real solve's argument types), on
    a two-knot QP: most learning runs never reach the QR kernel, and its first call would otherwise be its
    compilation (seconds) in the middle of an update. :func:`jumpilc_core.sim.learning.warm_up` calls it."""
    rows = np.array([[1.0, 1.0], [-1.0, 0.0]])
    h, tol = np.array([-1.0, 0.0]), np.full(2, DUAL_TOL)
    for held_type in (_RangeSpace, _QR):
        held_type(np.eye(2), np.zeros(2), h, tol).add(np.arange(2), rows, "compile_kernels")


def _dual(pb: KnotProblem, L: np.ndarray, bound: np.ndarray, held_type, name: str, t0: float) -> KnotOutcome:
    """Constraint generation with the candidates' right-hand sides ``bound`` and the active set ``held_type``.

    Rows: the knots' friction rows and force bounds, and the 1 ms candidates, all on w. The rows near their bound
    (:data:`SEED_SLACK`) are held first; each round then adds the rows the current solution breaks (:func:`_thin`)
    and continues the active set, until no row is broken: the KKT conditions of the whole knot QP then hold.
    """
    import scipy.linalg as sla

    _, _, qw = pb.condensed
    nx, nw = pb.n_x, pb.grid.nw
    G0, c = pb.G0w, pb.cand
    bcol = np.flatnonzero(np.isfinite(pb.lb[nx:]) | np.isfinite(pb.ub[nx:]))
    n0, nb = G0.shape[0], len(bcol)
    # all rows, one index space: [knot friction | upper bounds | lower bounds | candidates]
    h_all = np.r_[pb.h0, pb.ub[nx:][bcol], -pb.lb[nx:][bcol], bound]
    tol_all = DUAL_TOL * (1.0 + np.abs(h_all))

    def lhs(w):
        z = pb.z_of(w)
        return np.r_[G0 @ w, w[bcol], -w[bcol], c.value(pb.state_path(z), pb.grid.input_change(w))], z

    def rows(sel):
        out = np.zeros((len(sel), nw))
        k = sel < n0
        out[k] = G0[sel[k]]
        k = (sel >= n0) & (sel < n0 + nb)
        out[np.flatnonzero(k), bcol[sel[k] - n0]] = 1.0
        k = (sel >= n0 + nb) & (sel < n0 + 2 * nb)
        out[np.flatnonzero(k), bcol[sel[k] - n0 - nb]] = -1.0
        k = sel >= n0 + 2 * nb
        if k.any():
            out[k] = _w_rows(pb, sel[k] - n0 - 2 * nb)
        return out

    held = held_type(L, sla.cho_solve((L, True), -qw, check_finite=False), h_all, tol_all)
    first = np.flatnonzero(h_all < np.r_[np.full(n0 + 2 * nb, SEED_SLACK[1]), _seed_slack(c.kind)])
    first = _thin(first, -h_all[first], c, n0 + 2 * nb)
    w = held.add(first, rows(first), name) if len(first) else held.w
    rounds = 1  # the seeded solve counts as round 1
    while True:
        rounds += 1
        val, z = lhs(w)
        broken = np.flatnonzero(val - h_all > tol_all)
        is_held = np.isin(broken, held.index)
        if is_held.any():  # a pooled row the solution does not meet: not to be trusted
            worst = float(np.max(val[broken] - h_all[broken]))
            raise ILCError(f"{name}: the {held.kernel} active set leaves a row it holds broken by {worst:.3g}")
        if not len(broken):
            return KnotOutcome(z, f"{held.kernel} active set (knots)", 0, 0, rounds, held.q, (held.steps,),
                               time.perf_counter() - t0, bound, val[n0 + 2 * nb:])
        if rounds > DUAL_MAX_ROUNDS:
            raise ILCError(f"{name}: the constraint generation did not settle in {DUAL_MAX_ROUNDS} rounds")
        broken = _thin(broken, val[broken] - h_all[broken], c, n0 + 2 * nb)
        w = held.add(broken, rows(broken), name)


def solve_knot_qp(pb: KnotProblem, cfg: ILCConfig, name: str = "this trial") -> KnotOutcome:
    """The knot QP (module docstring): the fast active set; where it does not settle, the QR one, which alone decides
    infeasibility and then solves with the relaxations of :mod:`.solve` (every band row and workspace row trial k
    itself breaks held at 0; :class:`KnotOutcome` says how many). :class:`ILCError` when neither finds a solution.
    """
    import scipy.linalg as sla

    t0 = time.perf_counter()
    _, Pw, _ = pb.condensed
    try:
        L = sla.cholesky(Pw, lower=True, check_finite=False)
    except np.linalg.LinAlgError as exc:
        raise ILCError(f"{name}: the knot QP's Hessian is not positive definite") from exc
    c = pb.cand
    try:
        return _dual(pb, L, c.bound, _RangeSpace, name, t0)
    except ILCError as exc:
        fast = str(exc).removeprefix(f"{name}: ")
    try:
        out = _dual(pb, L, c.bound, _QR, name, t0)
        return dataclasses.replace(out, solver=f"{out.solver} ({fast})")
    except _Infeasible as exc:
        relax_b, relax_w = _relaxable(c, cfg)
        if not (relax_b.any() or relax_w.any()):
            raise
        try:
            out = _dual(pb, L, np.where(relax_b | relax_w, 0.0, c.bound), _QR, name, t0)
        except ILCError as again:
            raise ILCError(f"{exc}; relaxed: {again}") from again
        return dataclasses.replace(out, solver=f"{out.solver} ({fast})", n_relaxed=int(relax_b.sum()),
                                   n_relaxed_workspace=int(relax_w.sum()))
