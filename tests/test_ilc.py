"""The three-stage ILC (Issue 4): SRB model, lifted G, QP, constraint checks, runs, skills."""

import dataclasses
import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from jumpilc_core import ilc, sim, to
from jumpilc_core.io import trial_log
from jumpilc_core.model import robot
from jumpilc_core.model import legs, srb, world

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.fixture(scope="module")
def ref_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "fwd60.npz"
    to.reference(0.6, 0.0, out=path)
    return path


@pytest.fixture(scope="module")
def first_trial(ref_path):
    start = ilc.Start.from_reference(ref_path)
    plant = sim.Plant(sim.plant_for(ilc.Target(0.6), mode="planar"))
    log = sim.run_trial(plant, start.command, 1.1)
    return start, log


def update_inputs(first_trial, target: ilc.Target = ilc.Target(0.6)):
    """What an update after the first trial needs: (start, log, schedule, body target, SRB model, a copy of u_k)."""
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    return (start, log, sched, start.target_state(target), srb.SRBParams.from_robot(start.command.q_ref[0]),
            start.command.u[: sched.n_c].copy())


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
    start, log, sched, body, model, u = update_inputs(first_trial)
    cfg = ilc.ILCConfig().paper_literal()  # the paper's QP, without our additions
    for stage in (2,):  # its window has stance and flight instants (the dense solve takes about 5 s per stage)
        u_sparse, _ = ilc.ilc_update(log, u, body, sched, stage, cfg, model)
        u_dense = ilc.condensed_update(log, u, body, sched, stage, cfg, model)
        assert np.abs(u_sparse - u_dense).max() < 1e-3 * np.abs(u_dense - u).max() + 1e-6


def test_piqp_and_clarabel_agree_on_the_default_qp(first_trial):
    """The default solver (PIQP) and the one used before issue 14 (Clarabel) give the same update: the same
    optimum (objectives within 1e-6 relative, PIQP's not above Clarabel's) and forces within 5 % of the change.

    With Q^u = 1e-8 (the 2026-12-18 retune) the cost is flat along some force directions: in Stage II
    Clarabel stops 1.5e-7 (relative) above PIQP's objective with forces 1.2 N (1.8 % of the 66 N change)
    away; with 3e-8 it was 0.3 N. The objective is what both solvers certify, so it is what is compared."""
    from jumpilc_core import ilc
    from jumpilc_core.ilc import solve

    start, log, sched, body, model, u = update_inputs(first_trial)
    for stage in (1, 2, 3):
        u_p, rep_p = ilc.ilc_update(log, u, body, sched, stage, ilc.ILCConfig(formulation="1ms"), model)
        u_c, rep_c = ilc.ilc_update(log, u, body, sched, stage, ilc.ILCConfig(formulation="1ms", solver="clarabel"), model)
        assert rep_p["solver"] == "piqp" and rep_p["qp_status"] == "solved" and max(rep_p["checks"].values()) <= 1e-6
        assert np.abs(u_p - u_c).max() < 5e-2 * np.abs(u_c - u).max()
        pb = ilc.build_problem(log, u, body, sched, stage, ilc.ILCConfig(formulation="1ms"), model)
        obj = {}
        for name in ("piqp", "clarabel"):
            att = solve.call_solver(name, pb, pb.h)
            assert att.result == "solved", name
            obj[name] = 0.5 * att.x @ (pb.P @ att.x) + pb.q @ att.x
        assert abs(obj["piqp"] - obj["clarabel"]) <= 1e-6 * abs(obj["clarabel"])
        assert obj["piqp"] <= obj["clarabel"] + 1e-8 * abs(obj["clarabel"])  # (3e-9 worse at Q^u 3e-6)


def test_osqp_and_clarabel_agree_and_constraints_hold(first_trial):
    start, log, sched, body, model, u = update_inputs(first_trial)
    # OSQP does not reach 1e-6 within 2e5 iterations once the leg-workspace rows are in (about 2e3
    # state rows); the cross-check is on the QP without them, Clarabel alone solves the default one
    nows = dict(reach_margin=None, knee_margin=None)
    u_c, rep_c = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(solver="clarabel", **nows), model)
    u_o, rep_o = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(solver="osqp", **nows), model)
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
    cfg = ilc.ILCConfig(stage1_trials=5, stage2_trials=5)  # the paper's
    assert [cfg.stage(k) for k in range(1, 13)] == [1] * 5 + [2] * 5 + [3] * 2 and cfg.stage_bounds() == (5, 10)
    short = ilc.ILCConfig(stage1_trials=1, stage2_trials=2)
    assert [short.stage(k) for k in range(1, 6)] == [1, 2, 2, 3, 3] and short.stage_bounds() == (1, 3)
    assert ilc.ILCConfig(stage1_trials=1, stage2_trials=2).paper_literal().stage_bounds() == (5, 10)
    assert ilc.ILCConfig(stages="goal").stage_bounds() == ()
    assert ilc.ILCConfig(stages="goal").stage(1) == 3
    assert ilc.ILCConfig(stages="whole").stage(7) == 0
    s = ilc.Schedule(400, 600, 1000)
    assert s.window(1)[[0, -1]].tolist() == [1, 600]
    assert s.window(2)[[0, -1]].tolist() == [400, 1000]
    assert s.window(3).tolist() == [1000]


def _run(start, out, k):
    return sim.learn(start, ilc.Target(0.6), out, sim.plant_for(ilc.Target(0.6), mode="planar"),
                     max_trials=k, duration=1.1, stop_when_reached=False)


def test_run_folder_resumes_with_identical_results(ref_path, tmp_path):
    start = ilc.Start.from_reference(ref_path)
    full = _run(start, tmp_path / "full", 3)
    part = tmp_path / "part"
    _run(start, part, 2)  # a run killed after trial 2 ...
    (part / "trials" / "trial_002.npz").unlink()  # ... and before trial 2's log landed
    (part / "commands" / "trial_001.npz").unlink()  # a start killed between forces/u_001.npy and its npz
    resumed = _run(start, part, 3)
    assert json.dumps(full["trials"], sort_keys=True, default=str) == \
        json.dumps([{**r, "qp_solve_s": full["trials"][i]["qp_solve_s"]} for i, r in enumerate(resumed["trials"])],
                   sort_keys=True, default=str)
    for k in (1, 2, 3):
        np.testing.assert_array_equal(np.load(tmp_path / "full" / "forces" / f"u_{k:03d}.npy"),
                                      np.load(part / "forces" / f"u_{k:03d}.npy"))
        a = trial_log.TrialLog.load(tmp_path / "full" / "trials" / f"trial_{k:03d}.npz")
        b = trial_log.TrialLog.load(part / "trials" / f"trial_{k:03d}.npz")
        np.testing.assert_array_equal(a.body_state(), b.body_state())
    summary = json.loads((part / "summary.json").read_text())
    row = summary["trials"][0]
    for key in ("k", "stage", "e_x_cm", "e_z_cm", "e_theta_deg", "landing_pitch_deg", "bad_landing", "crashed",
                "qp_solve_s", "max_abs_torque_nm", "max_abs_voltage_v", "max_friction_ratio"):
        assert key in row
    assert {"reached_at_trial", "target", "method"} <= set(summary)
    # a different configuration in the same folder is refused
    with pytest.raises(ilc.ILCError, match="different configuration"):
        sim.learn(start, ilc.Target(0.5), part, sim.plant_for(ilc.Target(0.6), mode="planar"), max_trials=3,
                  duration=1.1)


