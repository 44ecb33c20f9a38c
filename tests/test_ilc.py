"""The three-stage ILC (Issue 4): SRB model, lifted G, QP, constraint checks, runs, skills."""

import json
import shutil
import warnings

import numpy as np
import pytest

from jumpilc_core import ilc, sim, srb, to, trial

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.fixture(scope="module")
def ref_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "fwd60.npz"
    to.reference(0.6, 0.0, out=path)
    return path


@pytest.fixture(scope="module")
def first_trial(ref_path):
    start = ilc.Start.from_reference(ref_path)
    plant = sim.Plant(ilc.plant_for(ilc.Target(0.6), mode="planar"))
    log = sim.run_trial(plant, start.command, 1.1)
    return start, log


def test_lifted_matrix_by_recursion_equals_its_definition():
    rng = np.random.default_rng(0)
    n_c, n = 7, 12
    B = rng.normal(size=(n_c, 6, 4))
    A = srb.state_matrix(0.001)
    rows = [3, 7, 12]
    G = srb.lifted_matrix(B, rows)
    for gi, t in zip(G, rows):
        want = np.zeros((6, 4 * n_c))
        for j in range(min(t, n_c)):
            want[:, 4 * j:4 * j + 4] = np.linalg.matrix_power(A, t - 1 - j) @ B[j]
        np.testing.assert_allclose(gi, want, atol=1e-12)
    # and G reproduces the model's forward simulation
    du = rng.normal(size=(n_c, 4))
    dx = srb.predict_state_change(B, du, n)
    np.testing.assert_allclose(G[-1] @ du.ravel(), dx[n], atol=1e-12)


def test_srb_input_matrix_physics(first_trial):
    start, log = first_trial
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    assert model.mass == pytest.approx(13.741, abs=1e-6)
    B = srb.input_matrices(log, 600, model)
    assert B[0, 4, 1] == pytest.approx(0.001 / model.mass)
    # the rear foot is behind the CoM: pushing it up pitches the nose down (positive pitch rate)
    assert B[0, 5, 3] > 0 and B[0, 5, 1] < 0
    feet = srb.foot_positions(log)
    # feet are on the ground at the start, under the hips
    assert feet[0, :, 1] == pytest.approx([0.02, 0.02], abs=0.005)


def test_sparse_lifted_qp_equals_the_papers_condensed_qp(first_trial):
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    body = start.target_state(ilc.Target(0.6))
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    cfg = ilc.ILCConfig()
    for stage in (3, 2):
        u_sparse, _ = ilc.ilc_update(log, u, body, sched, stage, cfg, model)
        u_dense = ilc.condensed_update(log, u, body, sched, stage, cfg, model)
        assert np.abs(u_sparse - u_dense).max() < 1e-3 * np.abs(u_dense - u).max() + 1e-6


def test_osqp_and_clarabel_agree_and_constraints_hold(first_trial):
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    body = start.target_state(ilc.Target(0.6))
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    u_c, rep_c = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(solver="clarabel"), model)
    u_o, rep_o = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(solver="osqp"), model)
    change = np.abs(u_c - u).max()
    assert change > 0.01
    assert np.abs(u_c - u_o).max() < 1e-2 * change
    for rep in (rep_c, rep_o):
        assert max(rep["checks"].values()) <= 1e-6
    mask = sched.stance_mask()
    assert np.all(u_c[~mask] == 0)  # swing legs and flight: no force
    cfg = ilc.ILCConfig()
    assert np.all(u_c[:, 1][mask[:, 1]] >= cfg.f_min - 1e-6) and np.all(u_c[:, 3] >= cfg.f_min - 1e-6)
    assert np.all(np.abs(u_c[:, 2]) <= cfg.mu * u_c[:, 3] + 1e-6)


def test_checker_catches_violations_and_errors_are_clear(first_trial):
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    cfg = ilc.ILCConfig()
    u = start.command.u[: sched.n_c].copy()
    c0 = ilc.check_force_profile(u, log, sched, cfg)
    assert c0["swing_zero"] == 0 and c0["normal_force"] == 0 and c0["friction"] <= 1e-6  # the TO's f_d
    bad = u.copy()
    bad[100, 2] = 2 * bad[100, 3]  # outside the friction cone
    bad[500, 0] = 10.0  # front leg in swing
    bad[450, 3] = 5000.0  # far above f_max and the motors
    c = ilc.check_force_profile(bad, log, sched, cfg)
    assert c["friction"] > 1 and c["swing_zero"] == 10.0 and c["normal_force"] > 1000 and c["torque"] > 1
    body = start.target_state(ilc.Target(0.6))
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    with pytest.raises(ilc.ILCError, match="trial 4.*normal-force"):
        ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(f_min=600.0, f_max=500.0), model, trial_index=4)
    with pytest.raises(ilc.ILCError, match="trial 5"):
        ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(f_min=450.0), model, trial_index=5)


