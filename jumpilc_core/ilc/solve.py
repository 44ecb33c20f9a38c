"""Solving the learner's QP: the solver call and the fallback policy, with an explicit outcome and status.

Policy (each step only if the previous one found no solution, and only where :class:`ILCConfig`
allows it; ``--paper-literal`` allows none): the configured solver; the same with the battery-band
rows relaxed where u_k itself is outside the band at trial k's speeds (those rows may stay as far
outside as u_k, on the same side; ``relax_band``); the other solver once (``fallback_solver``);
Clarabel's "almost solved" iterate of the last attempt (``accept_almost_solved``). Every candidate,
plain solves included, then passes the full independent check (:mod:`jumpilc_core.ilc.check`) at
1e-6 or the update fails. :attr:`Outcome.status` says which path produced the solution:
"solved", "solved by the other solver", "almost solved, fully checked", and "band relaxed: N rows"
(joined with "; " when several apply).

Default solver: Clarabel (interior point), because on this QP (2000 input variables, 10^4
constraint rows) OSQP needed about 1000 ADMM iterations for 1e-6 accuracy in Stage III (0.3 s)
and did not converge within 50000 in Stage I, while Clarabel solves every stage to 1e-10 in
0.15-0.25 s; both give the same solution (tested).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from .config import STAGES, ILCConfig, ILCError
from .problem import QPProblem

OPTIONS = {"osqp": dict(eps_abs=1e-9, eps_rel=1e-9, polishing=True, max_iter=200000, verbose=False),
           "clarabel": dict(tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10, verbose=False)}
"""Solver settings (qpsolvers keyword arguments): tight tolerances, OSQP polishing."""

BAND = "torque/voltage"
"""The row family whose rows may be relaxed (battery band and torque limit per motor)."""


@dataclass(frozen=True, eq=False)
class Outcome:
    """A QP solution candidate: z, which solver (and how) produced it, the band rows relaxed, the rhs used."""

    z: np.ndarray
    solver: str
    n_relaxed: int
    h: np.ndarray
    solve_s: float
    other_solver: bool = False
    almost_solved: bool = False

    @property
    def status(self) -> str:
        """How the solution was found (module docstring): "solved" for a plain solve."""
        parts = [f"band relaxed: {self.n_relaxed} rows"] if self.n_relaxed else []
        if self.almost_solved:
            parts.append("almost solved, fully checked")
        elif self.other_solver:
            parts.append("solved by the other solver")
        return "; ".join(parts) or "solved"


class _Attempts:
    """Solver calls on one problem; remembers Clarabel's last "almost solved" iterate."""

    def __init__(self, problem: QPProblem):
        self.problem = problem
        self.almost: np.ndarray | None = None

    def __call__(self, solver: str, h: np.ndarray) -> np.ndarray | None:
        import qpsolvers

        pb = self.problem
        with warnings.catch_warnings():  # a failed attempt is handled (relaxed, retried or reported) by the caller
            warnings.simplefilter("ignore", UserWarning)
            res = qpsolvers.solve_problem(qpsolvers.Problem(pb.P, pb.q, pb.G, h, pb.Aeq, pb.beq, pb.lb, pb.ub),
                                          solver=solver, **OPTIONS.get(solver, {}))
        x = None if res.x is None else np.asarray(res.x, float)
        finite = x is not None and x.shape == (pb.P.shape[0],) and np.all(np.isfinite(x))
        if not res.found and finite and solver == "clarabel" and str((res.extras or {}).get("status")) == "AlmostSolved":
            self.almost = x
        return x if res.found and finite else None


def solve(problem: QPProblem, cfg: ILCConfig, name: str = "this trial") -> Outcome:
    """Solve ``problem`` with the fallback policy of the module docstring; :class:`ILCError` if nothing is found."""
    t1 = time.perf_counter()
    attempt = _Attempts(problem)
    hin = problem.h
    used = cfg.solver
    z = attempt(cfg.solver, hin)
    relax = problem.rows_of(BAND) & (hin < 0)
    n_relaxed = 0
    h_used = hin
    if z is None and relax.any() and cfg.relax_band:
        # u_k itself is outside some motors' band at the speeds trial k reached (typically near
        # lift-off, where back-EMF leaves the motor no driving torque): those rows may stay as
        # far outside as u_k, on the same side, instead of failing the update (reported)
        n_relaxed = int(relax.sum())
        h_used = np.where(relax, 0.0, hin)
        z = attempt(cfg.solver, h_used)
    other = almost = False
    if z is None and cfg.fallback_solver:  # the interior-point solver can stall on badly scaled trials
        used, other = ("osqp" if cfg.solver == "clarabel" else "clarabel"), True
        z = attempt(used, h_used)
    if z is None and attempt.almost is not None and cfg.accept_almost_solved:
        # stalled short of the tolerances: Clarabel's "almost solved" iterate, used only if it passes
        # the full independent check (1e-6) like any solution (reported)
        z, used, almost = attempt.almost, "clarabel (almost solved)", True
    solve_s = time.perf_counter() - t1
    if z is None:
        # name the family that cannot be met at the current u_k (a quick feasibility probe)
        worst = problem.families[int(np.argmin(hin))] if len(hin) else "unknown"
        tried = f"{cfg.solver} and {used}" if other else cfg.solver
        raise ILCError(f"{name}: the {STAGES[problem.stage]} QP failed with {tried} (infeasible or "
                       f"not converged); tightest constraint family at the current profile: {worst}"
                       + ("" if cfg.fallback_solver else " (the paper's QP as written: no fallback, the run stops)"))
    return Outcome(z, used, n_relaxed, h_used, solve_s, other, almost)