def test_skill_export_and_transfer_uses_goal_stage(ref_path, tmp_path):
    start = ilc.Start.from_reference(ref_path)
    run = tmp_path / "run"
    _run(start, run, 2)
    skill = ilc.export_skill(run, tmp_path / "fwd60_skill.npz")
    s = ilc.Start.from_skill(skill)
    executed = ilc.load_command(run, 2)  # the simple jump's learned joint reference and forces
    np.testing.assert_array_equal(s.command.q_ref, executed.q_ref)
    np.testing.assert_array_equal(s.command.u, np.load(run / "forces" / "u_002.npy"))
    # trial 2's joint reference is trial 1's moved by the joint-reference change of the first update
    sched = ilc.Schedule.of(start.command)
    log1 = trial_log.TrialLog.load(run / "trials" / "trial_001.npz")
    du = np.load(run / "forces" / "u_002.npy") - np.load(run / "forces" / "u_001.npy")
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    dq = ilc.joint_reference_change(log1, du, sched, model, blend_s=ilc.ILCConfig().follow_blend_s)
    assert np.abs(dq).max() > 1e-3  # the update moved the stance legs' reference by more than a milliradian
    # ... and held within the joint ranges (the rear calf's reference sits at its -0.916 rad stop at take-off)
    from jumpilc_core.ilc.update import within_joint_range

    expected, held = within_joint_range(start.command.with_joint_offset(dq), start.command)
    np.testing.assert_allclose(executed.q_ref, expected.q_ref, atol=1e-12)
    assert held < 40  # a few samples at the stop, and where our TO's rear calf already runs at its 21 rad/s limit
    old = np.stack([np.interp(executed.t_ref, start.command.t_ref, start.command.q_ref[:, j]) for j in range(4)], 1)
    rate, old_rate = (np.abs(np.diff(r, axis=0)) / 1e-3 for r in (executed.q_ref, old))
    p = robot.RobotParams.default()
    assert (rate <= np.maximum(p.per_sagittal(p.joint_speed_limit), old_rate) + 1e-6).all()
    body = s.target_state(ilc.Target(0.7, 0.1))
    assert body[-1, 0] == pytest.approx(s.body_ref[-1, 0] + 0.1)
    assert body[-1, 1] == pytest.approx(s.body_ref[-1, 1] + 0.1)
    out = sim.learn(s, ilc.Target(0.65), tmp_path / "transfer", sim.plant_for(ilc.Target(0.65), mode="planar"),
                    cfg=ilc.ILCConfig(stages="goal"), max_trials=2, duration=1.1)
    assert [r["stage"] for r in out["trials"]] == [3, 3]
    shutil.rmtree(tmp_path / "transfer")


def test_box_target_gets_a_box_under_the_landing():
    pc = sim.plant_for(ilc.Target(0.5, 0.2))
    assert len(pc.boxes) == 1 and pc.boxes[0].height == pytest.approx(0.2)
    assert pc.boxes[0].front_x < 0.5 - 0.18  # in front of the rear feet's landing point


def test_leg_inverse_kinematics_inverts_the_forward_map_and_clamps_to_reach():

    g = legs.leg_geometry()
    rng = np.random.default_rng(1)
    q1 = rng.uniform(-0.5, 1.5, 200)
    q2 = rng.uniform(g.calf_range[0] + 0.05, g.calf_range[1] - 0.05, 200)
    for pair in ("front", "rear"):
        a1, a2 = g.inverse(pair, *g.foot(pair, q1, q2))
        np.testing.assert_allclose(a1, q1, atol=1e-9)
        np.testing.assert_allclose(a2, q2, atol=1e-9)
    # a foot beyond reach: the leg points at it, as extended as the calf limit allows
    bx, bz = g.hip_x["rear"] + 0.0, g.hip_z["rear"] - 1.0
    a1, a2 = g.inverse("rear", bx, bz)
    assert a2 == pytest.approx(g.calf_range[1])
    fx, fz = g.foot("rear", a1, a2)
    assert np.arctan2(fx - g.hip_x["rear"], g.hip_z["rear"] - fz) == pytest.approx(0.0, abs=1e-9)


def test_joint_offset_resamples_the_reference_to_1ms(first_trial):
    start, _ = first_trial
    cmd = start.command
    assert cmd.with_joint_offset(np.zeros((50, 4))) is cmd
    dq = np.zeros((700, 4))
    dq[:, 3] = 0.1 * np.sin(np.arange(700) / 100.0)
    moved = cmd.with_joint_offset(dq)
    t = moved.t_ref
    assert t[1] - t[0] == pytest.approx(cmd.u_dt)
    i = 250
    assert moved.q_ref[i, 3] == pytest.approx(np.interp(t[i], cmd.t_ref, cmd.q_ref[:, 3]) + dq[i, 3], abs=1e-12)
    assert moved.qd_ref[i, 3] - np.interp(t[i], cmd.t_ref, cmd.qd_ref[:, 3]) == pytest.approx(
        0.1 * np.cos(2.5) / 0.1, rel=1e-3)
    assert moved.q_ref[800, 3] == pytest.approx(np.interp(t[800], cmd.t_ref, cmd.q_ref[:, 3]))  # zero after


def test_joint_reference_change_keeps_the_stance_feet_where_they_were(first_trial):
    """Legs moved by Delta q put the predicted body over the measured feet (leg kinematics, 1e-6 m)."""

    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    du = np.zeros((sched.n_c, 4))
    assert np.abs(ilc.joint_reference_change(log, du, sched, model)).max() < 1e-12
    du[300:600, 3] = 10.0  # more rear push
    dq = ilc.joint_reference_change(log, du, sched, model)
    dx = srb.predict_state_change(srb.input_matrices(log, sched.n_c, model), du, sched.n_c)
    assert dx[599, 1] > 0.002 and np.abs(dq[:300]).max() < 1e-12  # the body rises; nothing before the change
    g = legs.leg_geometry()
    feet = srb.foot_positions(log)
    q = log.sagittal_q()
    for t in (350, 450, 550):
        th = log.pitch[t] + dx[t, 2]
        c, s = np.cos(th), np.sin(th)
        R = np.array([[c, s], [-s, c]])  # world <- trunk (pitch nose-down positive)
        c0, s0 = np.cos(log.pitch[t]), np.sin(log.pitch[t])
        R0 = np.array([[c0, s0], [-s0, c0]])
        com_b = R0.T @ np.array([log.x[t] - log.base_pos[t, 0], log.z[t] - log.base_pos[t, 2]])
        origin = np.array([log.x[t] + dx[t, 0], log.z[t] + dx[t, 1]]) - R @ com_b
        foot = origin + R @ np.array(g.foot("rear", q[t, 2] + dq[t, 2], q[t, 3] + dq[t, 3]))
        np.testing.assert_allclose(foot, feet[t, 1], atol=1e-6)
    assert np.all(np.abs(dq[sched.n_c + 59]) <= np.abs(dq[sched.n_c - 1]) / 30)  # faded out after lift-off


