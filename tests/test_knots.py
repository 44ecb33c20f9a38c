"""The knot QP (issue 40, ``ILCConfig.formulation = "knots"``): its maps re-derived, and against the 1 ms QP on tuning-set QPs."""

import dataclasses
import warnings

import numpy as np
import pytest

from jumpilc_core import experiments, ilc, sim
from jumpilc_core.experiments import tuning_set
from jumpilc_core.ilc import knot_solve, knots
from jumpilc_core.io import trial_log
from jumpilc_core.model import srb

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

FORCE_GAP_N = 50.0
"""N: the largest |u_knots - u_1ms| on the tuning-set QPs (measured 1.8-47.0 N per QP at the tuning set's Q^u of 3e-7,
stop 50; 1.2-37.9 N at 1e-6 before it; each largest in the last 10 ms
before the rear legs' lift-off, where the 1 ms optimum zig-zags from one sample to the next and a knot interval
cannot; before those 10 ms up to 24 N in one QP, box (45, 15) cm stage II, and at most 7 N in the others)."""

MEDIAN_GAP_N = 0.05
"""N: the median of the difference over the stance samples (measured: 0.003-0.014 N)."""

FINAL_GAP = np.array([0.002, 0.002, np.deg2rad(1.0)])
"""m, m, rad: the predicted final position change of the two formulations (measured: within 0.9 mm and 0.8 deg)."""


@pytest.fixture(scope="module")
def tuning_qps(tmp_path_factory):
    """(log, u_k, body, sched, stage, cfg, model) of the updates of a 4-trial run of each tuning-set reference (stages
    I, II, II, III), learned with the 1 ms QP (so u_k is not linear between the knots: the knots' 1 ms candidate rows are
    exercised): tuning-set tasks only, never a table's."""
    out = []
    for task, (x, z) in tuning_set.TUNING_REFERENCES.items():
        start, target, cfg = ilc.Start.from_reference(experiments.REFERENCES / f"{task}.npz"), ilc.Target(x, z), \
            ilc.ILCConfig(formulation="1ms")
        run = tmp_path_factory.mktemp(task)
        sim.learn(start, target, run, cfg=cfg, max_trials=4, stop_when_reached=False)
        sched = ilc.Schedule.of(start.command)
        model = srb.SRBParams.from_robot(start.command.q_ref[0])
        for k in range(1, 4):
            log, u = trial_log.TrialLog.load(ilc.trial_path(run, k)), ilc.load_command(run, k).u[: sched.n_c]
            out.append((log, np.asarray(u, float), start.target_state(target), sched, cfg.stage(k), cfg, model))
    return out


def test_the_knots_of_a_reference_reproduce_it_and_the_basis_is_its_interpolation(tuning_qps):
    log, u, body, sched, *_ = tuning_qps[0]
    grid = knots.KnotGrid.of(sched)
    assert grid.linear_legs(u) == (True, True)  # a TO reference: linear between 10 ms knots, last knot held
    np.testing.assert_allclose(grid.input_change(grid.knot_values(u)), u, atol=1e-9)
    rng = np.random.default_rng(1)
    bumpy = u + rng.normal(scale=1.0, size=u.shape) * sched.stance_mask()
    assert grid.linear_legs(bumpy) == (False, False)
    # the basis by its definition: knots every 10 ms and at the last stance sample, linear in between, zero out of stance
    w = rng.normal(size=grid.nw)
    du = grid.input_change(w)
    for leg, _, end in sched.stance_legs():
        kt = np.unique(np.r_[np.arange(0, end, knots.STEP), end - 1])
        kn = w[grid.knot_cols[leg][:, None] + np.arange(2)]  # (knots, 2)
        t = np.arange(end)
        for c in range(2):
            want = np.interp(t, kt, kn[:, c])
            np.testing.assert_allclose(du[:end, 2 * leg + c], want, atol=1e-12)
        assert np.all(du[end:, 2 * leg:2 * leg + 2] == 0.0)


