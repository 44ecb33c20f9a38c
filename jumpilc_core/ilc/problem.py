"""The learner's QP as data (:class:`QPProblem`) and its builder (:func:`build_problem`).

Sparse lifted form. Variables z = (Delta_u, Delta_x): the free input changes Delta_u (stance legs
only, 1 ms, t < N_c; :class:`Layout`) and the predicted state changes Delta_x_{t_a..N_c} of the SRB
model (:mod:`jumpilc_core.model.srb`), tied by the equality rows ("SRB dynamics")

    Delta_x_{t_a} = G_{t_a} Delta_u,    Delta_x_{t+1} = A Delta_x_t + B_{k,t} Delta_u_t  (t_a <= t < N_c).

Cost: sum_{t in S_i} (e_{k,t} - Delta_x_t)^T Q^e (e_{k,t} - Delta_x_t) + Delta_u^T Q^u Delta_u (+ the
stance trust region); window instants in flight weigh A^(t - N_c) Delta_x_{N_c} (no input in flight).
Inequality rows G z <= h, each tagged with its family (:mod:`jumpilc_core.ilc.constraints`), and
variable bounds lb <= z <= ub (the normal-force bounds on the Delta_u_z entries).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..io import trial_log
from ..model import robot, srb
from . import constraints
from .config import ILCConfig, ILCError
from .schedule import Schedule
from .error_signal import learning_errors


@dataclass(frozen=True, eq=False)
class Layout:
    """Where each unknown sits in z: the free entries of u (``free``, indices into u.ravel()) then Delta_x_{t_a..N_c}."""

    n_c: int
    free: np.ndarray
    t_a: int

    @classmethod
    def of(cls, sched: Schedule, t_a: int) -> "Layout":
        """The layout of a schedule whose state chain starts at instant ``t_a``."""
        return cls(sched.n_c, np.flatnonzero(sched.stance_mask().ravel()), t_a)

    @property
    def nu(self) -> int:
        """Number of input variables."""
        return len(self.free)

    @property
    def chain(self) -> np.ndarray:
        """Instants t_a..N_c whose Delta_x_t are variables."""
        return np.arange(self.t_a, self.n_c + 1)

    @property
    def nx(self) -> int:
        """Number of state variables."""
        return 6 * len(self.chain)

    @property
    def col_of(self) -> np.ndarray:
        """Column of each entry of u.ravel() (-1 where the entry is not a variable)."""
        col = -np.ones(self.n_c * 4, int)
        col[self.free] = np.arange(self.nu)
        return col

    def ix(self, t):
        """Column of Delta_x_t[0] (t in the chain)."""
        return self.nu + 6 * (np.asarray(t) - self.t_a)

    def input_change(self, z: np.ndarray) -> np.ndarray:
        """Delta_u (n_c, 4) from a solution (zero on entries that are not variables)."""
        du = np.zeros(self.n_c * 4)
        du[self.free] = z[: self.nu]
        return du.reshape(self.n_c, 4)

    def state_change(self, z: np.ndarray) -> np.ndarray:
        """Delta_x_t for t = t_a..N_c (rows) from a solution."""
        return z[self.nu:].reshape(-1, 6)


class RowFamilies:
    """The row-family bookkeeping of a QP form (:class:`QPProblem`, :class:`jumpilc_core.ilc.knots.KnotProblem`): its
    ``families`` (one name per inequality row, in runs of one family) indexed for :mod:`jumpilc_core.ilc.check`."""

    families: tuple[str, ...]

    @cached_property
    def family_index(self) -> tuple[tuple[str, ...], np.ndarray]:
        """The rows' families (distinct, in order of appearance) and each row's index into them."""
        names: dict[str, int] = {}
        keys, lens = [], []
        for f, run in itertools.groupby(self.families):  # runs of one family: a few, in the rows' order
            keys.append(names.setdefault(f, len(names)))
            lens.append(len(list(run)))
        return tuple(names), np.repeat(np.array(keys, np.intp), np.array(lens, np.intp))

    def rows_of(self, family: str) -> np.ndarray:
        """Boolean mask of the rows of ``family``."""
        names, code = self.family_index
        return code == names.index(family) if family in names else np.zeros(len(code), bool)

    @property
    def all_families(self) -> tuple[str, ...]:
        """Every constraint family of the problem: its row families, the force bounds and the SRB dynamics."""
        return tuple(dict.fromkeys(("force bounds", "SRB dynamics") + self.family_index[0]))


@dataclass(frozen=True, eq=False)
class QPProblem(RowFamilies):
    """min 1/2 z^T P z + q^T z  s.t.  Aeq z = beq,  G z <= h,  lb <= z <= ub; row families in ``families``."""

    layout: Layout
    P: object  # scipy.sparse csc
    q: np.ndarray
    Aeq: object
    beq: np.ndarray
    G: object
    h: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    families: tuple[str, ...]  # one per row of G
    meta: dict  # per row of G: "t" (instant), "leg" (2D leg), "motor" (-1 if none), "side" (+1 / -1)
    errors: np.ndarray  # e_{k,t} (N+1, 6) the cost was built from
    stage: int

    def active_rows(self, z: np.ndarray, h: np.ndarray | None = None, tol: float = 1e-6) -> tuple[dict, dict]:
        """Where solution ``z`` sits on its constraints: ({family: rows at their bound}, {motor: torque/voltage rows at
        theirs}); a row is at its bound where its slack h - G z is at most ``tol`` (1 + |h|), ``h`` the right-hand
        side the solver used (default the problem's). "force bounds" counts the f_z variables at f_min or f_max."""
        h = self.h if h is None else h
        at = (h - self.G @ z) <= tol * (1.0 + np.abs(h))
        names, code = self.family_index
        fams = {f: int(np.count_nonzero(at & (code == i))) for i, f in enumerate(names)}
        nu = self.layout.nu
        bounded = np.isfinite(self.lb[:nu]) | np.isfinite(self.ub[:nu])
        near = (np.abs(z[:nu] - self.lb[:nu]) <= tol * (1 + np.abs(self.lb[:nu]))) | \
               (np.abs(z[:nu] - self.ub[:nu]) <= tol * (1 + np.abs(self.ub[:nu])))
        fams["force bounds"] = int(np.count_nonzero(bounded & near))
        motors = self.meta["motor"][at & self.rows_of("torque/voltage")]
        return fams, {int(m): int(c) for m, c in zip(*np.unique(motors, return_counts=True))}


    # the independent check's interface (shared with jumpilc_core.ilc.knots.KnotProblem)
    @property
    def n_c(self) -> int:
        """Instants of the contact phase."""
        return self.layout.n_c

    @property
    def chain(self) -> np.ndarray:
        """Instants whose state changes are variables."""
        return self.layout.chain

    @property
    def chain_blocks(self) -> int:
        """6-row blocks of the SRB dynamics rows (one per instant of the chain)."""
        return self.Aeq.shape[0] // 6

    @property
    def n_variables(self) -> int:
        """Variables of the QP: the free input changes and the chain's state changes."""
        return self.layout.nu + self.layout.nx

    @property
    def n_input_variables(self) -> int:
        """Force-change variables (the free 1 ms samples)."""
        return self.layout.nu

    def input_change(self, z: np.ndarray) -> np.ndarray:
        """Delta u (n_c, 4) of solution ``z``."""
        return self.layout.input_change(z)

    def predicted_states(self, z: np.ndarray) -> np.ndarray:
        """The solution's Delta x at :attr:`chain`'s instants."""
        return self.layout.state_change(z)


def _chain_start(sched: Schedule, win: np.ndarray, cfg: ILCConfig) -> int:
    """First instant of the state chain: every stance instant when leg-workspace rows are on, else the window's."""
    return 1 if (cfg.reach_margin, cfg.knee_margin) != (None, None) else int(min(win.min(), sched.n_c))


def _dynamics(B: np.ndarray, lay: Layout, mask: np.ndarray, dt: float):
    """The SRB equality rows (Aeq, beq): Delta_x_{t_a} = G_{t_a} Delta_u and the one-step chain to N_c."""
    import scipy.sparse as sp

    free, t_a, n_c, nu, col_of = lay.free, lay.t_a, lay.n_c, lay.nu, lay.col_of
    chain, ix = lay.chain, lay.ix
    rows, cols, vals = [], [], []
    # Delta_x_{t_a} = G_{t_a} Delta_u: the lifted matrix's row block, built by recursion
    G = srb.lifted_matrix(B, [t_a], dt)[0][:, free]
    gr, gc = np.nonzero(G)
    rows.append(gr)
    cols.append(gc)
    vals.append(-G[gr, gc])
    for i in range(6):
        rows.append(np.array([i]))
        cols.append(np.array([ix(t_a) + i]))
        vals.append(np.array([1.0]))
    # chain: Delta_x_{t+1} - A Delta_x_t - B_t Delta_u_t = 0 for t = t_a..N_c-1
    tt = chain[:-1]
    r0 = 6 + 6 * (tt - t_a)
    for i in range(6):
        rows += [r0 + i, r0 + i]
        cols += [ix(tt + 1) + i, ix(tt) + i]
        vals += [np.ones(len(tt)), -np.ones(len(tt))]
    for i in range(3):
        rows.append(r0 + i)
        cols.append(ix(tt) + 3 + i)
        vals.append(-dt * np.ones(len(tt)))
    tb, ib, jb = np.nonzero(B[t_a:n_c])
    tb = tb + t_a
    keep = mask[tb, jb]
    tb, ib, jb = tb[keep], ib[keep], jb[keep]
    rows.append(6 + 6 * (tb - t_a) + ib)
    cols.append(col_of[4 * tb + jb])
    vals.append(-B[tb, ib, jb])
    n_eq = 6 * len(chain)
    Aeq = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n_eq, nu + lay.nx))
    return Aeq, np.zeros(n_eq)