def test_reach_limits_hold_for_the_predicted_stance_motion(first_trial):
    # far: the QP would like to push the legs beyond reach (1 m: at 0.8 m, since the 20 ms swing lead, trial 1 lands
    # closer to it and the update stays 1.9 mm inside reach)
    start, log, sched, body, model, u = update_inputs(first_trial, ilc.Target(1.0))
    cfg = ilc.ILCConfig(stance_trust=0.0)  # no trust region: only the reach rows hold the legs back
    rows = ilc.reach_constraints(log, sched, cfg.reach_margin)
    t, c, r = rows.t, rows.c, rows.r
    assert len(t) == sched.n_dc - 1 + sched.n_c - 1
    u_next, _ = ilc.ilc_update(log, u, body, sched, 3, cfg, model)
    dx = srb.predict_state_change(srb.input_matrices(log, sched.n_c, model), u_next - u, sched.n_c)
    slack = r - np.einsum("ij,ij->i", c, dx[t, :3])
    assert slack.min() > -1e-6 and slack.min() < 1e-4  # the limit holds and is active


def test_following_the_reference_makes_the_commanded_force_reach_the_ground(first_trial):
    """Physics: with the joint PD pinning the old reference, a commanded force change barely shows in
    the measured ground force; with the reference following the SRB prediction it does."""
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    plant = sim.Plant(sim.plant_for(ilc.Target(0.6), mode="planar"))
    u = start.command.u[: sched.n_c]
    du = np.zeros_like(u)
    du[400:560, 3] = 20.0
    rear = lambda lg: lg.foot_force[400:560, 2:, 2].sum(axis=1).mean()  # noqa: E731
    pinned = sim.run_trial(plant, start.command.with_u(u + du), 1.1)
    dq = ilc.joint_reference_change(log, du, sched, model)
    followed = sim.run_trial(plant, start.command.with_u(u + du).with_joint_offset(dq), 1.1)
    gain_pinned = (rear(pinned) - rear(log)) / 20.0
    gain_followed = (rear(followed) - rear(log)) / 20.0
    print(f"measured / commanded rear force change: pinned {gain_pinned:.2f}, followed {gain_followed:.2f}")
    assert gain_followed > 0.4 and gain_followed > gain_pinned + 0.3


@pytest.mark.parametrize("ground", ["hard", "soft"])
def test_forward_60_from_scratch_reaches_the_target(ref_path, tmp_path, ground):
    """Issue 4's first criterion: forward 60 cm from the TO reference, 3D plant, within 20 trials, no bad landing."""
    start = ilc.Start.from_reference(ref_path)
    g = world.Ground.hard() if ground == "hard" else world.Ground.soft()
    out = sim.learn(start, ilc.Target(0.6), tmp_path / ground, sim.plant_for(ilc.Target(0.6), ground=g),
                    max_trials=20)
    rows = out["trials"]
    print(ground, [(r["k"], round(r["e_x_cm"], 1), round(r["e_z_cm"], 1), round(r["e_theta_deg"], 1)) for r in rows])
    assert out["reached_at_trial"] is not None and out["reached_at_trial"] <= 20
    assert not any(r["bad_landing"] for r in rows)
    last = rows[-1]
    assert abs(last["e_x_cm"]) <= 1 and abs(last["e_z_cm"]) <= 2 and abs(last["e_theta_deg"]) <= 2


@pytest.fixture(scope="module")
def skill40(tmp_path_factory):
    """Forward 40 cm learned from scratch (3D, hard ground), exported as a skill."""
    d = tmp_path_factory.mktemp("skill40")
    to.reference(0.4, 0.0, out=d / "fwd40.npz")
    start = ilc.Start.from_reference(d / "fwd40.npz")
    out = sim.learn(start, ilc.Target(0.4), d / "run", sim.plant_for(ilc.Target(0.4)), max_trials=20)
    assert out["reached_at_trial"] is not None
    return ilc.export_skill(d / "run", d / "skill40.npz")


@pytest.mark.parametrize("x, z, cap", [(0.6, 0.0, 14), (0.5, 0.2, 9)])
def test_transfer_from_the_40cm_skill_reaches_the_target(skill40, tmp_path, x, z, cap):
    """Forward 60 cm and box (50, 20) cm from the learned 40 cm jump (Stage III only; by default the skill's
    correction on the target's TO reference, ilc.transfer), no bad landing (3D plant), within ``cap`` trials
    (caps from before the transfer: the counts it guarded were 12 and the paper's 9)."""
    start = ilc.Start.from_skill(skill40)
    target = ilc.Target(x, z)
    out = sim.learn(start, target, tmp_path / "run", sim.plant_for(target), cfg=ilc.ILCConfig(stages="goal"),
                    max_trials=cap)
    rows = out["trials"]
    print((x, z), [(r["k"], round(r["e_x_cm"], 1), round(r["e_z_cm"], 1), round(r["e_theta_deg"], 1)) for r in rows])
    assert out["reached_at_trial"] is not None  # learned within the cap
    assert not any(r["bad_landing"] for r in rows)
    assert all(r["stage"] == 3 for r in rows)


def test_exporting_a_skill_again_keeps_the_file_so_runs_copies_of_it_stay_valid(skill40, tmp_path, monkeypatch):
    """A rerun under a new code version re-exports the same learned jump: the file is kept byte for byte
    (it was rewritten with the new version, and the runs that had copied it then refused to resume)."""
    from jumpilc_core.io import files

    run = Path(json.loads(skill40.with_suffix(".json").read_text())["from_run"])
    first = ilc.export_skill(run, tmp_path / "again.npz").read_bytes()
    monkeypatch.setattr(files, "code_version", lambda: "0.0.0+another")
    assert ilc.export_skill(run, tmp_path / "again.npz").read_bytes() == first


def test_a_skill_carries_its_last_trial_and_trial_1_is_already_an_update_from_it(skill40, tmp_path):
    """Issue 15's skill prior: the skill file holds its last trial's log; with ``skill_prior`` (default) the
    update from that trial (the learner's trial 0) makes command 1, recorded as update "0"; without it,
    trial 1 is the simple jump's own profile, which falls well short of a 60 cm target."""
    import json

    start = ilc.Start.from_skill(skill40)
    assert start.prior_log is not None and len(start.prior_log) > 0
    assert start.prior_log.meta["trial"] == json.loads(skill40.with_suffix(".json").read_text())["trial"]
    target = ilc.Target(0.6)
    first = {}
    for prior in (False, True):
        cfg = ilc.ILCConfig(stages="goal", skill_prior=prior, transfer="skill")  # the prior is the skill's own
        out = sim.learn(start, target, tmp_path / f"prior_{prior}", sim.plant_for(target), cfg=cfg, max_trials=1)
        first[prior] = out["trials"][0]["e_x_cm"]
        reports = json.loads((tmp_path / f"prior_{prior}" / "updates.json").read_text()) \
            if (tmp_path / f"prior_{prior}" / "updates.json").exists() else {}
        assert ("0" in reports) == prior
        cmd1 = ilc.load_command(tmp_path / f"prior_{prior}", 1)
        assert np.array_equal(cmd1.u, start.command.u[: cmd1.u.shape[0]]) == (not prior)
    assert reports["0"]["from"] == "skill prior" and reports["0"]["qp_status"] == "solved"
    assert first[False] < -8  # the simple jump's profile falls well short of the new target ...
    assert first[True] > first[False] + 4  # ... the update from its own last trial much less


