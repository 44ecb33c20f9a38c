"""The 1 kHz jump controller: Jacobians, force feed-forward, schedule, reference interpolation (Issue 2)."""

import dataclasses
import io

import numpy as np
import pinocchio as pin
import pytest

from jumpilc_core import control, sim
from jumpilc_core.model import robot
from jumpilc_core.model.legs import leg_geometry, sagittal_to_joints, standing_configuration

P = robot.RobotParams.default()


def test_leg_jacobian_matches_pinocchio():
    """The controller's analytic foot Jacobian (trunk frame) equals Pinocchio's, from the same URDF."""
    pm = robot.pinocchio_model()
    pd = pm.createData()
    iq, iv = robot.pinocchio_indices(pm)
    desc = robot.load_description()
    g = leg_geometry()
    rng = np.random.default_rng(7)
    J = np.empty((3, 3))
    for _ in range(20):
        q = pin.neutral(pm)
        joints = rng.uniform(-1.0, 1.0, 12)
        q[iq] = joints
        pin.computeJointJacobians(pm, pd, q)
        pin.framesForwardKinematics(pm, pd, q)
        for li, leg in enumerate(robot.LEGS):
            fid = pm.getFrameId(f"{leg}_foot")
            J6 = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)  # base at identity: world = trunk
            ly = desc.joint(f"{leg}_thigh_joint").xyz[1]
            control.leg_jacobian(*joints[3 * li:3 * li + 3], ly, g.thigh_length, g.calf_length, J)
            np.testing.assert_allclose(J, J6[:3, iv[3 * li:3 * li + 3]], atol=1e-9)


def _sensor_row(q12, quat=(1.0, 0.0, 0.0, 0.0)):
    row = np.zeros(control.SENSOR_SIZE)
    row[3:7] = quat
    row[13:25] = q12
    return row


def test_feedforward_is_minus_jacobian_transpose_times_force():
    """tau_ff = -J^T R^T (u/2) per foot: the torque that makes the foot push the robot with force u."""
    cmd = control.handset_jump()
    ctrl = control.JumpController(cmd)
    th = 0.2
    quat = (np.cos(th / 2), 0.0, np.sin(th / 2), 0.0)
    q12 = sagittal_to_joints([0.7, -1.4, 0.8, -1.5])
    out = np.zeros(control.COMMAND_SIZE)
    ctrl.compute(0.1, _sensor_row(q12, quat), out)
    k = int(round(0.1 / cmd.u_dt))
    u = cmd.u[k]
    R = pin.Quaternion(quat[0], quat[1], quat[2], quat[3]).toRotationMatrix()
    desc, g = robot.load_description(), leg_geometry()
    J = np.empty((3, 3))
    for li, leg in enumerate(robot.LEGS):
        f = np.array([u[0], 0, u[1]]) / 2 if li < 2 else np.array([u[2], 0, u[3]]) / 2
        control.leg_jacobian(*q12[3 * li:3 * li + 3], desc.joint(f"{leg}_thigh_joint").xyz[1], g.thigh_length,
                             g.calf_length, J)
        np.testing.assert_allclose(out[12 + 3 * li:15 + 3 * li], -J.T @ R.T @ f, atol=1e-12)
    np.testing.assert_allclose(out[24:36], out[0:12] + out[12:24])