def _cost(e: np.ndarray, win: np.ndarray, lay: Layout, cfg: ILCConfig, dt: float):
    """(P, q) of the stage's cost: window errors, Q^u on Delta_u, the stance trust region, the flight part.

    P is diagonal but for the 6x6 flight block on Delta_x_{N_c}; it is assembled in one COO call
    (duplicate entries are summed), with every diagonal entry present so its pattern does not depend on the stage.
    """
    import scipy.sparse as sp

    nu, nx, n_c, ix = lay.nu, lay.nx, lay.n_c, lay.ix
    Qe = np.asarray(cfg.qe, float)
    diag = np.r_[np.full(nu, 2 * cfg.qu_at(dt)), np.zeros(nx)]
    qvec = np.zeros(nu + nx)
    in_c = win[win <= n_c]
    idx = (ix(in_c)[:, None] + np.arange(6)).ravel()  # window instants in stance, (x, z, pitch, velocities)
    diag[idx] += np.tile(2 * Qe, len(in_c))
    qvec[idx] = (-2 * Qe * e[in_c, :6]).ravel()
    if cfg.stance_trust > 0:  # keep the stance motion near the one the trial showed the legs can make
        diag[(ix(lay.chain)[:, None] + np.arange(3)).ravel()] += 2 * cfg.stance_trust
    rows, cols, vals = [np.arange(nu + nx)], [np.arange(nu + nx)], [diag]
    fl = win[win > n_c]
    if len(fl):
        H, g = _flight_terms(e, fl, n_c, Qe, dt)
        blk = ix(n_c) + np.arange(6)
        rows.append(np.repeat(blk, 6))
        cols.append(np.tile(blk, 6))
        vals.append((2 * H).ravel())
        qvec[blk] += -2 * g
    P = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nu + nx, nu + nx))
    return P, qvec