def test_stage_schedule():
    cfg = ilc.ILCConfig()
    assert [cfg.stage(k) for k in range(1, 13)] == [1] * 5 + [2] * 5 + [3] * 2
    assert ilc.ILCConfig(stages="goal").stage(1) == 3
    assert ilc.ILCConfig(stages="whole").stage(7) == 0
    s = ilc.Schedule(400, 600, 1000)
    assert s.window(1)[[0, -1]].tolist() == [1, 600]
    assert s.window(2)[[0, -1]].tolist() == [400, 1000]
    assert s.window(3).tolist() == [1000]


def _run(start, out, k):
    return ilc.learn(start, ilc.Target(0.6), out, ilc.plant_for(ilc.Target(0.6), mode="planar"),
                     max_trials=k, duration=1.1)


def test_run_folder_resumes_with_identical_results(ref_path, tmp_path):
    start = ilc.Start.from_reference(ref_path)
    full = _run(start, tmp_path / "full", 3)
    part = tmp_path / "part"
    _run(start, part, 2)  # a run killed after trial 2 ...
    (part / "trials" / "trial_002.npz").unlink()  # ... and before trial 2's log landed
    resumed = _run(start, part, 3)
    assert json.dumps(full["trials"], sort_keys=True, default=str) == \
        json.dumps([{**r, "qp_solve_s": full["trials"][i]["qp_solve_s"]} for i, r in enumerate(resumed["trials"])],
                   sort_keys=True, default=str)
    for k in (1, 2, 3):
        np.testing.assert_array_equal(np.load(tmp_path / "full" / "forces" / f"u_{k:03d}.npy"),
                                      np.load(part / "forces" / f"u_{k:03d}.npy"))
        a = trial.TrialLog.load(tmp_path / "full" / "trials" / f"trial_{k:03d}.npz")
        b = trial.TrialLog.load(part / "trials" / f"trial_{k:03d}.npz")
        np.testing.assert_array_equal(a.body_state(), b.body_state())
    summary = json.loads((part / "summary.json").read_text())
    row = summary["trials"][0]
    for key in ("k", "stage", "e_x_cm", "e_z_cm", "e_theta_deg", "landing_pitch_deg", "bad_landing", "crashed",
                "qp_solve_s", "max_abs_torque_nm", "max_abs_voltage_v", "max_friction_ratio"):
        assert key in row
    assert {"reached_at_trial", "target", "method"} <= set(summary)
    # a different configuration in the same folder is refused
    with pytest.raises(ilc.ILCError, match="different configuration"):
        ilc.learn(start, ilc.Target(0.5), part, ilc.plant_for(ilc.Target(0.6), mode="planar"), max_trials=3,
                  duration=1.1)


def test_skill_export_and_transfer_uses_goal_stage(ref_path, tmp_path):
    start = ilc.Start.from_reference(ref_path)
    run = tmp_path / "run"
    _run(start, run, 2)
    skill = ilc.export_skill(run, tmp_path / "fwd60_skill.npz")
    s = ilc.Start.from_skill(skill)
    np.testing.assert_array_equal(s.command.q_ref, start.command.q_ref)  # the simple jump's joint reference
    np.testing.assert_array_equal(s.command.u, np.load(run / "forces" / "u_002.npy"))
    body = s.target_state(ilc.Target(0.7, 0.1))
    assert body[-1, 0] == pytest.approx(s.body_ref[-1, 0] + 0.1)
    assert body[-1, 1] == pytest.approx(s.body_ref[-1, 1] + 0.1)
    out = ilc.learn(s, ilc.Target(0.65), tmp_path / "transfer", ilc.plant_for(ilc.Target(0.65), mode="planar"),
                    cfg=ilc.ILCConfig(stages="goal"), max_trials=2, duration=1.1)
    assert [r["stage"] for r in out["trials"]] == [3, 3]
    shutil.rmtree(tmp_path / "transfer")


def test_box_target_gets_a_box_under_the_landing():
    pc = ilc.plant_for(ilc.Target(0.5, 0.2))
    assert len(pc.boxes) == 1 and pc.boxes[0].height == pytest.approx(0.2)
    assert pc.boxes[0].front_x < 0.5 - 0.18  # in front of the rear feet's landing point
