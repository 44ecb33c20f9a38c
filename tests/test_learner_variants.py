"""The two learner additions tried on the tuning set and not adopted (issue 15): safeguarded step, history sensitivity."""

import dataclasses
import warnings

import numpy as np
import pytest

from jumpilc_core import ilc, sim, to
from jumpilc_core.model import srb
from jumpilc_core.ilc import sensitivity

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.fixture(scope="module")
def first_trial(tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "fwd60.npz"
    to.reference(0.6, 0.0, out=path)
    start = ilc.Start.from_reference(path)
    log = sim.run_trial(sim.Plant(sim.plant_for(ilc.Target(0.6), mode="planar")), start.command, 1.1)
    return start, log


def test_a_shorter_step_asks_the_qp_for_that_share_of_the_errors(first_trial):
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    body, model = start.target_state(ilc.Target(0.6)), srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    cfg = ilc.ILCConfig()
    full = ilc.build_problem(log, u, body, sched, 3, cfg, model)
    half = ilc.build_problem(log, u, body, sched, 3, cfg, model, error_scale=0.5)
    np.testing.assert_allclose(half.q, 0.5 * full.q, rtol=0, atol=1e-12)  # the cost is linear in e
    assert (half.P != full.P).nnz == 0 and np.array_equal(half.errors, full.errors)  # measured errors kept
    u1, r1 = ilc.ilc_update(log, u, body, sched, 3, cfg, model)
    u2, r2 = ilc.ilc_update(log, u, body, sched, 3, cfg, model, step_scale=0.5)
    step1, step2 = np.abs(u1 - u).sum(), np.abs(u2 - u).sum()
    assert 0.3 * step1 < step2 < 0.8 * step1  # about half (the constraints are not all inactive; 0.73 at Q^u 3e-6)
    assert r2["step_scale"] == 0.5 and all(v <= cfg.check_tol for v in r2["checks"].values())
    # a per-component gain (ILCConfig.goal_gain): asking twice the x error moves the predicted x further
    _, r3 = ilc.ilc_update(log, u, body, sched, 3, cfg, model, step_scale=np.array([2.0, 1, 1, 2, 1, 1]))
    assert abs(r3["predicted_final_change"][0]) > 1.3 * abs(r1["predicted_final_change"][0])
    with pytest.raises(ValueError, match="step_scale must be positive numbers"):
        ilc.ilc_update(log, u, body, sched, 3, cfg, model, step_scale=0.0)


def test_stage_three_asks_for_the_tuned_goal_gain_and_the_papers_update_for_none():
    from jumpilc_core.ilc import loop

    cfg = ilc.ILCConfig()
    assert cfg.goal_gain == (1.0, 1.0, 1.5) and cfg.paper_literal().goal_gain == (1.0, 1.0, 1.0)
    goal = ilc.ILCConfig(stages="goal")
    b, scale, final, extra = loop._step_plan(4, {}, {}, None, None, goal)
    assert b == 4 and final is None and extra == {}
    np.testing.assert_array_equal(scale, [1.0, 1.0, 1.5, 1.0, 1.0, 1.5])  # (x, z, pitch) and their rates
    assert cfg.stage(1) == 1 and loop._step_plan(1, {}, {}, None, None, cfg)[1] == 1.0  # Stages I and II: no gain
    assert loop._step_plan(4, {}, {}, None, None, goal.paper_literal())[1] == 1.0


def test_the_safeguard_retries_a_much_worse_trial_at_half_the_step(monkeypatch):
    cfg = ilc.ILCConfig(safeguard=True, stages="goal")
    scores = {1: (False, 10.0), 2: (False, 4.0), 3: (False, 9.0), 4: (False, 5.5), 5: (True, 1.0)}
    monkeypatch.setattr(safeguard, "score", lambda log, *a: scores[log])
    logs = {j: j for j in scores}
    sched = ilc.Schedule(100, 200, 400)
    reports: dict = {}

    def step(k):
        b, s = safeguard.choose_step(k, {j: logs[j] for j in range(1, k + 1)}, reports, None, sched, cfg)
        reports[str(k)] = {"stage": cfg.stage(k), "step_from": b, "safeguard_scale": s}
        return b, s

    assert step(1) == (1, 1.0)  # the first step: from the last trial
    assert step(2) == (2, 1.0)  # better: go on from it
    assert step(3) == (2, 0.5)  # 9 > 1.5 * 4: back to trial 2, half the step
    assert step(4) == (4, 1.0)  # 5.5 <= 1.5 * 4: accepted (not the best), a full step from it
    assert step(5) == (4, 0.5)  # a bad landing after clean trials is rejected whatever its cost
    reports["4"]["safeguard_scale"] = 0.125
    assert safeguard.choose_step(5, logs, reports, None, sched, cfg) == (4, cfg.safeguard_min_scale)  # floor
    three = dataclasses.replace(cfg, stages="three")
    reports["5"] = {"stage": 1, "step_from": 4, "safeguard_scale": 0.5}
    scores[6] = (False, 99.0)
    logs[6] = 6
    assert safeguard.choose_step(6, logs, reports, None, sched, three) == (6, 1.0)  # a new stage starts afresh


def test_the_history_map_is_recovered_and_the_asked_error_is_capped():
    rng = np.random.default_rng(0)
    true = np.array([[0.3, 0.0, 0.0], [0.1, 0.9, 0.0], [0.5, 0.0, 0.4]])
    pred = rng.normal(size=(12, 3)) * 5
    m = sensitivity.estimate_map(pred, pred @ true.T, ridge=1e-9)
    np.testing.assert_allclose(m, true, atol=1e-8)
    np.testing.assert_allclose(sensitivity.estimate_map(np.zeros((0, 3)), np.zeros((0, 3)), 10.0), np.eye(3))
    d = sensitivity.estimate_map(pred, pred @ true.T, ridge=1e-9, diagonal=True)
    assert np.count_nonzero(d - np.diag(np.diag(d))) == 0
    cfg = ilc.ILCConfig(history_trials=5, history_max_gain=2.0)
    e = np.array([0.05, -0.01, 0.02])
    np.testing.assert_allclose(sensitivity.corrected_final_error(e, np.eye(3), cfg), e)  # the model: as measured
    asked = sensitivity.corrected_final_error(e, 0.1 * np.eye(3), cfg)  # ten times weaker: capped at twice
    s = sensitivity.scale_of(cfg)
    assert np.linalg.norm(s * asked) == pytest.approx(2.0 * np.linalg.norm(s * e))
    np.testing.assert_allclose(asked / np.linalg.norm(asked), e / np.linalg.norm(e))


def test_history_pairs_come_from_the_reports_and_logs_of_the_run(first_trial):
    """Pairs: the update's predicted change at N and what the next trial measured (e_j - e_{j+1})."""
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    body = start.target_state(ilc.Target(0.6))
    cfg = ilc.ILCConfig(history_trials=3)
    moved = dataclasses.replace(log, x=log.x + 0.01 * (np.arange(len(log.x)) > 0))  # trial 2: 1 cm further
    reports = {"1": {"predicted_final_change": [0.02, 0.0, 0.0, 0, 0, 0]}}
    pred, meas = sensitivity.history_pairs(2, {1: log, 2: moved}, reports, body, sched, cfg)
    s = sensitivity.scale_of(cfg)
    np.testing.assert_allclose(pred, [s * [0.02, 0.0, 0.0]])
    np.testing.assert_allclose(meas, [s * [0.01, 0.0, 0.0]], atol=1e-9)