def _flight_terms(e: np.ndarray, fl: np.ndarray, n_c: int, Qe: np.ndarray, dt: float):
    """sum over flight instants t of A^(t-N_c)^T Q^e A^(t-N_c) (6x6) and A^(t-N_c)^T Q^e e_t (6)."""
    H = np.zeros((6, 6))
    g = np.zeros(6)
    Am = srb.state_matrix(dt)
    Apow = np.eye(6)
    want = set(fl.tolist())
    for t in range(n_c + 1, int(fl.max()) + 1):  # A^(t - N_c), one step at a time
        Apow = Am @ Apow
        if t in want:
            H += Apow.T @ np.diag(Qe) @ Apow
            g += Apow.T @ (Qe * e[t])
    return H, g


WORKSPACE_FAMILIES = ("leg reach", "knee clearance")
"""Row families on the predicted state change (built when their margin in :class:`ILCConfig` is not None)."""


def _inequalities(log: trial_log.TrialLog, uk: np.ndarray, sched: Schedule, cfg: ILCConfig, lay: Layout,
                  params: robot.RobotParams | None):
    """(G, h, lb, ub, families, meta): input rows and bounds, then the leg-workspace rows on Delta_x."""
    import scipy.sparse as sp

    nvar = lay.nu + lay.nx
    rows = constraints.input_constraints(log, uk, sched, cfg, params)
    Gin = sp.hstack([rows.G, sp.csc_matrix((rows.G.shape[0], lay.nx))]).tocsc()
    hin, families, meta = rows.h, list(rows.families), {k: [v] for k, v in rows.meta.items()}
    builders = {"leg reach": (cfg.reach_margin, constraints.reach_constraints),
                "knee clearance": (cfg.knee_margin, constraints.knee_constraints)}
    for family in WORKSPACE_FAMILIES:
        margin, build = builders[family]
        if margin is None:
            continue
        sr = build(log, sched, margin, params)
        Gin = sp.vstack([Gin, constraints.state_rows(lay, sr.t, sr.c, nvar)]).tocsc()
        hin = np.r_[hin, sr.r]
        families += [family] * len(sr.t)
        for key, v in (("t", sr.t), ("leg", sr.leg), ("motor", -1), ("side", 1)):
            meta[key].append(np.broadcast_to(np.asarray(v, int), (len(sr.t),)))
    lb = np.r_[rows.lb, np.full(lay.nx, -np.inf)]
    ub = np.r_[rows.ub, np.full(lay.nx, np.inf)]
    return Gin, hin, lb, ub, families, {k: np.concatenate(v) for k, v in meta.items()}