def test_knee_clearance_linearisation_and_limit_hold(first_trial):
    """The knee rows are the first-order change of the knee height; the QP's predicted crouch keeps them."""
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    cfg = ilc.ILCConfig()
    rows = ilc.knee_constraints(log, sched, cfg.knee_margin)
    t, c, r = rows.t, rows.c, rows.r
    assert len(t) == sched.n_dc - 1 + sched.n_c - 1
    feet = srb.foot_positions(log)
    rear = t >= 1 + (sched.n_dc - 1)  # the rear pair's rows follow the front pair's
    tr = t[rear][::50]
    rng = np.random.default_rng(3)
    d = rng.normal(scale=[2e-3, 2e-3, 5e-3], size=(len(tr), 3))
    h0 = srb.knee_heights(log, tr, np.zeros((len(tr), 3)), "rear", feet[tr, 1])
    h1 = srb.knee_heights(log, tr, d, "rear", feet[tr, 1])
    np.testing.assert_allclose(h1 - h0, -np.einsum("ij,ij->i", c[rear][::50], d), rtol=0.05, atol=1e-4)
    # lowering the whole body by 1 cm lowers the knees (the feet stay put)
    assert np.all(srb.knee_heights(log, tr, np.tile([0, -0.01, 0], (len(tr), 1)), "rear", feet[tr, 1]) - h0 < -0.002)
    # ask for a much higher box: the learner wants a deeper crouch; the predicted knees stay clear
    body = start.target_state(ilc.Target(0.6, 0.3))
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    u_next, _ = ilc.ilc_update(log, u, body, sched, 3, cfg, model)
    dx = srb.predict_state_change(srb.input_matrices(log, sched.n_c, model), u_next - u, sched.n_c)
    assert (r - np.einsum("ij,ij->i", c, dx[t, :3])).min() > -1e-6


def test_knee_gradients_equal_central_differences_of_the_knee_height(first_trial):
    """The knee rows' chain-rule derivatives (srb.knee_gradients) against central differences of the knee height
    (1e-5 m, rad) at every stance instant of both pairs: equal to the differences' own error (a few 1e-9)."""
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    feet, h = srb.foot_positions(log), 1e-5
    for i, pair, end in sched.stance_legs():
        t = np.arange(1, end)
        foot = feet[t, i]
        cd = np.empty((len(t), 3))
        for j in range(3):
            e = np.zeros((len(t), 3))
            e[:, j] = h
            cd[:, j] = (srb.knee_heights(log, t, e, pair, foot) - srb.knee_heights(log, t, -e, pair, foot)) / (2 * h)
        an = srb.knee_gradients(log, t, pair, foot)
        assert np.abs(an - cd).max() < 1e-8 and np.abs(cd).max() > 0.5


def test_errors_after_an_early_touchdown_follow_the_flight():
    """The learner's error after an early touch-down is the ballistic continuation of the last airborne state."""
    n, dt = 300, 0.001
    t = np.arange(n + 50) * dt
    x0, z0, th0, vx, vz, w = 0.1, 0.3, 0.02, 1.5, 1.0, -0.5
    s = t - t[0]
    x, z, th = x0 + vx * s, z0 + vz * s - 0.5 * srb.GRAVITY * s ** 2, th0 + w * s
    td = 250  # the landing stops the body
    x[td:], z[td:], th[td:] = x[td - 1], z[td - 1], th[td - 1]
    ff = np.zeros((len(t), 4, 3))
    ff[:20, :, 2] = 30.0
    ff[td:, :, 2] = 30.0
    from jumpilc_core.model import robot

    c = np.array(robot.load_description().links["trunk"].com)
    quat = np.stack([np.cos(th / 2), 0 * th, np.sin(th / 2), 0 * th], axis=1)
    R = trial_log.quat_to_matrix(quat)
    rc = R @ c
    base = np.stack([x, 0 * x, z], axis=1) - rc
    flying = (np.arange(len(t)) < td)[:, None]
    omega = flying * np.array([0.0, w, 0.0])
    v_com = flying * np.stack([vx + 0 * s, 0 * s, vz - srb.GRAVITY * s], axis=1)
    vel = v_com - np.cross(omega, rc)  # trunk-origin velocity whose CoM velocity is v_com
    log = trial_log.TrialLog.from_rows(t, base, quat, vel, omega, np.zeros((len(t), 12)), np.zeros((len(t), 12)), ff)
    assert log.touchdown_t == pytest.approx(t[td])
    ref = np.zeros((n + 1, 6))
    raw = ilc.body_errors(log, ref, n)
    e = ilc.learning_errors(log, ref, n)
    np.testing.assert_allclose(e[:td], raw[:td])  # unchanged before touch-down
    s_n = t[n] - t[0]
    want = [x0 + vx * s_n - log.x[0], z0 + vz * s_n - 0.5 * srb.GRAVITY * s_n ** 2, th0 + w * s_n]
    np.testing.assert_allclose(-e[n, :3], want, atol=2e-3)  # the flight continued to t = N
    assert abs(raw[n, 0] + want[0]) > 0.05  # while the measured body had stopped
    np.testing.assert_allclose(ilc.learning_errors(log, ref, n, ballistic=False), raw)
    np.testing.assert_allclose(ilc.learning_errors(log, ref, td - 10), raw[: td - 9])  # landing after N: as measured


def test_moved_target_gets_the_matching_flight_velocity(ref_path):
    """Delta v = Delta p / T_flight: a ballistic flight of the scheduled length then ends displaced by Delta p."""
    start = ilc.Start.from_reference(ref_path)
    sched = ilc.Schedule.of(start.command)
    tf = (sched.n - sched.n_c) * sched.dt
    body = start.target_state(ilc.Target(0.7, 0.1, np.deg2rad(3.0)))
    d = body[-1] - start.body_ref[-1]
    np.testing.assert_allclose(d[:3], [0.1, 0.1, np.deg2rad(3.0) - start.body_ref[-1, 2]], atol=1e-12)
    np.testing.assert_allclose(d[3:] * tf, d[:3], atol=1e-12)
    np.testing.assert_array_equal(start.target_state(ilc.Target(0.6, 0.0, start.body_ref[-1, 2])), start.body_ref)