def test_interval_maps_and_cost_equal_the_1ms_chain_and_cost(tuning_qps):
    """For random knots, the knot problem's states (its node equalities and intra-interval maps) equal the SRB model's
    1 ms forward simulation, and its objective equals the 1 ms QP's objective at the same Delta u and Delta x."""
    rng = np.random.default_rng(2)
    for log, u, body, sched, stage, cfg, model in tuning_qps[:3]:
        kp = knots.build_knot_problem(log, u, body, sched, stage, cfg, model)
        pb = ilc.build_problem(log, u, body, sched, stage, cfg, model)
        w = rng.normal(scale=20.0, size=kp.n_input_variables)
        du = kp.grid.input_change(w)
        B = srb.input_matrices(log, sched.n_c, model, sched.dt)
        dx = srb.predict_state_change(B, du, sched.n_c, sched.dt)  # the model's own 1 ms recursion
        X = dx[np.r_[kp.iv.tau, sched.n_c]]  # the nodes
        z = np.r_[X.ravel(), w]
        assert np.abs(kp.Aeq @ z - kp.beq).max() < 1e-10  # the node equalities hold on the true chain
        np.testing.assert_allclose(kp.state_path(z), dx, atol=1e-10)
        z1 = np.r_[du.ravel()[pb.layout.free], dx[pb.layout.chain].ravel()]
        assert np.abs(pb.Aeq @ z1).max() < 1e-10
        obj_knots = 0.5 * z @ (kp.P @ z) + kp.q @ z
        obj_1ms = 0.5 * z1 @ (pb.P @ z1) + pb.q @ z1
        assert obj_knots == pytest.approx(obj_1ms, rel=1e-9, abs=1e-9)


def test_knot_update_meets_every_1ms_constraint_and_stays_near_the_1ms_optimum(tuning_qps):
    gaps, medians, finals = [], [], []
    for log, u, body, sched, stage, cfg, model in tuning_qps:
        fast = dataclasses.replace(cfg, formulation="knots")
        u_ref, rep_ref = ilc.ilc_update(log, u, body, sched, stage, dataclasses.replace(cfg, formulation="1ms"), model)
        u_new, rep = ilc.ilc_update(log, u, body, sched, stage, fast, model)
        assert rep["formulation"] == "knots", rep["qp_status"]
        # the independent check, at every 1 ms sample, on the knot solution (ilc_update refuses > 1e-6; re-run here)
        assert set(rep["checks"]) >= {"normal_force", "friction", "torque", "voltage", "srb_dynamics", "leg_reach",
                                      "knee_clearance", "row_coverage", "swing_zero"}
        assert max(rep["checks"].values()) <= 1e-6
        assert ilc.check_force_profile(u_new, log, sched, fast) == pytest.approx(
            {k: 0.0 for k in ("swing_zero", "normal_force", "friction", "torque", "voltage")}, abs=1e-6)
        d = np.abs(u_new - u_ref)[sched.stance_mask()]
        gaps.append(d.max())
        medians.append(np.median(d))
        finals.append(np.abs(np.subtract(rep["predicted_final_change"][:3], rep_ref["predicted_final_change"][:3])))
    assert np.all(np.max(finals, axis=0) <= FINAL_GAP), finals
    assert max(gaps) <= FORCE_GAP_N, gaps
    assert np.median(medians) <= MEDIAN_GAP_N, medians


def test_a_failed_knot_qp_falls_back_to_the_1ms_qp_and_says_so(tuning_qps, monkeypatch):
    log, u, body, sched, stage, cfg, model = tuning_qps[0]
    from jumpilc_core.ilc import update

    def fail(*a, **k):
        raise ilc.ILCError("planted failure")

    monkeypatch.setattr(update, "solve_knot_qp", fail)
    fast = dataclasses.replace(cfg, formulation="knots")
    _, rep = ilc.ilc_update(log, u, body, sched, stage, fast, model)
    assert rep["formulation"] == "1ms" and "knot QP: planted failure" in rep["qp_status"]
    with pytest.raises(ilc.ILCError, match="planted"):
        ilc.ilc_update(log, u, body, sched, stage, dataclasses.replace(fast, fallback_solver=False), model)


def test_constraint_generation_holds_the_rows_it_needs(tuning_qps, monkeypatch):
    """Tighten one torque row the first round does not hold until it binds: the knot QP must find it, add it, meet it."""
    log, u, body, sched, stage, cfg, model = tuning_qps[0]
    kp = knots.build_knot_problem(log, u, body, sched, stage, cfg, model)
    out = knot_solve.solve_knot_qp(kp, cfg)
    c = kp.cand
    val = c.value(kp.state_path(out.z), kp.input_change(out.z))
    monkeypatch.setitem(knot_solve.SEED_SLACK, 0, -np.inf)  # no torque row held from the first round
    rows = np.flatnonzero((c.kind == 0) & (c.bound > 1.0))
    r = rows[np.argmax(val[rows])]
    assert val[r] > 0.6
    tight = dataclasses.replace(c, bound=np.where(np.arange(len(c.bound)) == r, val[r] - 0.5, c.bound))
    kp2 = dataclasses.replace(kp, cand=tight)
    out2 = knot_solve.solve_knot_qp(kp2, cfg)
    v2 = tight.value(kp2.state_path(out2.z), kp2.input_change(out2.z))
    assert out2.rounds >= 2 and out2.working_rows >= 1
    assert v2[r] <= tight.bound[r] + 1e-7
    assert np.all(v2 <= out2.bound + 1e-7 * (1 + np.abs(out2.bound)))