def test_the_command_rows_set_points_and_gains_give_the_pd_torque_a_motor_driver_computes():
    """The LowCmd part of a command row (q_des, qd_des, Kp, Kd per motor) reproduces tau_pd at the sensed state."""
    cmd = control.handset_jump()
    ctrl = control.JumpController(cmd)
    q12 = sagittal_to_joints([0.7, -1.4, 0.8, -1.5]) + 0.01 * np.arange(12)
    row = _sensor_row(q12, (1.0, 0.0, 0.0, 0.0))
    row[25:37] = np.linspace(-2.0, 2.0, 12)  # joint speeds
    out = np.zeros(control.COMMAND_SIZE)
    for t in (0.1, 0.45, 0.7):  # all-leg stance, rear-leg stance, flight
        ctrl.compute(t, row, out)
        C = control.COMMAND_LAYOUT
        col = {k: out[a:b] for k, (a, b) in C.items()}
        np.testing.assert_allclose(col["kp"] * (col["q_des"] - q12) + col["kd"] * (col["qd_des"] - row[25:37]),
                                   col["tau_pd"], atol=1e-12)
        assert np.all(col["q_des"][0::3] == 0.0) and np.all(col["kp"] > 0)  # abduction held at 0
    assert control.COMMAND_SIZE == max(b for _, b in control.COMMAND_LAYOUT.values())


def test_feedforward_produces_the_commanded_ground_force():
    """Standing with u = the weight split front/rear, the feet push with u and PD barely works."""
    plant = sim.Plant(sim.PlantConfig(mode="3d"))
    stand = standing_configuration(0.27)
    sq = np.array([stand["hip"], stand["knee"]] * 2)
    W = plant.model.body_subtreemass[1] * 9.81
    # static split from the trunk-frame CoM x of the whole robot in this posture (Pinocchio)
    ms = robot.sagittal_model()
    sd = ms.createData()
    q = np.array([0.0, 0.27, 0.0, *sq])
    com_x = pin.centerOfMass(ms, sd, q)[0]
    g = leg_geometry()
    front = W * (com_x - g.hip_x["rear"]) / (g.hip_x["front"] - g.hip_x["rear"])
    u = np.tile([0.0, front, 0.0, W - front], (3000, 1))
    t_ref, q_ref, qd_ref = control.sagittal_reference_from_keyframes([0.0, 3.0], [sq, sq])
    cmd = control.JumpCommand(t_ref, q_ref, qd_ref, u, t_dc=3.0, t_sc=0.0, t_fl=0.0, q_land=sq)
    log = sim.run_trial(plant, cmd, 2.0)
    late = slice(1500, 2000)
    fz = log.foot_force[late, :, 2].mean(axis=0)
    assert fz[:2].sum() == pytest.approx(front, rel=0.05)
    assert fz[2:].sum() == pytest.approx(W - front, rel=0.05)
    sag = [1, 2, 4, 5, 7, 8, 10, 11]
    pd = np.abs(log.tau_pd[late][:, sag]).mean()
    ff = np.abs(log.tau_ff[late][:, sag]).mean()
    assert pd < 0.2 * ff  # what is left: the legs' own weight (measured 11 %)
    # without feed-forward the PD carries the load through a joint error
    log0 = sim.run_trial(plant, cmd.with_u(np.zeros_like(u)), 2.0)
    assert np.abs(log0.tau_pd[late][:, sag]).mean() > 0.8 * ff


def test_reference_is_interpolated_linearly_between_10ms_samples():
    t_ref = np.arange(0, 0.05, 0.01)
    q_ref = np.outer(np.arange(5), [1.0, -1.0, 2.0, -2.0]) * 0.01
    qd_ref = np.ones((5, 4))
    cmd = control.JumpCommand(t_ref, q_ref, qd_ref, np.zeros((10, 4)), 0.02, 0.01, 0.01, np.zeros(4))
    ctrl = control.JumpController(cmd, control.ControllerConfig(kp=1.0, kd=0.0, kp_abduction=0, kd_abduction=0))
    out = np.zeros(control.COMMAND_SIZE)
    ctrl.compute(0.015, _sensor_row(np.zeros(12)), out)  # halfway between samples 1 and 2
    expected = np.array([1.0, -1.0, 2.0, -2.0]) * 0.015
    np.testing.assert_allclose(out[[1, 2, 7, 8]], expected, atol=1e-12)  # FR thigh/calf, RR thigh/calf
    assert out[40] == 0.0  # all-leg contact at t < t_dc