def test_band_that_the_measured_speeds_leave_empty_is_relaxed_not_failed(first_trial):
    """If trial k's joint speeds put u_k outside a motor's voltage band (near lift-off), the update keeps
    those motors no further outside than u_k, reports it, and checks the rest strictly."""
    import dataclasses

    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    qd = log.qd.copy()
    qd[sched.n_c - 30: sched.n_c, [8, 11]] += 30.0  # rear calves far faster than the motors allow
    fast = dataclasses.replace(log, qd=qd)
    cfg = ilc.ILCConfig()
    assert ilc.check_force_profile(u, fast, sched, cfg)["voltage"] > 1.0  # u_k itself is outside
    body = start.target_state(ilc.Target(0.6))
    u_next, rep = ilc.ilc_update(fast, u, body, sched, 3, cfg, model, trial_index=3)
    assert rep["band_rows_relaxed"] > 0 and max(rep["checks"].values()) <= 1e-6
    assert ilc.check_force_profile(u_next, fast, sched, cfg, u_relax=u)["voltage"] <= 1e-6
    v_next = ilc.check_force_profile(u_next, fast, sched, cfg)["voltage"]
    assert 0 < v_next <= ilc.check_force_profile(u, fast, sched, cfg)["voltage"] + 1e-6


def test_workspace_rows_that_trial_ks_stance_breaks_are_relaxed_not_failed(first_trial):
    """Issue 15, thirteenth session: a plant whose legs are not the model's can stand beyond the model's reach in
    trial k (the paper gap's 2 kg payload: 60 reach and 103 knee rows broken at z = 0, the QP infeasible whatever it
    asks). Those rows may get no worse than trial k's (reported), and the check bounds them by trial k's own
    distance, which it re-derives; without that allowance the same solution fails it."""
    import dataclasses

    from jumpilc_core import ilc
    from jumpilc_core.ilc import check

    start, log, sched, body, model, u = update_inputs(first_trial)
    q = log.q.copy()
    q[1:40, [8, 11]] = -0.5  # rear calves measured beyond their stop: hip-to-foot past the model's reach
    bent = dataclasses.replace(log, q=q)
    cfg = ilc.ILCConfig()
    broken = int((ilc.reach_constraints(bent, sched, cfg.reach_margin).r < 0).sum())
    assert broken > 0
    with pytest.raises(ilc.ILCError, match="QP failed"):
        ilc.ilc_update(bent, u, body, sched, 3, dataclasses.replace(cfg, relax_workspace=False), model, trial_index=1)
    u_next, rep = ilc.ilc_update(bent, u, body, sched, 3, cfg, model, trial_index=1)
    assert rep["workspace_rows_relaxed"] >= broken and "workspace relaxed" in rep["qp_status"]
    assert max(rep["checks"].values()) <= 1e-6
    pb = ilc.build_problem(bent, u, body, sched, 3, cfg, model)
    dx = check.srb_prediction(bent, u_next - u, sched, model)
    assert check.reach_violation(pb, bent, dx, cfg.reach_margin, relaxed=True) <= 1e-6
    assert check.reach_violation(pb, bent, dx, cfg.reach_margin) > 1e-3  # trial k's own excess, cm


def test_a_stalled_solver_falls_back_and_an_almost_solved_iterate_must_pass_the_checks(first_trial, monkeypatch):
    """Both solvers stalling: PIQP's last iterate (at its budget) is used only if the independent checks pass."""
    from jumpilc_core.ilc import solve

    start, log, sched, body, model, u = update_inputs(first_trial)
    real = solve.call_solver
    calls = []

    def stalled(solver, pb, h):
        calls.append(solver)
        if solver != "piqp":
            return solve.Attempt(None, "failed", 60)  # not found, no iterate
        att = real(solver, pb, h)
        return solve.Attempt(att.x * scale, "stalled", 60)  # pretend it stopped at its budget

    monkeypatch.setattr(solve, "call_solver", stalled)
    scale = 1.0
    u1, rep = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model, trial_index=2)
    assert calls[0] == "piqp" and calls[-1] == "clarabel" and rep["solver"] == "piqp (almost solved)"
    assert "almost solved, fully checked" in rep["qp_status"] and rep["qp_iterations"][-1] == 60
    assert {"srb_dynamics", "leg_reach", "knee_clearance", "row_coverage"} <= set(rep["checks"])
    assert max(rep["checks"].values()) <= 1e-6
    calls.clear()
    scale = 50.0  # an iterate far from feasible
    with pytest.raises(ilc.ILCError, match="trial 2: the QP solution .*almost solved.* violates"):
        ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model, trial_index=2)


def test_a_stalled_solve_stops_at_its_iteration_budget_and_the_fallback_solves(first_trial, monkeypatch):
    """Issue 14: no minute-long solves. A budget too small to converge is detected as a stall (PIQP's own
    max-iterations status), the fallback solver solves, and the status says so."""
    from jumpilc_core.ilc import solve

    start, log, sched, body, model, u = update_inputs(first_trial)
    pb = ilc.build_problem(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model)
    assert solve.call_solver("piqp", pb, pb.h).result == "solved"
    monkeypatch.setitem(solve.PIQP_SETTINGS, "max_iter", 3)
    att = solve.call_solver("piqp", pb, pb.h)
    assert att.result == "stalled" and att.iterations == 3
    u_next, rep = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model)
    # (with the band relaxed first where u_k is outside it: a second PIQP call, stalled too)
    assert rep["qp_status"].endswith("solved by the other solver") and rep["solver"] == "clarabel"
    assert set(rep["qp_iterations"][:-1]) == {3} and len(rep["qp_iterations"]) in (2, 3)
    assert max(rep["checks"].values()) <= 1e-6
    with pytest.raises(ilc.ILCError, match="unknown QP solver 'gurobi'"):
        solve.call_solver("gurobi", pb, pb.h)


def test_the_full_check_refuses_a_reach_or_knee_violation_the_old_partial_check_accepted(first_trial, monkeypatch):
    """Fix 1 of issue 13: an "almost solved" iterate that keeps forces, torques and voltages but moves the legs
    beyond their reach (and the knees towards the ground) passed the old force-only check; the full check refuses it."""
    from jumpilc_core import ilc
    from jumpilc_core.ilc import check, solve

    # far and high: the legs would like to go beyond reach
    start, log, sched, body, model, u = update_inputs(first_trial, ilc.Target(0.75, 0.3))
    free = ilc.ILCConfig(formulation="1ms", reach_margin=None, knee_margin=None, stance_trust=0.0)
    u_free, _ = ilc.ilc_update(log, u, body, sched, 3, free, model)  # the same QP without the workspace rows
    assert max(ilc.check_force_profile(u_free, log, sched, ilc.ILCConfig(formulation="1ms")).values()) <= 1e-6  # old check: fine
    problem = ilc.build_problem(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model)
    dx = check.srb_prediction(log, u_free - u, sched, model)
    z = np.r_[(u_free - u).ravel()[problem.layout.free], dx[problem.layout.chain].ravel()]  # a consistent iterate
    assert check.reach_violation(problem, log, dx, 0.003) > 1e-3 or check.knee_violation(problem, log, dx, 0.005) > 1e-3

    def stalled(solver, pb, h):  # nobody converges; every solver's last iterate is this one
        return solve.Attempt(z.copy(), "stalled", 60)

    monkeypatch.setattr(solve, "call_solver", stalled)
    with pytest.raises(ilc.ILCError, match="almost solved.*violates.*(leg_reach|knee_clearance)"):
        ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model, trial_index=3)