def test_formulation_is_validated_and_off_in_the_papers_qp():
    with pytest.raises(ValueError, match="formulation"):
        ilc.ILCConfig(formulation="10ms")
    assert ilc.ILCConfig().formulation == "knots"
    assert ilc.ILCConfig(formulation="knots").paper_literal().formulation == "1ms"
    assert not dataclasses.replace(ilc.ILCConfig().paper_literal(), formulation="knots").is_paper_literal


def _piqp_optimum(kp, bound):
    """The knot QP with every 1 ms candidate row at once (no constraint generation), by PIQP: the reference the
    active sets are compared with (None where PIQP finds no solution)."""
    import piqp
    import scipy.sparse as sp

    rr, cc, vv = knots.row_entries(kp, np.arange(len(bound)))
    G = sp.vstack([kp.G0, sp.csr_matrix((vv, (rr.astype(int), cc.astype(int))), shape=(len(bound), kp.n_variables))])
    s = piqp.SparseSolver()
    s.settings.eps_abs = s.settings.eps_rel = 1e-10
    s.settings.max_iter = 200
    s.setup(kp.P, kp.q, kp.Aeq, kp.beq, G.tocsc(), None, np.r_[kp.h0, bound], kp.lb, kp.ub)
    return np.array(s.result.x) if s.solve() == piqp.Status.PIQP_SOLVED else None


def _objective(kp, z):
    return 0.5 * z @ (kp.P @ z) + kp.q @ z


def test_both_active_sets_reach_the_optimum_of_the_whole_knot_qp(tuning_qps):
    """The fast (dual Gram) and the robust (QR) active set, each by constraint generation, against PIQP on the knot
    QP with all its rows: the same optimum (forces within 1e-2 N; PIQP stops at its tolerances), the active sets'
    objective not above PIQP's, and the nodes' states the knots' (X = T w)."""
    import scipy.linalg as sla

    for log, u, body, sched, stage, cfg, model in tuning_qps:
        kp = knots.build_knot_problem(log, u, body, sched, stage, cfg, model)
        ref = _piqp_optimum(kp, kp.cand.bound)
        L = sla.cholesky(kp.condensed[1], lower=True)
        for held in (knot_solve._RangeSpace, knot_solve._QR):
            out = knot_solve._dual(kp, L, kp.cand.bound, held, "test", 0.0)
            assert np.abs(kp.knots(out.z) - kp.knots(ref)).max() < 1e-2, held
            assert _objective(kp, out.z) <= _objective(kp, ref) + 1e-9 * (1 + abs(_objective(kp, ref)))
            assert np.abs(kp.Aeq @ out.z).max() < 1e-9
        assert knot_solve.solve_knot_qp(kp, cfg).solver == "dual active set (knots)"


def test_an_infeasible_knot_qp_is_solved_relaxed_as_the_1ms_qp_would_be(tuning_qps):
    """Band rows trial k itself breaks (bound < 0) made unmeetable: the QR active set finds the QP infeasible (the fast
    one may not decide that), then solves it with those rows held at 0 (the policy of the 1 ms QP), says how many it
    relaxed, and meets PIQP's relaxed optimum; with relax_band off the update has no knot solution."""
    log, u, body, sched, stage, cfg, model = tuning_qps[0]
    kp = knots.build_knot_problem(log, u, body, sched, stage, cfg, model)
    c = kp.cand
    band = np.flatnonzero(c.kind == 0)[:40]
    # 40 torque/voltage rows made unmeetable (a change of -1e4 N*m or V past their bound): no step meets them all
    tight = dataclasses.replace(c, bound=np.where(np.isin(np.arange(len(c.bound)), band), -1e4, c.bound))
    kp2 = dataclasses.replace(kp, cand=tight)
    assert _piqp_optimum(kp2, tight.bound) is None
    out = knot_solve.solve_knot_qp(kp2, cfg)
    relaxed = (tight.kind == 0) & (tight.bound < 0)
    assert out.n_relaxed == int(np.count_nonzero(relaxed)) and out.solver.startswith("QR active set")
    assert np.all(out.bound[band] == 0.0)
    ref = _piqp_optimum(kp2, np.where(relaxed, 0.0, tight.bound))
    assert np.abs(kp2.knots(out.z) - kp2.knots(ref)).max() < 1e-2
    with pytest.raises(ilc.ILCError, match="infeasible"):
        knot_solve.solve_knot_qp(kp2, dataclasses.replace(cfg, relax_band=False))