def test_touchdown_switches_to_landing_posture():
    cmd = control.handset_jump()
    ctrl = control.JumpController(cmd)
    out = np.zeros(control.COMMAND_SIZE)
    row = _sensor_row(np.zeros(12))
    t_fly = cmd.t_contact + 0.01
    ctrl.compute(t_fly, row, out)
    assert out[40] == 2.0
    row[39] = 100.0  # FR foot normal force, but too early after take-off: still flight
    ctrl.compute(t_fly, row, out)
    assert out[40] == 2.0
    ctrl.compute(cmd.t_contact + 0.2, row, out)
    assert out[40] == 3.0 and ctrl.touchdown_time == pytest.approx(cmd.t_contact + 0.2)
    row[39] = 0.0
    ctrl.compute(cmd.t_contact + 0.3, row, out)
    assert out[40] == 3.0  # landed stays landed
    cfg = ctrl.config
    np.testing.assert_allclose(out[1], cfg.kp_land * cmd.q_land[0])


def test_command_validation_and_digest():
    cmd = control.handset_jump()
    assert cmd.digest() == control.handset_jump().digest()
    assert cmd.with_u(cmd.u * 1.01).digest() != cmd.digest()
    with pytest.raises(ValueError, match="u must"):
        control.JumpCommand(cmd.t_ref, cmd.q_ref, cmd.qd_ref, cmd.u[:, :2], 0.1, 0.1, 0.1, cmd.q_land)
    with pytest.raises(ValueError, match="uniform"):
        t = cmd.t_ref.copy()
        t[3] += 0.001
        control.JumpCommand(t, cmd.q_ref, cmd.qd_ref, cmd.u, 0.1, 0.1, 0.1, cmd.q_land)
    back = control.JumpCommand.from_arrays(cmd.to_arrays())
    assert back.digest() == cmd.digest()


def test_the_swing_lead_plays_the_flight_reference_early_and_holds_the_landing_posture():
    """With swing_lead L the kernel's flight set-points are the reference at t_c + (t - t_c) t_fl / (t_fl - L)
    (rates scaled alike), held at the landing posture from L before the scheduled touch-down; stance and L = 0
    are the plain interpolation; the robot's 1 kHz CSV carries the same set-points."""
    from jumpilc_core import hardware

    cmd = control.handset_jump()
    t_c, t_fl, lead = cmd.t_contact, cmd.t_fl, 0.05
    r = t_fl / (t_fl - lead)
    row = _sensor_row(np.zeros(12))  # no foot force: flight after take-off (no touch-down)
    for ts, want_t, rate in ((0.5 * t_c, 0.5 * t_c, 1.0), (t_c + 0.1, t_c + 0.1 * r, r),
                             (t_c + t_fl - 0.5 * lead, t_c + t_fl, 0.0)):
        out, out0 = np.zeros(control.COMMAND_SIZE), np.zeros(control.COMMAND_SIZE)
        control.JumpController(cmd, control.ControllerConfig(swing_lead=lead)).compute(ts, row, out)
        control.JumpController(cmd, control.ControllerConfig(swing_lead=0.0)).compute(ts, row, out0)
        q = [np.interp(want_t, cmd.t_ref, cmd.q_ref[:, j]) for j in range(4)]
        qd = [rate * np.interp(want_t, cmd.t_ref, cmd.qd_ref[:, j]) for j in range(4)]
        legs = [control.CMD_Q_DES + i for i in (1, 2, 7, 8)]  # FR thigh/calf, RR thigh/calf
        np.testing.assert_allclose(out[legs], q, atol=1e-12)
        np.testing.assert_allclose(out[[i - control.CMD_Q_DES + control.CMD_QD_DES for i in legs]], qd, atol=1e-12)
        q0 = [np.interp(ts, cmd.t_ref, cmd.q_ref[:, j]) for j in range(4)]
        np.testing.assert_allclose(out0[legs], q0, atol=1e-12)  # no lead: as planned
    qs, _ = control.reference_at(np.array([t_c + 0.1]), cmd, lead)
    np.testing.assert_allclose(qs[0], [np.interp(t_c + 0.1 * r, cmd.t_ref, cmd.q_ref[:, j]) for j in range(4)])
    table = np.loadtxt(io.BytesIO(hardware.command_csv(cmd, lead)), delimiter=",", skiprows=1)
    k = int(round((t_c + 0.1) / cmd.u_dt))
    np.testing.assert_allclose(table[k, 5:17], sagittal_to_joints(qs[0]), atol=1e-8)
    with pytest.raises(ValueError, match="swing_lead"):
        control.ControllerConfig(swing_lead=-0.01)
    assert control.ControllerConfig.from_dict({"kp": 100.0}).swing_lead == 0.0  # an old record: as planned