def test_the_full_check_catches_a_broken_srb_chain_and_missing_rows(first_trial):
    """The check re-derives the SRB prediction (its own forward simulation) and the rows the schedule needs."""
    import dataclasses

    from jumpilc_core import ilc
    from jumpilc_core.ilc import check

    start, log, sched, body, model, u = update_inputs(first_trial, ilc.Target(0.62))
    cfg = ilc.ILCConfig()
    problem = ilc.build_problem(log, u, body, sched, 3, cfg, model)
    u_next, rep = ilc.ilc_update(log, u, body, sched, 3, cfg, model)
    assert max(rep["checks"].values()) <= 1e-6 and rep["qp_status"] == "solved"
    dx = check.srb_prediction(log, u_next - u, sched, model)
    np.testing.assert_allclose(dx, srb.predict_state_change(srb.input_matrices(log, sched.n_c, model), u_next - u,
                                                            sched.n_c), atol=1e-12)  # two derivations agree
    z = np.r_[(u_next - u).ravel()[problem.layout.free], dx[problem.layout.chain].ravel()]
    ok, _ = ilc.check_solution(problem, z, u, log, sched, cfg, model)
    assert max(ok.values()) <= 1e-6
    z_bad = z.copy()
    z_bad[problem.layout.nu + 6 * 100 + 1] += 1e-4  # Delta z at one instant off the model
    bad, _ = ilc.check_solution(problem, z_bad, u, log, sched, cfg, model)
    assert bad["srb_dynamics"] == pytest.approx(1e-4, rel=1e-6)
    keep = ~(problem.rows_of("leg reach") & (problem.meta["t"] == 50))  # drop a reach row
    short = dataclasses.replace(problem, G=problem.G[np.flatnonzero(keep)], h=problem.h[keep],
                                families=tuple(np.array(problem.families)[keep]),
                                meta={k: v[keep] for k, v in problem.meta.items()})
    assert check.row_coverage(short, sched, cfg) == 2  # front and rear reach rows at t = 50
    with pytest.raises(ilc.ILCError, match="no independent check"):
        ilc.check_solution(dataclasses.replace(problem, families=problem.families[:-1] + ("new family",)), z, u,
                             log, sched, cfg, model)


def test_paper_literal_turns_off_every_addition_and_does_not_quietly_relax(first_trial, monkeypatch):
    """Issue 13, fix 4: the paper's method as written has no velocity shift, no band relaxation, no fallback."""
    import dataclasses

    from jumpilc_core.ilc import config, solve

    lit = ilc.ILCConfig().paper_literal()
    assert lit.is_paper_literal and not ilc.ILCConfig().is_paper_literal and lit.qu == 1e-5
    assert all(getattr(lit, f) in (False, None, 0.0) for f in config.ADDITIONS if f not in ("transfer", "formulation", "goal_gain"))
    assert lit.goal_gain == (1.0, 1.0, 1.0)  # Stage III steps by the errors themselves
    assert lit.formulation == "1ms"  # the paper's QP is at 1 ms
    assert lit.transfer == "skill" and lit.skill_qu is None  # the skill's own command, at the paper's Q^u
    assert lit.qu_at(0.001) == 1e-5 and ilc.ILCConfig(qu=2e-6).qu_at(0.001) == 2e-6  # one Q^u convention
    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    moved = ilc.Target(0.7, 0.1)
    assert np.array_equal(start.target_state(moved, False)[-1, 3:], start.body_ref[-1, 3:])
    assert not np.array_equal(start.target_state(moved)[-1, 3:], start.body_ref[-1, 3:])
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    qd = log.qd.copy()
    qd[sched.n_c - 30: sched.n_c, [8, 11]] += 30.0  # u_k itself outside the band: only a relaxation solves it
    fast = dataclasses.replace(log, qd=qd)
    body = start.target_state(ilc.Target(0.6))
    with pytest.raises(ilc.ILCError, match="no fallback, the run stops"):
        ilc.ilc_update(fast, u, body, sched, 3, lit, model, trial_index=3)
    _, rep = ilc.ilc_update(fast, u, body, sched, 3, ilc.ILCConfig(), model, trial_index=3)
    assert rep["qp_status"].startswith("band relaxed:")
    calls = []
    real = solve.call_solver

    def stall(solver, pb, h):
        calls.append(solver)
        return solve.Attempt(real(solver, pb, h).x, "stalled", 60)

    monkeypatch.setattr(solve, "call_solver", stall)
    with pytest.raises(ilc.ILCError, match="failed with piqp \\(infeasible"):
        ilc.ilc_update(log, u, body, sched, 3, lit, model, trial_index=4)
    assert calls == ["piqp"]  # no relaxation, no other solver, no almost-solved iterate


def test_a_failed_update_ends_the_run_and_the_summary_says_why(ref_path, tmp_path):
    """The run stops at the update it cannot make; summary.json records it; rerunning resumes to the same stop."""
    start = ilc.Start.from_reference(ref_path)
    cfg = ilc.ILCConfig(f_min=450.0).paper_literal()  # no profile keeps every stance force above 450 N
    s = sim.learn(start, ilc.Target(0.6), tmp_path / "run", sim.plant_for(ilc.Target(0.6), mode="planar"), cfg,
                  max_trials=3, duration=1.1)
    assert len(s["trials"]) == 1 and s["stopped"]["after_trial"] == 1 and "QP failed" in s["stopped"]["reason"]
    assert s["qp_status_counts"] == {"failed": 1} and s["paper_literal"]
    again = sim.learn(start, ilc.Target(0.6), tmp_path / "run", sim.plant_for(ilc.Target(0.6), mode="planar"), cfg,
                      max_trials=3, duration=1.1)
    assert again["stopped"] == s["stopped"]


def test_knee_rows_use_the_true_knee_when_the_logged_calf_is_beyond_its_limit(first_trial):
    """The independent check found it (box (60, 30) cm from scratch, a deep crouch): the knee rows took the
    knee from the inverse kinematics clamped to the calf range, 1-2 cm from where a calf beyond its
    limit really puts it. The knee height at Delta x = 0 must be the logged posture's."""
    import dataclasses


    start, log = first_trial
    g = legs.leg_geometry()
    q = log.q.copy()
    t = np.arange(200, 220)
    q[t[:, None], [8, 11]] = g.calf_range[0] - 0.15  # both rear calves 0.15 rad beyond their most bent limit
    deep = dataclasses.replace(log, q=q)
    feet = srb.foot_positions(deep)
    h = srb.knee_heights(deep, t, np.zeros((len(t), 3)), "rear", feet[t, 1])
    sq = deep.sagittal_q()
    c, s = np.cos(deep.pitch[t]), np.sin(deep.pitch[t])
    kx, kz = g.hip_x["rear"] - g.thigh_length * np.sin(sq[t, 2]), g.hip_z["rear"] - g.thigh_length * np.cos(sq[t, 2])
    np.testing.assert_allclose(h, deep.base_pos[t, 2] - s * kx + c * kz, atol=1e-9)  # the logged knee