def _random_qp(rng, n, m):
    """A strictly convex QP with m rows on n variables, feasible, with dependent rows (a multiple, a sum) and
    sparse ones."""
    A = rng.normal(size=(n, n))
    P, g = A @ A.T + 0.1 * np.eye(n), rng.normal(size=n)
    C = rng.normal(size=(m, n)) * (rng.uniform(size=(m, n)) < 0.5)
    if m > 3:
        C[1], C[2] = 2.0 * C[0], C[0] + C[3]
    return P, g, C, C @ rng.normal(size=n) + rng.uniform(0.0, 1.0, m)


def _kkt_error(P, g, C, h, w, act, u, q):
    lam = np.zeros(len(h))
    lam[act[:q]] = u[:q]
    return max(np.abs(P @ w + g + C.T @ lam).max(), (C @ w - h).max(), -lam.min(), abs(lam @ (C @ w - h)))


@pytest.mark.parametrize("kernel", ["dual", "qr"])
def test_the_active_set_kernels_reach_the_kkt_point_of_random_qps_continued_over_rounds(kernel):
    """Each kernel on 300 random QPs (dependent rows included), its pool grown in up to four rounds and continued from
    where it stood: the KKT conditions hold at the end (stationarity, feasibility, multipliers >= 0, complementarity)."""
    import scipy.linalg as sla
    import scipy.sparse as sp

    from jumpilc_core.ilc import kernels

    rng = np.random.default_rng(7)
    for _ in range(300):
        n, m = int(rng.integers(3, 25)), int(rng.integers(2, 60))
        P, g, C, h = _random_qp(rng, n, m)
        L = np.linalg.cholesky(P)
        w0 = sla.cho_solve((L, True), -g)
        act, u, q = np.zeros(m + 1, np.int64), np.zeros(m + 1), 0
        if kernel == "dual":
            V = sla.solve_triangular(L, C.T, lower=True)
            S, Lc = V.T @ V, np.zeros((m, m))
        else:
            w, JT, R = w0.copy(), sla.solve_triangular(L, np.eye(n), lower=True), np.zeros((n, n))
        for k in sorted(set(rng.integers(1, m, 3).tolist()) | {m}):
            tol = np.full(k, 1e-10)
            if kernel == "dual":
                q, _, status = kernels.dual_active_set(np.ascontiguousarray(S[:k, :k]), (h - C @ w0)[:k], tol, act, u,
                                                       Lc, q, 2000)
            else:
                M = sp.csr_matrix(C[:k])
                q, _, status = kernels.qr_active_set(M.indptr.astype(np.int64), M.indices.astype(np.int64), M.data,
                                                     h[:k], tol, w, JT, R, act, u, q, 2000)
            assert status == kernels.OK
        if kernel == "dual":
            lam = np.zeros(m)
            lam[act[:q]] = u[:q]
            w = w0 - sla.cho_solve((L, True), C.T @ lam)
        assert _kkt_error(P, g, C, h, w, act, u, q) < 1e-7


def test_the_qr_kernel_says_when_rows_are_inconsistent():
    from jumpilc_core.ilc import kernels
    import scipy.sparse as sp

    C = sp.csr_matrix(np.array([[1.0, 0.0], [-1.0, 0.0]]))  # w_0 <= -1 and w_0 >= 1
    q, _, status = kernels.qr_active_set(C.indptr.astype(np.int64), C.indices.astype(np.int64), C.data,
                                         np.array([-1.0, -1.0]), np.full(2, 1e-10), np.zeros(2), np.eye(2),
                                         np.zeros((2, 2)), np.zeros(3, np.int64), np.zeros(3), 0, 100)
    assert status == kernels.INFEASIBLE


def test_a_fast_active_set_that_cannot_settle_hands_the_knot_qp_to_the_qr_one(tuning_qps, monkeypatch):
    from jumpilc_core.ilc import kernels

    log, u, body, sched, stage, cfg, model = tuning_qps[0]
    kp = knots.build_knot_problem(log, u, body, sched, stage, cfg, model)
    ref = knot_solve.solve_knot_qp(kp, cfg)
    monkeypatch.setattr(kernels, "dual_active_set", lambda S, c, tol, act, u, Lc, q, budget: (q, 1, kernels.BUDGET))
    out = knot_solve.solve_knot_qp(kp, cfg)
    assert out.solver.startswith("QR active set (knots) (the dual active set did not settle")
    assert np.abs(kp.knots(out.z) - kp.knots(ref.z)).max() < 1e-6
    monkeypatch.setattr(kernels, "qr_active_set", lambda *a: (a[10], 1, kernels.BUDGET))
    with pytest.raises(ilc.ILCError, match="QR active set did not settle"):
        knot_solve.solve_knot_qp(kp, cfg)
