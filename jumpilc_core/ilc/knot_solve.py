"""Solving the knot QP (:mod:`.knots`): a dual active set on the knots, the sparse knot QP by PIQP where that cannot
settle, each by constraint generation over the 1 ms candidate rows (as :mod:`.solve` is to :mod:`.problem`).

:func:`solve_knot_qp` is the entry point: :func:`solve_dual` (states eliminated, Cholesky once, a compiled
Lawson-Hanson active set on the multipliers of the few rows that bind, :func:`jumpilc_core.ilc.kernels.nonneg_qp`),
and where it raises, :func:`solve_knots` (PIQP on the knot QP with the nodes' states as variables, with the band and
workspace relaxations of :mod:`.solve`). Where that fails too, :func:`jumpilc_core.ilc.ilc_update` uses the 1 ms QP.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from . import kernels
from .config import STAGES, ILCConfig, ILCError
from .knots import KnotProblem, row_entries

ADD_TOL = 1e-9
"""A candidate row violated by more than this (in its unit, times 1 + |bound|) enters the working set."""

SEED_SLACK = {0: 1.0, 1: 1.0, 2: 1.0, 3: 0.005, 4: 0.005}
"""Candidate kind -> slack at Delta u = 0 (N*m, N, N, m, m) below which the row is held from the first round: the
rows near their bound at trial k's profile, which the step most often reaches (fewer rounds; the result does
not depend on it). The knots' own rows use kind 1's (N)."""

MAX_ROUNDS = 12
"""Constraint-generation rounds before the knot QP gives up (the update then uses the 1 ms QP)."""


def _seed_slack(kind: np.ndarray) -> np.ndarray:
    """:data:`SEED_SLACK` of each candidate kind in ``kind``."""
    return np.array([SEED_SLACK[k] for k in range(5)])[kind]


def _relaxable(c, cfg: ILCConfig) -> tuple[np.ndarray, np.ndarray]:
    """The candidates :mod:`.solve`'s policy may relax to 0 (those trial k itself breaks, bound < 0): band rows
    (``relax_band``) and workspace rows (``relax_workspace``)."""
    return (c.kind == 0) & (c.bound < 0) & cfg.relax_band, (c.kind >= 3) & (c.bound < 0) & cfg.relax_workspace


def _rows_on_z(pb: KnotProblem, sel: np.ndarray):
    """The candidate rows ``sel`` as sparse rows on z (:func:`jumpilc_core.ilc.knots.row_entries`)."""
    import scipy.sparse as sp

    rr, cc, vv = row_entries(pb, sel)
    return sp.csr_matrix((vv, (rr.astype(int), cc.astype(int))), shape=(len(sel), pb.n_variables))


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


def _piqp_solve(pb: KnotProblem, G, h):
    import piqp

    from .solve import PIQP_SETTINGS, TOL

    s = piqp.SparseSolver()
    for key, value in {**PIQP_SETTINGS, "kkt_solver": "sparse_ldlt"}.items():
        setattr(s.settings, key, getattr(piqp.KKTSolver, value) if key == "kkt_solver" else value)
    s.setup(pb.P, pb.q, pb.Aeq, pb.beq, G, None, h, pb.lb, pb.ub)
    status = s.solve()
    ok = status == piqp.Status.PIQP_SOLVED and s.result.info.mu <= TOL
    x = np.array(s.result.x, float)
    return (x if ok and np.all(np.isfinite(x)) else None), int(s.result.info.iter)


def solve_knots(pb: KnotProblem, cfg: ILCConfig, name: str = "this trial") -> KnotOutcome:
    """Constraint generation over the 1 ms candidates (module docstring), with the relaxations of :mod:`.solve`.

    :class:`ILCError` when the knot QP is infeasible (also relaxed) or does not converge.
    """
    import scipy.sparse as sp

    t0 = time.perf_counter()
    c = pb.cand
    bound = c.bound.copy()
    relax_b, relax_w = _relaxable(c, cfg)
    relaxed = False
    working = bound < _seed_slack(c.kind)
    iters = []
    rounds = 0
    z = None
    while rounds < MAX_ROUNDS:
        rounds += 1
        sel = np.flatnonzero(working)
        G = sp.vstack([pb.G0, _rows_on_z(pb, sel)]).tocsc() if len(sel) else pb.G0.tocsc()
        h = np.r_[pb.h0, bound[sel]]
        z, it = _piqp_solve(pb, G, h)
        iters.append(it)
        if z is None:
            if not relaxed and (relax_b.any() or relax_w.any()):
                relaxed = True
                bound = np.where(relax_b | relax_w, 0.0, bound)
                continue
            raise ILCError(f"{name}: the knot {STAGES[pb.stage]} QP found no solution in round {rounds} "
                           f"(iterations {iters}; {int(working.sum())} 1 ms rows held)")
        val = c.value(pb.state_path(z), pb.input_change(z))
        viol = (val - bound > ADD_TOL * (1.0 + np.abs(bound))) & ~working
        if not viol.any():
            return KnotOutcome(z, "piqp (knots)", int(relax_b.sum()) if relaxed else 0,
                               int(relax_w.sum()) if relaxed else 0, rounds, int(working.sum()), tuple(iters),
                               time.perf_counter() - t0, bound, val)
        working |= viol
    raise ILCError(f"{name}: the knot QP's constraint generation did not settle in {MAX_ROUNDS} rounds")


# ============================================================================================
# The dual active-set solve on the knots (states eliminated): the fast path
# ============================================================================================
DUAL_TOL = 1e-9
"""Relative tolerance of the dual active set: a row is violated when its slack is below -DUAL_TOL (1 + |bound|)."""

DUAL_MAX_STEPS = 400
"""Active-set steps before the dual solve gives up (the update then uses the PIQP knot solve)."""

DUAL_MAX_ROUNDS = 30
"""Constraint-generation rounds of the dual solve (more than :data:`MAX_ROUNDS`: it adds fewer rows a round)."""

WINDOW = 10
"""1 ms samples per window of :func:`_thin`: the knot spacing (the rows of one family in one knot interval move
together, the change being linear there)."""


def _thin(index: np.ndarray, score: np.ndarray, c, n_fixed: int) -> np.ndarray:
    """Of the rows ``index`` (the dual's index space: ``n_fixed`` knot rows, then the candidates ``c``), all the knot
    rows and, per candidate family, leg, motor and side, the row of largest ``score`` in each :data:`WINDOW` of 1 ms
    samples: the rows a round adds (or the seed holds). Adjacent 1 ms rows of one family are nearly parallel; holding
    them all makes the dual degenerate and large, and the worst of a window most often pulls its neighbours in
    (those still broken join in a later round). The optimum does not depend on it: the solve stops only when no
    row of the whole problem is broken."""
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


class _HeldRows:
    """The rows the dual holds, on w, and the solve over them: L^-1 G^T (grown a block at a time), the multipliers and
    the knots ``w`` they give (w = w0 - Pw^-1 G^T l)."""

    def __init__(self, L: np.ndarray, w0: np.ndarray, h: np.ndarray, tol: np.ndarray):
        self.L, self.w0, self.h, self.tol = L, w0, h, tol
        nw = len(w0)
        self.index = np.zeros(0, int)
        self.G, self.V, self.lam = np.zeros((0, nw)), np.zeros((nw, 0)), np.zeros(0)
        self.steps = 0
        self.w = w0

    def add(self, index: np.ndarray, rows: np.ndarray, name: str) -> np.ndarray:
        """Hold rows ``index`` (dense on w), solve the dual of every row held, warm-started; the new knots."""
        import scipy.linalg as sla

        self.index = np.r_[self.index, index]
        self.G = np.vstack([self.G, rows])
        self.lam = np.r_[self.lam, np.zeros(len(index))]
        self.V = np.hstack([self.V, sla.solve_triangular(self.L, rows.T, lower=True, check_finite=False)])
        S = self.V.T @ self.V
        c = self.h[self.index] - self.G @ self.w0
        self.lam, k, status = kernels.nonneg_qp(S, c, self.lam, self.tol[self.index], DUAL_MAX_STEPS - self.steps)
        self.steps += k
        if status != kernels.OK:
            raise ILCError(f"{name}: the dual active set " + ("met dependent rows (an infeasible or degenerate QP)"
                           if status == kernels.SINGULAR else f"did not settle in {DUAL_MAX_STEPS} steps"))
        self.w = self.w0 - sla.solve_triangular(self.L, self.V @ self.lam, lower=True, trans="T", check_finite=False)
        return self.w


def solve_dual(pb: KnotProblem, cfg: ILCConfig, name: str = "this trial") -> KnotOutcome:
    """The knot QP on w alone by constraint generation with a dual active set; where it finds no solution and rows may
    be relaxed, the same with the relaxations of :func:`solve_knots` (every band row and workspace row trial k itself
    breaks held at 0, :mod:`.solve`'s policy); a QP it cannot solve then raises :class:`ILCError`, and
    :func:`solve_knot_qp` hands it to :func:`solve_knots`.

    Rows: the knots' friction rows and force bounds, and the 1 ms candidates, all on w. The rows near their bound
    (:data:`SEED_SLACK`) are held first; each round then adds the rows the current solution breaks (:func:`_thin`) and
    solves the dual of the rows held, min_{l >= 0} 1/2 l^T (G Pw^-1 G^T) l + (h - G w0)^T l, w = w0 - Pw^-1 G^T l
    (w0 = -Pw^-1 qw; warm-started from the last l), until no row is broken: the KKT conditions of the whole knot QP
    then hold.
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
        return _dual(pb, L, c.bound, name, t0)
    except ILCError as exc:
        relax_b, relax_w = _relaxable(c, cfg)
        if not (relax_b.any() or relax_w.any()):
            raise
        try:
            out = _dual(pb, L, np.where(relax_b | relax_w, 0.0, c.bound), name, t0)
        except ILCError as again:
            raise ILCError(f"{exc}; relaxed: {again}") from again
        return dataclasses.replace(out, n_relaxed=int(relax_b.sum()), n_relaxed_workspace=int(relax_w.sum()))


def _dual(pb: KnotProblem, L: np.ndarray, bound: np.ndarray, name: str, t0: float) -> KnotOutcome:
    """:func:`solve_dual`'s constraint generation with the candidates' right-hand sides ``bound``."""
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

    held = _HeldRows(L, sla.cho_solve((L, True), -qw, check_finite=False), h_all, tol_all)
    first = np.flatnonzero(h_all < np.r_[np.full(n0 + 2 * nb, SEED_SLACK[1]), _seed_slack(c.kind)])
    first = _thin(first, -h_all[first], c, n0 + 2 * nb)
    w = held.add(first, rows(first), name) if len(first) else held.w
    rounds = 1  # the seeded solve counts as round 1
    while True:
        rounds += 1
        val, z = lhs(w)
        broken = np.flatnonzero(val - h_all > tol_all)
        is_held = np.isin(broken, held.index)
        if is_held.any():  # a held row the dual solution does not meet: not to be trusted
            worst = float(np.max(val[broken] - h_all[broken]))
            raise ILCError(f"{name}: the dual active set leaves a row it holds broken by {worst:.3g}")
        if not len(broken):
            return KnotOutcome(z, "dual active set (knots)", 0, 0, rounds, len(held.index), (held.steps,),
                               time.perf_counter() - t0, bound, val[n0 + 2 * nb:])
        if rounds > DUAL_MAX_ROUNDS:
            raise ILCError(f"{name}: the dual's constraint generation did not settle in {DUAL_MAX_ROUNDS} rounds")
        broken = _thin(broken, val[broken] - h_all[broken], c, n0 + 2 * nb)
        w = held.add(broken, rows(broken), name)


def solve_knot_qp(pb: KnotProblem, cfg: ILCConfig, name: str = "this trial") -> KnotOutcome:
    """The knot QP: the dual active set (:func:`solve_dual`), and where it finds no solution the PIQP knot solve with
    the relaxations of :mod:`.solve` (:func:`solve_knots`); its status says which."""
    try:
        return solve_dual(pb, cfg, name)
    except ILCError as exc:
        out = solve_knots(pb, cfg, name)
        return dataclasses.replace(out, solver=f"{out.solver} (dual: {exc})")