def test_the_update_report_counts_the_constraint_rows_its_solution_sits_on(first_trial):
    """report["active_rows"] / ["active_torque_rows"]: recounted here from the returned u_{k+1} (z rebuilt from it
    and the SRB prediction, slack h - G z); on a target far beyond the trial (0.75, 0.3) the push's torque rows bind,
    and the motors named are the ones those rows belong to."""
    from jumpilc_core.model import robot
    from jumpilc_core import ilc
    from jumpilc_core.ilc import check

    start, log, sched, body, model, u = update_inputs(first_trial, ilc.Target(0.75, 0.3))
    u_next, rep = ilc.ilc_update(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model)
    pb = ilc.build_problem(log, u, body, sched, 3, ilc.ILCConfig(formulation="1ms"), model)
    dx = check.srb_prediction(log, u_next - u, sched, model)
    z = np.r_[(u_next - u).ravel()[pb.layout.free], dx[pb.layout.chain].ravel()]
    slack = pb.h - pb.G @ z
    tight = slack <= 1e-6 * (1 + np.abs(pb.h))
    assert rep["band_rows_relaxed"] == 0  # so the solver's rhs is the problem's
    for fam in ("friction", "torque/voltage", "leg reach", "knee clearance"):
        assert rep["active_rows"][fam] == np.count_nonzero(tight & pb.rows_of(fam)), fam
    assert rep["active_rows"]["torque/voltage"] > 0
    motors = pb.meta["motor"][tight & pb.rows_of("torque/voltage")]
    assert rep["active_torque_rows"] == {robot.JOINT_NAMES[m]: int(np.count_nonzero(motors == m)) for m in set(motors)}
    assert sum(rep["active_torque_rows"].values()) == rep["active_rows"]["torque/voltage"]




def test_a_config_of_a_run_made_before_the_switches_were_removed_loads_and_one_that_used_them_is_refused():
    """The switches tried and removed (docs/decisions.md) are dropped from an old run folder's config at their off
    value; a config that had one on is refused, naming the field and the value (its run cannot be resumed)."""
    old = {**ilc.ILCConfig().to_dict(), **ilc.config.REMOVED}
    assert ilc.ILCConfig.from_dict(old) == ilc.ILCConfig()
    with pytest.raises(ValueError, match=r"clipped_hold=5\.0.*docs/decisions\.md|docs/decisions\.md.*clipped_hold=5\.0"):
        ilc.ILCConfig.from_dict({**old, "clipped_hold": 5.0})
    with pytest.raises(ValueError, match="unknown ILCConfig fields"):
        ilc.ILCConfig.from_dict({**old, "no_such_switch": 1})
    assert not set(ilc.config.REMOVED) & {f.name for f in dataclasses.fields(ilc.ILCConfig)}


def test_compiled_torque_map_equals_the_controllers_feedforward_and_knee_heights_the_circle_construction(first_trial):
    """The learner's compiled torque map against the controller's own kernel, and the compiled knee heights against
    another construction of the knee (the thigh and calf circles intersected, the measured knee's side)."""
    from jumpilc_core import control
    from jumpilc_core.ilc import constraints
    from jumpilc_core.model import robot

    start, log = first_trial
    sched = ilc.Schedule.of(start.command)
    n_c = sched.n_c
    C = constraints.torque_map(log, n_c)
    rng = np.random.default_rng(4)
    u = rng.normal(scale=50.0, size=(n_c, 4))
    desc, g = robot.load_description(), legs.leg_geometry()
    ly = np.array([desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS])
    tau = np.empty((n_c, 12))
    control.feedforward_torques(np.ascontiguousarray(log.q[:n_c]), np.ascontiguousarray(log.base_quat[:n_c]), u, ly,
                                g.thigh_length, g.calf_length, tau)
    np.testing.assert_allclose(constraints.motor_feedforward(C, u), tau, atol=1e-10)
    feet = srb.foot_positions(log)
    t = np.arange(1, n_c)
    d = rng.normal(scale=[0.01, 0.01, 0.02], size=(len(t), 3))
    h = srb.knee_heights(log, t, d, "rear", feet[t, 1])
    c0, s0 = np.cos(log.pitch[t]), np.sin(log.pitch[t])
    wx, wz = log.x[t] - log.base_pos[t, 0], log.z[t] - log.base_pos[t, 2]
    vx, vz = g.hip_x["rear"] - (c0 * wx - s0 * wz), g.hip_z["rear"] - (s0 * wx + c0 * wz)  # CoM -> hip, trunk
    c, s = np.cos(log.pitch[t] + d[:, 2]), np.sin(log.pitch[t] + d[:, 2])
    hx, hz = log.x[t] + d[:, 0] + c * vx + s * vz, log.z[t] + d[:, 1] - s * vx + c * vz
    rx, rz = feet[t, 1, 0] - hx, feet[t, 1, 1] - hz
    dist = np.hypot(rx, rz)
    a = (g.thigh_length ** 2 - g.calf_length ** 2 + dist ** 2) / (2 * dist)
    b = np.sqrt(np.maximum(g.thigh_length ** 2 - a ** 2, 0.0))
    up, down = hz + a * rz / dist + b * rx / dist, hz + a * rz / dist - b * rx / dist
    # the knee bent backwards is the intersection behind the hip-to-foot line: one of the two, the same at every instant
    side = np.abs(h - up) < np.abs(h - down)
    assert side.all() or (~side).all()
    np.testing.assert_allclose(h, np.where(side, up, down), atol=1e-9)


def test_learning_holds_at_the_target_unless_asked_to_go_on(ref_path, tmp_path):
    """Issue 41: the paper's schedule, Stage III "until the robot reaches the target": a run that goes on past the
    target repeats the command that reached it (updates.json says so) and its trials repeat; learn_at_target makes
    the update anyway (the tables' protocol before)."""
    from jumpilc_core.ilc import load_command, load_reports

    start, target = ilc.Start.from_reference(ref_path), ilc.Target(0.6)
    s = sim.learn(start, target, tmp_path / "hold", max_trials=6, stop_when_reached=False)
    k = s["reached_at_trial"]
    assert k is not None and k <= 4, s["reached_at_trial"]
    reports = load_reports(tmp_path / "hold")
    assert all("held" in reports[str(j)] and reports[str(j)]["qp_status"] is None for j in range(k, 6))
    digests = {load_command(tmp_path / "hold", j).digest() for j in range(k, 7) if j <= 6}
    assert len(digests) == 1  # command k, k + 1, ...: one command
    rows = s["trials"]
    assert all(rows[j - 1]["e_x_cm"] == rows[k - 1]["e_x_cm"] for j in range(k, 7))  # the simulator repeats
    assert sum(s["qp_status_counts"].values()) == k - 1  # the held trials made no QP update
    go = sim.learn(start, target, tmp_path / "go", max_trials=k + 1, stop_when_reached=False, learn_at_target=True)
    assert load_command(tmp_path / "go", k + 1).digest() != load_command(tmp_path / "go", k).digest()
    assert "held" not in load_reports(tmp_path / "go")[str(k)] and go["reached_at_trial"] == k