def test_without_a_swing_lead_the_front_legs_are_still_swinging_just_before_touch_down():
    """Trial 1 of the tuning reference box (45, 15) cm: 20 ms before the scheduled touch-down the front thigh is
    still 0.3 rad and more behind its landing posture (the PD lags the TO's fast swing); with a 40 ms lead it is
    within 0.1 rad (measured 0.41 and 0.08)."""
    from jumpilc_core import experiments, ilc, sim

    st = ilc.Start.from_reference(experiments.REFERENCES / "box45x15.npz")
    c = st.command
    i = int(round((c.t_dc + c.t_sc + c.t_fl - 0.02) / 0.001))
    lag = {}
    for lead in (0.0, 0.04):
        log = sim.run_trial(sim.Plant(sim.plant_for(ilc.Target(0.45, 0.15))), c, 1.2,
                            control.ControllerConfig(swing_lead=lead))
        lag[lead] = abs(log.sagittal_q()[i, 0] - c.q_land[0])
    assert lag[0.0] > 0.3 and lag[0.04] < 0.1


def test_a_controller_record_with_a_removed_switch_off_loads_and_one_with_it_on_is_refused():
    old = {**control.ControllerConfig().to_dict(), "kp_stance": None, "kd_stance": None, "land_pitch_gain": 0.0}
    assert control.ControllerConfig.from_dict(old) == control.ControllerConfig()
    with pytest.raises(ValueError, match=r"land_pitch_gain=1\.0"):
        control.ControllerConfig.from_dict({**old, "land_pitch_gain": 1.0})