def build_problem(log: trial_log.TrialLog, u_k: np.ndarray, body_ref: np.ndarray, sched: Schedule, stage: int,
                  cfg: ILCConfig, model: srb.SRBParams, params: robot.RobotParams | None = None,
                  name: str = "this trial", error_scale: float = 1.0,
                  final_error: np.ndarray | None = None) -> QPProblem:
    """The QP of the update after trial k (its log, its force profile ``u_k``) for ``stage``.

    The cost asks for ``error_scale`` times the measured errors (a shorter step), with the position
    errors at N replaced by ``final_error`` (3,) if given (:mod:`jumpilc_core.ilc.sensitivity`);
    ``errors`` keeps the measured ones.
    """
    n, n_c, dt = sched.n, sched.n_c, sched.dt
    e = learning_errors(log, body_ref, n, cfg.ballistic_after_touchdown)
    B = srb.input_matrices(log, n_c, model, dt, params)
    win = sched.window(stage)
    lay = Layout.of(sched, _chain_start(sched, win, cfg))
    Aeq, beq = _dynamics(B, lay, sched.stance_mask(), dt)
    ec = e.copy()
    if final_error is not None:
        ec[n, :3] = final_error
    P, qvec = _cost(error_scale * ec, win, lay, cfg, dt)
    uk = np.asarray(u_k, float).reshape(n_c, 4)
    G, h, lb, ub, families, meta = _inequalities(log, uk, sched, cfg, lay, params)
    if np.any(lb > ub + 1e-12):
        raise ILCError(f"{name}: normal-force bounds are empty (f_min > f_max)")
    return QPProblem(lay, P, qvec, Aeq, beq, G, h, lb, ub, tuple(families), meta, e, stage)