def test_the_follow_offset_is_the_smallest_rotation_between_two_postures():
    """A leg's reference may walk beyond pi while the leg's inverse kinematics answers in (-pi, pi]: the offset of
    ``joint_reference_change`` is wrapped, never a 2 pi jump (one was a 3000 rad/s reference rate, 6285 N*m of
    commanded torque on the hardware regime's box (60, 10) cm run, refused by the robot log's check)."""
    from jumpilc_core.ilc.update import _wrap

    a = np.array([0.0, 0.3, -0.3, np.pi - 1e-3, 2 * np.pi - 0.1, -2 * np.pi + 0.1, 6.293])
    w = _wrap(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(w[:4], a[:4])


def test_the_follow_offset_never_moves_a_joint_reference_beyond_its_range():
    """Issue 41, stop 51: a follow offset that walks a joint reference past the joint's URDF range is held at the range
    (its rate 0); a reference already beyond it (a lab file, within the import's margin) is not moved further out."""
    from jumpilc_core import control
    from jumpilc_core.ilc.update import within_joint_range
    from jumpilc_core.model import legs

    lo, hi = legs.sagittal_joint_limits()
    t = np.arange(0, 0.101, 0.001)
    q = np.tile(0.5 * (lo + hi), (len(t), 1))
    q[:, 1] = hi[1] - 0.01  # the front calf 0.01 rad inside its upper stop
    q[:, 3] = hi[3] + 0.02  # the rear calf already 0.02 rad beyond its stop
    before = control.JumpCommand(t_ref=t, q_ref=q, qd_ref=np.zeros_like(q), u=np.zeros((60, 4)), q_land=q[-1],
                                 t_dc=0.03, t_sc=0.03, t_fl=0.04)
    dq = np.zeros((len(t), 4))
    dq[:, 1] = 0.5  # pushes the front calf 0.49 rad past its stop
    dq[:, 3] = 0.5
    dq[:, 0] = -0.1  # well inside
    moved, held = within_joint_range(before.with_joint_offset(dq), before)
    assert held == 2 * len(t)
    assert np.allclose(moved.q_ref[:, 1], hi[1]) and np.allclose(moved.q_ref[:, 3], hi[3] + 0.02)
    assert np.allclose(moved.q_ref[:, 0], q[:, 0] - 0.1) and np.allclose(moved.qd_ref[:, 1], 0.0)
    same, none = within_joint_range(before.with_joint_offset(0.5 * dq * 0.0), before)
    assert none == 0 and same is before


def test_the_follow_offset_never_moves_a_joint_reference_faster_than_the_joint():
    """Issue 41, stop 52: an offset that flips by half a turn between two samples (the inverse kinematics' wrap) is
    slew-limited at the joint's URDF speed limit; its rate is the held reference's slope; a reference that was already
    faster keeps its own pace; nothing else moves."""
    from jumpilc_core import control
    from jumpilc_core.ilc.update import within_joint_range
    from jumpilc_core.model import legs

    lo, hi = legs.sagittal_joint_limits()
    t = np.arange(0, 0.301, 0.001)
    q = np.tile(0.5 * (lo + hi), (len(t), 1))
    q[:, 1] = np.linspace(-2.0, -2.0 + 30.0 * 0.3, len(t)).clip(-2.6, -1.0)  # the front calf at 30 rad/s, then held
    before = control.JumpCommand(t_ref=t, q_ref=q, qd_ref=np.gradient(q, t, axis=0), u=np.zeros((200, 4)),
                                 q_land=q[-1], t_dc=0.1, t_sc=0.1, t_fl=0.1)
    dq = np.zeros((len(t), 4))
    dq[100:, 2] = 2.0  # the rear thigh's reference jumps by 2 rad in 1 ms
    moved, held = within_joint_range(before.with_joint_offset(dq), before)
    p = robot.RobotParams.default()
    v = p.per_sagittal(p.joint_speed_limit)
    step = np.diff(moved.q_ref[:, 2])
    assert step.max() == pytest.approx(v[2] * 1e-3) and held > 0
    assert moved.q_ref[-1, 2] == pytest.approx(q[-1, 2] + 2.0)  # it gets there, at the joint's pace
    assert np.abs(moved.qd_ref[:, 2]).max() <= v[2] + 1e-6
    np.testing.assert_array_equal(moved.q_ref[:, [0, 1, 3]], before.with_joint_offset(dq).q_ref[:, [0, 1, 3]])
    same, none = within_joint_range(before.with_joint_offset(dq * 0.0), before)
    assert none == 0 and same is before


def test_a_skill_is_the_reached_trial_or_else_the_best_that_landed_well():
    from jumpilc_core.ilc.start import skill_trial

    tol = {"x_cm": 2.0, "z_cm": 2.0, "theta_deg": 3.0}
    row = lambda k, ex, ez, eth, bad=False: {"k": k, "e_x_cm": ex, "e_z_cm": ez, "e_theta_deg": eth,  # noqa: E731
                                             "bad_landing": bad, "crashed": False}
    rows = [row(1, -20, 5, 2), row(2, -3, 1, 1), row(3, 1, 0.5, 0.5, bad=True), row(4, -6, 0, 9), row(5, -30, 9, 40)]
    assert skill_trial({"trials": rows, "reached_at_trial": 4, "tolerances": tol}) == 4
    assert skill_trial({"trials": rows, "reached_at_trial": None, "tolerances": tol}) == 2  # 3 is closer, but fell
    assert skill_trial({"trials": rows[2:3], "reached_at_trial": None, "tolerances": tol}) == 3  # only falls: the best
    assert skill_trial({"trials": [row(1, 4, 0, 0), row(2, -4, 0, 0)], "reached_at_trial": None,
                        "tolerances": tol}) == 1  # the earliest of equals


def test_a_held_trial_in_simulation_is_the_last_trial_again_as_simulating_it_gives(ref_path, tmp_path):
    """A simulated trial is a function of its command (the plant reset at each trial): a held command's trial is the
    last log again (ilc.loop._trial_log), equal array for array to simulating that command anew."""
    start = ilc.Start.from_reference(ref_path)
    config = sim.plant_for(ilc.Target(0.6), mode="planar")
    loose = dataclasses.replace(ilc.ILCConfig(), tol_x=1.0, tol_z=1.0, tol_pitch=1.0)  # trial 1 is at the target
    s = sim.learn(start, ilc.Target(0.6), tmp_path / "run", config, cfg=loose, max_trials=3, duration=1.1,
                  stop_when_reached=False)
    assert s["reached_at_trial"] == 1
    logs = {k: trial_log.TrialLog.load(tmp_path / "run" / "trials" / f"trial_{k:03d}.npz") for k in (1, 2, 3)}
    assert logs[2].meta["replay_of_trial"] == 1 and logs[3].meta["replay_of_trial"] == 2
    assert logs[3].meta["trial"] == 3 and logs[3].meta["command"] == "trial_3"
    fresh = sim.run_trial(sim.Plant(config), ilc.load_command(tmp_path / "run", 3), 1.1)
    a, b = logs[3].to_arrays(), fresh.to_arrays()
    assert a.keys() == b.keys()
    for key in a:
        if key != "meta_json":
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert "replay_of_trial" not in logs[1].meta