def test_the_takeoff_guard_makes_a_loaded_leg_limp_and_delays_its_reference_and_the_touch_down_detection():
    """With ``takeoff_guard`` a rear foot still loaded after the scheduled take-off gets no torque (the unloaded front
    legs keep their PD), the rear reference then plays that wait later, a later load (a landing) is not guarded, and
    touch-down is looked for only ``min_flight`` after the scheduled take-off plus the wait; off, the same rows give
    the schedule's set-points and touch-down."""
    cmd = control.handset_jump()
    t_c, dt = cmd.t_contact, cmd.u_dt
    cfg = control.ControllerConfig(kp=50.0, kd=0.0, kp_abduction=0.0, kd_abduction=0.0, swing_lead=0.0,
                                   takeoff_guard=False)
    on = control.JumpController(cmd, dataclasses.replace(cfg, takeoff_guard=True))
    off = control.JumpController(cmd, cfg)
    loaded, free = _sensor_row(np.zeros(12)), _sensor_row(np.zeros(12))
    loaded[37 + 3 * 2 + 2] = 60.0  # RR foot normal force
    out, out0 = np.zeros(control.COMMAND_SIZE), np.zeros(control.COMMAND_SIZE)
    rear, front = [7, 8, 10, 11], [1, 2, 4, 5]
    wait, landing = 10, 55  # ms: loaded for the first 10 ms of the flight, then from 55 ms on
    for i in range(-5, 200):  # from 5 ms before the scheduled take-off (stance)
        t = t_c + i * dt
        row = loaded if i < wait or i >= landing else free
        on.compute(t, row, out)
        off.compute(t, row, out0)
        if i == wait - 1:
            assert np.all(out[rear] == 0.0) and np.all(out[control.CMD_KP + np.array(rear)] == 0.0)
            assert np.any(out0[rear] != 0.0)
            np.testing.assert_allclose(out[front], out0[front], atol=1e-12)  # the front pair is not loaded
        if i == 30:
            want = [np.interp(t - wait * dt, cmd.t_ref, cmd.q_ref[:, j]) for j in (2, 3)]
            np.testing.assert_allclose(out[[control.CMD_Q_DES + 7, control.CMD_Q_DES + 8]], want, atol=1e-12)
            np.testing.assert_allclose(out0[[control.CMD_Q_DES + 7, control.CMD_Q_DES + 8]],
                                       [np.interp(t, cmd.t_ref, cmd.q_ref[:, j]) for j in (2, 3)], atol=1e-12)
        if i == landing:
            assert out0[40] == 3.0 and out[40] == 2.0  # the schedule's window has passed; the guarded one not yet
            assert np.any(out[rear] != 0.0)  # lifted off before: the landing leg is not limp
    assert off.touchdown_time == pytest.approx(t_c + landing * dt)
    assert on.touchdown_time == pytest.approx(t_c + cfg.min_flight + wait * dt)
    # a pair that never unloads is guarded for min_flight at most
    stuck = control.JumpController(cmd, dataclasses.replace(cfg, takeoff_guard=True))
    for i in range(-5, 200):
        stuck.compute(t_c + i * dt, loaded, out)
        if i == int(round(cfg.min_flight / dt)) + 1:
            assert np.any(out[rear] != 0.0)
    assert stuck.touchdown_time == pytest.approx(t_c + 2 * cfg.min_flight, abs=1.5 * dt)
    assert control.ControllerConfig().paper_literal().takeoff_guard is False


def test_the_takeoff_guard_keeps_a_swing_lead_from_kicking_the_labs_30_cm_jump_off_its_target(tmp_path):
    """Issue 41: the lab's forward 30 cm reference (a tuning-set file), hard ground, with the settings before the
    guard was chosen (swing lead 0.02 s, Q^u 1e-6, Stage II of 2 trials): without the guard the sped-up flight
    reference drives the still-loaded rear legs into the ground after the scheduled take-off, the take-off delay grows
    and the run ends in bad landings (measured: 4 bad and 8 crash trials of 20, never reached); with it the run
    reaches the target by trial 6 and stays, every trial landing well."""
    import dataclasses

    from jumpilc_core import experiments, ilc

    start, target = ilc.Start.from_reference(experiments.REFERENCES / "lab_fwd30.npz"), ilc.Target(0.3)
    cfg = dataclasses.replace(ilc.ILCConfig(), qu=1e-6, stage2_trials=2)
    runs = {}
    for guard in (True, False):
        cc = dataclasses.replace(control.ControllerConfig(), swing_lead=0.02, takeoff_guard=guard)
        runs[guard] = sim.learn(start, target, tmp_path / f"g{int(guard)}", cfg=cfg, controller_config=cc,
                                max_trials=14, stop_when_reached=False)["trials"]
    on, off = runs[True], runs[False]
    assert not any(r["bad_landing"] or r["crashed"] for r in on)
    assert all(abs(r["e_x_cm"]) <= 1.0 and abs(r["e_theta_deg"]) <= 2.0 for r in on[5:])
    assert any(r["bad_landing"] or r["crashed"] for r in off)
    assert max(r["takeoff_delay_ms"] for r in off[:9]) > 2 * max(r["takeoff_delay_ms"] for r in on[:9])
