"""Solving the learner's QP: the solver call and the fallback policy, with an explicit outcome and status.

Policy (each step only if the previous one found no solution, and only where :class:`ILCConfig`
allows it; ``--paper-literal`` allows none): the configured solver; the same with the battery-band
rows relaxed where u_k itself is outside the band at trial k's speeds (those rows may stay as far
outside as u_k, on the same side; ``relax_band``) and the leg-workspace rows relaxed where trial k's
measured stance is already outside them (the first-order reach or knee clearance may get no worse than
trial k's; ``relax_workspace``); the fallback solver once (:data:`FALLBACK`,
``fallback_solver``); the last iterate of a solver that stalled (at its iteration budget, Clarabel's
"almost solved", or PIQP's residual test met without its complementarity test; of several, the one
of lowest cost; ``accept_almost_solved``). Every candidate, plain solves included, then passes the
full independent check (:mod:`jumpilc_core.ilc.check`) at 1e-6 or the update fails.
:attr:`Outcome.status` says which path produced the solution:
"solved", "solved by the other solver", "almost solved, fully checked", "band relaxed: N rows" and
"workspace relaxed: N rows" (joined with "; " when several apply).

Why the workspace relaxation: on a plant whose legs are not the model's (the ``paper`` surrogate's longer calves) the
measured hip-to-foot distance can exceed the model's reach and the plant's knees come lower than the model's; every
such row is then broken at z = 0 and the QP is infeasible whatever it asks.

Every solver runs on a bounded iteration budget (:data:`BUDGET`), so a stalled solve is detected after at most that
many iterations instead of running for minutes.

Default solver: PIQP (proximal interior point, sparse LDL^T of the KKT system condensed in the inequalities), chosen
by measurement on the tuning set's QPs (``benchmarks/qp_solvers.py``: solved count, time and the check's result per
solver); ``--qp-solver clarabel`` or ``osqp`` selects another.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from .config import STAGES, ILCConfig, ILCError
from .problem import WORKSPACE_FAMILIES, QPProblem

SOLVERS = ("piqp", "clarabel", "osqp")
"""The QP solvers the learner can use (``ILCConfig.solver``, ``--qp-solver``)."""

FALLBACK = {"piqp": "clarabel", "clarabel": "piqp", "osqp": "piqp"}
"""The solver tried once when the configured one finds no solution (``ILCConfig.fallback_solver``)."""

BUDGET = {"piqp": 60, "clarabel": 60, "osqp": 20000}
"""Iteration budget per solver call: about 3x what a converging solve needs on this QP (PIQP and Clarabel
about 20, OSQP up to several thousand); a solver at its budget has stalled."""

TOL = 1e-9
"""Tolerance asked of the solvers (feasibility, optimality; absolute, and for PIQP and OSQP also relative to the
problem's norms); the independent check then holds at 1e-6."""

OPTIONS = {"osqp": dict(eps_abs=TOL, eps_rel=TOL, polishing=True, max_iter=BUDGET["osqp"], verbose=False),
           "clarabel": dict(tol_gap_abs=TOL, tol_gap_rel=TOL, tol_feas=TOL, max_iter=BUDGET["clarabel"], verbose=False)}
"""qpsolvers keyword arguments for the solvers called through it (PIQP is called directly: :func:`_piqp`)."""

BAND = "torque/voltage"
"""The row family whose rows may be relaxed (battery band and torque limit per motor)."""


@dataclass(frozen=True, eq=False)
class Attempt:
    """One solver call: the iterate (None if none), "solved", "stalled" (budget reached with an iterate) or "failed"."""

    x: np.ndarray | None
    result: str
    iterations: int  # -1 where the solver's interface does not report it


PIQP_SETTINGS = dict(eps_abs=TOL, eps_rel=TOL, max_iter=BUDGET["piqp"], kkt_solver="sparse_ldlt_ineq_cond",
                     check_duality_gap=False)
"""PIQP's settings. KKT backend chosen by ``benchmarks/qp_solvers.py`` on the tuning set's QPs (the
inequality-condensed LDL^T had the lowest median).

Termination: primal and dual residuals within :data:`TOL` absolute plus :data:`TOL` relative to the problem's
norms (PIQP's own test; an absolute 1e-9 alone was below the rounding floor of some QPs, 4e-9 with forces of
hundreds of newtons) and the complementarity (PIQP's barrier parameter mu) within :data:`TOL` (:func:`_piqp`),
instead of PIQP's duality-gap test. On QPs with band rows relaxed to h = 0 (a degenerate vertex),
PIQP's computed duality gap stays at about 4e-6 (relative) while mu is 1e-16 and the residuals 1e-9, so it
ran to its budget and the update fell back to Clarabel (0.3-0.6 s; found in the tables' runs of issue 14,
counted as "solved by the other solver"); with this test those QPs end in 25-40 iterations at Clarabel's
objective (to 1e-8, or lower where Clarabel itself stalled). On the tuning set's 18 QPs both tests stop
within 3 iterations of each other, the force changes within 0.04 N and the objectives within 1e-9
(relative): the size of the PIQP-Clarabel difference."""


def _piqp(pb: QPProblem, h: np.ndarray, settings: dict | None = None) -> Attempt:
    """PIQP's sparse interface, set up and solved once, with :data:`PIQP_SETTINGS` (updated by ``settings``)."""
    import piqp

    s = piqp.SparseSolver()
    for key, value in {**PIQP_SETTINGS, **(settings or {})}.items():
        setattr(s.settings, key, getattr(piqp.KKTSolver, value) if key == "kkt_solver" else value)
    s.setup(pb.P, pb.q, pb.Aeq, pb.beq, pb.G, None, h, pb.lb, pb.ub)
    status = s.solve()
    x = np.array(s.result.x, float)
    converged = status == piqp.Status.PIQP_SOLVED and (s.settings.check_duality_gap or s.result.info.mu <= TOL)
    stalled = status == piqp.Status.PIQP_MAX_ITER_REACHED or status == piqp.Status.PIQP_SOLVED
    return Attempt(x, "solved" if converged else ("stalled" if stalled else "failed"), int(s.result.info.iter))


def _qpsolvers(solver: str, pb: QPProblem, h: np.ndarray) -> Attempt:
    """Clarabel or OSQP through qpsolvers, with :data:`OPTIONS`."""
    import qpsolvers

    with warnings.catch_warnings():  # a failed attempt is handled (relaxed, retried or reported) by the caller
        warnings.simplefilter("ignore", UserWarning)
        res = qpsolvers.solve_problem(qpsolvers.Problem(pb.P, pb.q, pb.G, h, pb.Aeq, pb.beq, pb.lb, pb.ub),
                                      solver=solver, **OPTIONS.get(solver, {}))
    x = None if res.x is None else np.asarray(res.x, float)
    extras = res.extras or {}
    status = str(extras.get("status", ""))
    stalled = status in ("AlmostSolved", "MaxIterations") or "maximum iterations" in status.lower()
    iters = getattr(extras.get("info"), "iter", -1)  # OSQP's count; qpsolvers does not pass Clarabel's on (-1)
    return Attempt(x, "solved" if res.found else ("stalled" if stalled else "failed"), int(iters))


def call_solver(solver: str, pb: QPProblem, h: np.ndarray) -> Attempt:
    """One call of ``solver`` on ``pb`` with inequality right-hand side ``h``; a non-finite iterate counts as none."""
    if solver not in SOLVERS:
        raise ILCError(f"unknown QP solver {solver!r} (known: {', '.join(SOLVERS)})")
    att = _piqp(pb, h) if solver == "piqp" else _qpsolvers(solver, pb, h)
    if att.x is None or att.x.shape != (pb.P.shape[0],) or not np.all(np.isfinite(att.x)):
        return Attempt(None, "failed", att.iterations)
    return att


@dataclass(frozen=True, eq=False)
class Outcome:
    """A QP solution candidate: z, which solver (and how) produced it, the band and workspace rows relaxed, the rhs."""

    z: np.ndarray
    solver: str
    n_relaxed: int
    h: np.ndarray
    solve_s: float
    other_solver: bool = False
    almost_solved: bool = False
    iterations: tuple[int, ...] = ()  # of every solver call, in order
    n_relaxed_workspace: int = 0

    @property
    def status(self) -> str:
        """How the solution was found (module docstring): "solved" for a plain solve."""
        parts = [f"band relaxed: {self.n_relaxed} rows"] if self.n_relaxed else []
        if self.n_relaxed_workspace:
            parts.append(f"workspace relaxed: {self.n_relaxed_workspace} rows")
        if self.almost_solved:
            parts.append("almost solved, fully checked")
        elif self.other_solver:
            parts.append("solved by the other solver")
        return "; ".join(parts) or "solved"


class _Attempts:
    """Solver calls on one problem: remembers the stalled iterates and every call's iteration count."""

    def __init__(self, problem: QPProblem):
        self.problem = problem
        self.stalled_iterates: list[tuple[str, np.ndarray]] = []
        self.iterations: list[int] = []

    def __call__(self, solver: str, h: np.ndarray) -> np.ndarray | None:
        att = call_solver(solver, self.problem, h)
        self.iterations.append(att.iterations)
        if att.result == "stalled":
            self.stalled_iterates.append((solver, att.x))
        return att.x if att.result == "solved" else None

    def best_stalled(self) -> tuple[str, np.ndarray] | None:
        """The stalled iterate of lowest cost (solver, z), or None: it still has to pass the full check."""
        pb = self.problem
        cost = [0.5 * x @ (pb.P @ x) + pb.q @ x for _, x in self.stalled_iterates]
        return self.stalled_iterates[int(np.argmin(cost))] if cost else None


def solve(problem: QPProblem, cfg: ILCConfig, name: str = "this trial") -> Outcome:
    """Solve ``problem`` with the fallback policy of the module docstring; :class:`ILCError` if nothing is found."""
    t1 = time.perf_counter()
    attempt = _Attempts(problem)
    hin = problem.h
    used = cfg.solver
    z = attempt(cfg.solver, hin)
    relax = problem.rows_of(BAND) & (hin < 0) & cfg.relax_band
    relax_ws = np.any([problem.rows_of(f) for f in WORKSPACE_FAMILIES], axis=0) & (hin < 0) & cfg.relax_workspace
    n_relaxed = n_ws = 0
    h_used = hin
    if z is None and (relax.any() or relax_ws.any()):
        # u_k itself is outside some motors' band at the speeds trial k reached (typically near
        # lift-off, where back-EMF leaves the motor no driving torque), or trial k's stance itself is
        # outside some workspace rows: those rows may stay as far outside as trial k, on the same side,
        # instead of failing the update (reported)
        n_relaxed, n_ws = int(relax.sum()), int(relax_ws.sum())
        h_used = np.where(relax | relax_ws, 0.0, hin)
        z = attempt(cfg.solver, h_used)
    other = almost = False
    if z is None and cfg.fallback_solver:  # an interior-point solver can stall on badly scaled trials
        used, other = FALLBACK[cfg.solver], True
        z = attempt(used, h_used)
    best = attempt.best_stalled() if z is None and cfg.accept_almost_solved else None
    if best is not None:
        # stopped short of the tolerances: the stalled iterate of lowest cost (PIQP's and Clarabel's can
        # differ), used only if it passes the full independent check (1e-6) like any solution (reported)
        (stalled_by, z), almost = best, True
        used = f"{stalled_by} (almost solved)"
    solve_s = time.perf_counter() - t1
    if z is None:
        # name the family that cannot be met at the current u_k (a quick feasibility probe)
        worst = problem.families[int(np.argmin(hin))] if len(hin) else "unknown"
        tried = f"{cfg.solver} and {used}" if other else cfg.solver
        raise ILCError(f"{name}: the {STAGES[problem.stage]} QP failed with {tried} (infeasible or "
                       f"not converged within {', '.join(map(str, attempt.iterations))} iterations); tightest "
                       f"constraint family at the current profile: {worst}"
                       + ("" if cfg.fallback_solver else " (the paper's method as written: no fallback, the run stops)"))
    return Outcome(z, used, n_relaxed, h_used, solve_s, other, almost, tuple(attempt.iterations), n_ws)
