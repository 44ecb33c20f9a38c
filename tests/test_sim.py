"""The MuJoCo plant: physical ground, motor limits, payload, boxes, determinism (Issue 2)."""

import dataclasses

import mujoco
import numpy as np
import pytest

from jumpilc_core import control, sim
from jumpilc_core.io import trial_log
from jumpilc_core.model import legs, mujoco_spec, robot, world
from jumpilc_core.model.legs import sagittal_to_joints

P = robot.RobotParams.default()
STAND = legs.standing_configuration(0.27)
SQ = np.array([STAND["hip"], STAND["knee"], STAND["hip"], STAND["knee"]])


def _stand(plant: sim.Plant, steps: int, extra_down_force: float = 0.0, x: float = 0.0) -> dict:
    """Hold the standing posture with joint PD (no feed-forward) and return averages of the last 200 steps."""
    plant.reset(x, plant.settle_height(0.0, SQ), 0.0, SQ)
    q_target = sagittal_to_joints(SQ)
    trunk = plant.model.body("trunk").id
    plant.data.xfrc_applied[trunk, 2] = -extra_down_force
    row = np.empty(control.SENSOR_SIZE)
    pen, fz = [], []
    for k in range(steps):
        plant.sense(row)
        q, qd = row[13:25], row[25:37]
        plant.step(100.0 * (q_target - q) - 2.0 * qd)
        if k >= steps - 200:
            feet = plant.foot_positions()
            ground = plant.terrain_height(feet[:, 0], feet[:, 1])
            pen.append(ground + P.foot_radius - feet[:, 2])
            fz.append(plant.foot_forces()[:, 2])
    plant.data.xfrc_applied[trunk] = 0.0
    return {"pen": np.mean(pen, axis=0), "fz": np.mean(fz, axis=0)}


@pytest.mark.parametrize("ground", [world.Ground.hard(), world.Ground.soft()], ids=["hard", "soft"])
def test_static_sinkage_matches_requested_stiffness(ground):
    """Standing on four feet, the mean sinkage is weight / (4 K): the stiffness is physical, in N/m."""
    plant = sim.Plant(sim.PlantConfig(ground=ground))
    weight = plant.model.body_subtreemass[1] * 9.81
    s = _stand(plant, 1500)
    assert s["fz"].sum() == pytest.approx(weight, rel=0.01)
    assert np.all(s["pen"] > 0)
    expected = weight / (4 * ground.stiffness)
    assert s["pen"].mean() == pytest.approx(expected, rel=0.10)


@pytest.mark.parametrize("ground", [world.Ground.hard(), world.Ground.soft()], ids=["hard", "soft"])
def test_force_penetration_slope_is_stiffness(ground):
    """Extra downward loads on the trunk: d(total normal force) / d(mean sinkage) = 4 K within 10 %."""
    plant = sim.Plant(sim.PlantConfig(ground=ground))
    loads = [0.0, 20.0, 40.0]
    pen, force = [], []
    for load in loads:
        s = _stand(plant, 1500, extra_down_force=load)
        pen.append(s["pen"].mean())
        force.append(s["fz"].sum())
    slope = np.polyfit(pen, force, 1)[0]
    assert slope == pytest.approx(4 * ground.stiffness, rel=0.10)
    assert np.diff(force) == pytest.approx([20.0, 20.0], rel=0.02)


@pytest.mark.parametrize("ground", [world.Ground.hard(), world.Ground.soft()], ids=["hard", "soft"])
def test_drop_test_shows_requested_damping(ground):
    """Drop the robot from 4 cm with its joints PD-held and regress each foot's measured normal force.

    Method: after every 1 ms step, recompute MuJoCo's forward dynamics at the new state (mj_forward,
    no integration) so that the foot forces and the feet's state belong to the same instant; for
    every sample in which a foot pushes (positive normal force) take its sinkage p (foot-centre
    height below terrain + radius, from the foot's world position) and sinkage rate dp/dt (from the
    foot-site velocity, MuJoCo's own kinematics) and fit f = K p + D dp/dt by least squares over all
    four feet. The fitted D (and K) must match the requested values within 10 %; the impact must be
    strong enough that the damping term dominates somewhere; and, the ground being overdamped,
    the robot must not bounce off it.
    """
    plant = sim.Plant(sim.PlantConfig(ground=ground))
    h = plant.settle_height(0.0, SQ)
    plant.reset(0.0, h + 0.04, 0.0, SQ)
    q_target = sagittal_to_joints(SQ)
    row = np.empty(control.SENSOR_SIZE)
    m, d = plant.model, plant.data
    site = [m.site(f"{leg}_foot").id for leg in robot.LEGS]
    vel = np.zeros(6)
    P_, V_, F_ = [], [], []
    airborne_after_impact = False
    touched = False
    for _ in range(600):
        plant.sense(row)
        plant.step(100.0 * (q_target - row[13:25]) - 2.0 * row[25:37])
        mujoco.mj_forward(m, d)
        f = plant.foot_forces()[:, 2]
        touched |= bool(f.any())
        airborne_after_impact |= touched and not f.any()
        for i, s in enumerate(site):
            z = d.site_xpos[s, 2]
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, s, vel, 0)
            if f[i] > 0.0:
                P_.append(P.foot_radius - z)
                V_.append(-vel[5])
                F_.append(f[i])
    A = np.stack([P_, V_], axis=1)
    (K, D), *_ = np.linalg.lstsq(A, np.array(F_), rcond=None)
    assert D == pytest.approx(ground.damping, rel=0.10)
    assert K == pytest.approx(ground.stiffness, rel=0.10)
    assert np.max(np.abs(np.array(V_)) * ground.damping) > 20.0  # the impact exercised the damper
    assert not airborne_after_impact


def test_mujoco_direct_solref_is_not_n_per_m():
    """Why the ground is not a MuJoCo contact: a direct solref of (-K, -D) does not give K in N/m.

    A 5 kg box resting on a plane with solref = (-2e4, -3e3) sinks far less than m g / K; MuJoCo
    scales the pair by the contact's effective mass (and the impedance), so it is not physical.
    """
    xml = """<mujoco><option timestep="0.0005"/><worldbody>
      <geom type="plane" size="1 1 .1" solref="-20000 -3000"/>
      <body pos="0 0 .2"><freejoint/><geom type="sphere" size=".05" mass="5" solref="-20000 -3000"/></body>
    </worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    for _ in range(6000):
        mujoco.mj_step(m, d)
    sink = 0.05 - d.qpos[2]
    physical = 5 * 9.81 / 2e4
    assert abs(sink / physical - 1) > 0.5


def test_motor_model_clips_torque_and_voltage_band():
    plant = sim.Plant(sim.PlantConfig(mode="planar"))
    cmd = np.full(12, 100.0)
    t_max, rho, sigma = P.per_joint(P.torque_limit), P.per_joint(P.rho_kind), P.per_joint(P.sigma_kind)
    np.testing.assert_allclose(plant.apply_motor_model(cmd, np.zeros(12)), t_max)
    np.testing.assert_allclose(plant.apply_motor_model(-cmd, np.zeros(12)), -t_max)
    qd = np.full(12, 15.0)
    tau = plant.apply_motor_model(cmd, qd)
    np.testing.assert_allclose(rho * tau + sigma * qd, P.battery_voltage)  # on the voltage limit
    assert np.all(tau < t_max)
    small = np.linspace(-5, 5, 12)
    np.testing.assert_allclose(plant.apply_motor_model(small, np.zeros(12)), small)  # inside: untouched
    lo, hi = plant.motor_limits(qd)
    assert np.all(lo <= tau + 1e-12) and np.all(tau <= hi + 1e-12)


@pytest.mark.parametrize("name", ["go1", "go2"])
def test_motor_model_limits_differ_per_joint_kind(name):
    """Go1/Go2: the calf motors have their own torque limit and voltage band (their gear ratio), the others theirs."""
    p = robot.RobotParams.load(name)
    plant = sim.Plant(sim.PlantConfig(mode="planar", robot=p))
    out = plant.apply_motor_model(np.full(12, 100.0), np.zeros(12))
    np.testing.assert_allclose(out.reshape(4, 3), np.tile(p.torque_limit, (4, 1)))
    qd = np.full(12, 12.0)
    tau = plant.apply_motor_model(np.full(12, 100.0), qd)
    volt = tau * p.winding_resistance / (p.torque_constant * p.per_joint(p.gear_ratio)) \
        + p.torque_constant * p.per_joint(p.gear_ratio) * qd
    np.testing.assert_allclose(np.minimum(volt, p.battery_voltage), volt)  # never above the battery
    assert np.any(np.isclose(volt, p.battery_voltage))  # and on the band somewhere at this speed


@pytest.mark.parametrize("name", ["go1", "go2"])
def test_other_robots_sink_by_weight_over_four_k(name):
    """Ground sinkage is physical for the Go1 and Go2 too (their own weight and standing posture)."""
    p = robot.RobotParams.load(name)
    plant = sim.Plant(sim.PlantConfig(robot=p))
    stand = legs.standing_configuration(0.27, p)
    sq = np.array([stand["hip"], stand["knee"]] * 2)
    plant.reset(0.0, plant.settle_height(0.0, sq), 0.0, sq)
    q_target = sagittal_to_joints(sq)
    row = np.empty(control.SENSOR_SIZE)
    pen = []
    for k in range(1500):
        plant.sense(row)
        plant.step(100.0 * (q_target - row[13:25]) - 2.0 * row[25:37])
        if k >= 1300:
            feet = plant.foot_positions()
            pen.append(plant.terrain_height(feet[:, 0], feet[:, 1]) + p.foot_radius - feet[:, 2])
    weight = plant.model.body_subtreemass[1] * 9.81
    assert np.mean(pen) == pytest.approx(weight / (4 * world.Ground.hard().stiffness), rel=0.10)


@pytest.fixture(scope="module")
def demo_logs():
    cmd = control.handset_jump(0.3)
    out = {}
    for mode in ("3d", "planar"):
        plant = sim.Plant(sim.PlantConfig(mode=mode))
        out[mode] = (sim.run_trial(plant, cmd, 1.2), sim.run_trial(plant, cmd, 1.2), plant)
    return cmd, out


def test_trials_respect_motor_limits_and_record_them(demo_logs):
    _, logs = demo_logs
    for log, _, _ in logs.values():
        assert np.abs(log.tau_applied).max() <= P.max_torque_limit + 1e-9
        assert np.abs(log.voltage).max() <= P.battery_voltage + 1e-6
        assert np.abs(log.tau_cmd).max() > P.max_torque_limit  # the hand-set jump does saturate ...
        sat = np.abs(log.tau_cmd - log.tau_applied) > 1e-9
        assert sat.any() and not sat.all()  # ... sometimes
        np.testing.assert_allclose(log.voltage, P.per_joint(P.rho_kind) * log.tau_applied
                                   + P.per_joint(P.sigma_kind) * log.qd)
        assert log.meta["speed_violations"] == int(np.sum(np.abs(log.qd) > P.per_joint(P.joint_speed_limit)))


def test_identical_inputs_give_identical_logs(demo_logs):
    _, logs = demo_logs
    for a, b, _ in logs.values():
        assert a.equals(b)


def test_compiled_loop_equals_step_by_step_api(demo_logs):
    cmd, logs = demo_logs
    for mode, (a, _, plant) in logs.items():
        b = sim.run_trial(plant, cmd, 1.2, compiled=False)
        assert a.equals(b), mode


def test_demo_jump_flies_and_lands_upright(demo_logs):
    _, logs = demo_logs
    for log, _, _ in logs.values():
        assert log.takeoff_t is not None and log.touchdown_t is not None
        assert 0.40 < log.takeoff_t < log.touchdown_t
        assert not log.bad_landing and not log.crashed
        assert log.x[-1] - log.x[0] > 0.08  # it moved forward
        ph = log.phase
        assert list(np.unique(ph)) == [0, 1, 2, 3]
        assert np.all(np.diff(ph) >= 0)
        flight = ph == 2
        assert np.all(log.u[flight] == 0) and np.all(log.tau_ff[flight] == 0)
        rear_only = ph == 1
        assert np.all(log.u[rear_only][:, :2] == 0)


def test_planar_and_3d_plants_agree_on_a_symmetric_jump(demo_logs):
    _, logs = demo_logs
    a, b = logs["3d"][0], logs["planar"][0]
    k = a.meta["n_eval"]
    assert abs(a.x[k] - b.x[k]) < 0.02 and abs(a.z[k] - b.z[k]) < 0.02
    assert abs(a.pitch[k] - b.pitch[k]) < np.deg2rad(3)
    # in 3D the body stays in the sagittal plane
    assert np.abs(a.base_pos[:, 1]).max() < 0.01


def test_payload_is_in_the_plant_only():
    plain = sim.Plant(sim.PlantConfig(mode="planar"))
    loaded = sim.Plant(sim.PlantConfig(mode="planar", payload=world.Payload(mass=2.0)))
    assert loaded.model.body_subtreemass[1] - plain.model.body_subtreemass[1] == pytest.approx(2.0)
    # the controller sees the same robot model
    cmd = control.handset_jump(0.3)
    c1 = control.JumpController(cmd, params=plain.params)
    c2 = control.JumpController(cmd, params=loaded.params)
    np.testing.assert_array_equal(c1.packed, c2.packed)
    # the ground carries the payload's weight: standing, the feet push 2 kg * g more
    s_plain, s_loaded = _stand(plain, 1000), _stand(loaded, 1000)
    assert s_loaded["fz"].sum() - s_plain["fz"].sum() == pytest.approx(2.0 * 9.81, rel=0.02)


def test_box_top_is_compliant_ground_and_sides_are_rigid():
    box = world.Box(front_x=-0.5, height=0.2, depth=1.0)  # the robot stands on the box top
    plant = sim.Plant(sim.PlantConfig(boxes=(box,)))
    assert plant.terrain_height(0.0, 0.0) == pytest.approx(0.2)
    assert plant.terrain_height(0.6, 0.0) == pytest.approx(0.0)
    weight = plant.model.body_subtreemass[1] * 9.81
    s = _stand(plant, 1000)
    assert s["fz"].sum() == pytest.approx(weight, rel=0.01)
    assert s["pen"].mean() == pytest.approx(weight / (4 * 2e4), rel=0.10)
    # a foot pushed sideways into a box side meets a rigid wall
    plant2 = sim.Plant(sim.PlantConfig(boxes=(world.Box(front_x=0.25, height=0.3),)))
    m2 = plant2.model
    assert m2.geom("box0_sides").conaffinity & mujoco_spec.FOOT_CONTYPE
    assert not m2.geom("box0").conaffinity & mujoco_spec.FOOT_CONTYPE


def test_collapse_is_flagged_as_crash():
    plant = sim.Plant(sim.PlantConfig(mode="planar"))
    cmd = control.handset_jump(0.3)
    limp = control.ControllerConfig(kp=0.0, kd=0.0, kp_abduction=0.0, kd_abduction=0.0, kp_land=0.0, kd_land=0.0)
    log = sim.run_trial(plant, cmd.with_u(np.zeros_like(cmd.u)), 1.0, controller_config=limp)
    assert log.crashed
    assert not sim.run_trial(plant, cmd, 1.0).crashed


def test_plant_config_validation():
    with pytest.raises(ValueError, match="0.5 ms"):
        sim.PlantConfig(timestep=0.001)
    with pytest.raises(ValueError, match="mode"):
        sim.PlantConfig(mode="2d")
    with pytest.raises(ValueError, match="ground"):
        world.Ground.named("mud")
    cfg = sim.PlantConfig(ground=world.Ground(5e3, 1e3), payload=world.Payload(1.0, (0.05, 0, 0.08)))
    assert dataclasses.asdict(cfg)["ground"]["stiffness"] == 5e3


def test_trial_log_round_trip(tmp_path, demo_logs):
    log = demo_logs[1]["planar"][0]
    path = log.save(tmp_path / "trial_001.npz")
    back = trial_log.TrialLog.load(path)
    assert back.equals(log)
    with pytest.raises(FileExistsError):
        log.save(path)
    assert back.meta["source"] == "simulation"
    np.testing.assert_allclose(back.eval_state, back.body_state()[back.meta["n_eval"]])


def test_the_controller_runs_on_the_nominal_model_when_the_plant_is_mis_modelled():
    """Issue 13, fix 3: a plant with 5 mm shorter calves and a heavier, shifted trunk; the controller's
    feed-forward still maps the force profile through the nominal leg (URDF + config), as on a real robot."""
    nominal = robot.RobotParams.default()
    wrong = nominal.replace(calf_length_delta=-0.005, mass_scale=(("trunk", 1.08),), com_shift=(("trunk", (0.01, 0, 0)),))
    assert wrong.nominal() == nominal
    plant = sim.Plant(sim.PlantConfig(robot=wrong))
    cmd = control.handset_jump(0.36)
    log = sim.run_trial(plant, cmd, 0.4)
    desc, mine = robot.load_description(nominal), legs.leg_geometry(nominal)
    true_calf = legs.leg_geometry(wrong).calf_length
    assert true_calf == pytest.approx(mine.calf_length - 0.005)
    R = trial_log.quat_to_matrix(log.base_quat)
    J = np.empty((3, 3))
    for k in (50, 150, 250):  # stance instants of the hand-set jump
        f = np.array([log.u[k, 2], 0.0, log.u[k, 3]]) / 2  # rear pair, one foot
        for calf, match in ((mine.calf_length, True), (true_calf, False)):
            q = log.q[k, 6:9]  # RR
            control.leg_jacobian(q[0], q[1], q[2], desc.joint("RR_thigh_joint").xyz[1], mine.thigh_length, calf, J)
            tau = -J.T @ (R[k].T @ f)
            assert np.allclose(log.tau_ff[k, 6:9], tau, atol=1e-9) == match
    # the log's CoM is the nominal model's too (the marker-to-CoM offset a lab calibrates from the URDF)
    c = np.array(desc.links["trunk"].com)
    np.testing.assert_allclose(log.x, log.base_pos[:, 0] + (R @ c)[:, 0], atol=1e-12)


def test_a_trial_that_tips_over_is_a_bad_landing_whether_or_not_its_feet_touch_down():
    """The paper's bad landing (|pitch| > 70 deg after touch-down); with no touch-down detected (the robot
    ended on its back or knees) the check runs from take-off, and with no take-off over the whole trial."""
    from jumpilc_core.io.trial_log import landing_check

    t = np.linspace(0.0, 1.5, 1501)
    flip = np.where(t > 0.8, np.deg2rad(80.0), 0.0)  # tips over at 0.8 s
    spin = np.where((t > 0.6) & (t < 0.7), np.deg2rad(80.0), 0.0)  # pitched in flight only, lands level
    assert landing_check(t, flip, 0.6, 0.75)["bad_landing"]
    assert not landing_check(t, spin, 0.6, 0.75)["bad_landing"]  # in the air is not the landing
    r = landing_check(t, flip, 0.6, None)
    assert r["bad_landing"] and r["bad_landing_from"].startswith("takeoff") and r["landing_pitch"] is None
    assert landing_check(t, flip, None, None)["bad_landing"]
    assert not landing_check(t, np.zeros_like(t), 0.6, None)["bad_landing"]
    r = landing_check(t, flip, 0.6, 0.9)
    assert r["landing_pitch"] == pytest.approx(np.deg2rad(80.0)) and r["max_abs_pitch_after_touchdown"] == pytest.approx(np.deg2rad(80.0))


def test_the_flight_is_the_first_long_airborne_run_not_a_hop_in_the_push_off_or_a_fall_after_the_landing():
    """A 57 ms hop in the push-off (a rear foot touches again, the jump goes on) is not the take-off, and a
    long fall off the box after the landing is not the flight either; a lone short flight still is one. The rule's
    limit, pinned here: a fall more than twice as long as the flight before it is taken for the flight."""
    from jumpilc_core.io.trial_log import flight_run

    air = np.zeros(1500, bool)
    air[539:596] = True  # hop (57 ms), measured on a tall-box trial
    air[601:967] = True  # the flight (366 ms)
    air[1000:1290] = True  # falls off the box (290 ms)
    assert flight_run(air) == (601, 967)
    air[601:967] = False
    air[601:700] = True  # a 99 ms flight: the 290 ms fall is more than twice as long, and is taken (the limit)
    assert flight_run(air) == (1000, 1290)
    hop_only = np.zeros(800, bool)
    hop_only[500:525] = True
    assert flight_run(hop_only) == (500, 525) and flight_run(np.zeros(10, bool)) is None
    assert flight_run(np.r_[np.zeros(5, bool), np.ones(19, bool)]) is None  # shorter than 20 samples
    tail = np.r_[np.zeros(500, bool), np.ones(300, bool)]  # still in the air when the log ends
    assert flight_run(tail) == (500, 800)


def _stance_slide(friction: float) -> float:
    """Largest slide (m) of a foot during its scheduled stance, trial 1 of the box (50, 40) cm reference."""
    import dataclasses

    from jumpilc_core import ilc, sim

    start = ilc.Start.from_reference("data/references/box50x40.npz")
    base = sim.plant_for(ilc.Target(0.5, 0.4))
    plant = sim.Plant(dataclasses.replace(base, ground=dataclasses.replace(base.ground, friction=friction)))
    feet = []
    sim.run_trial(plant, start.command, 0.65, compiled=False, on_step=lambda k, t, s, c: feet.append(plant.foot_positions()))
    p, sched = np.array(feet), ilc.Schedule.of(start.command)
    ends = (sched.n_dc, sched.n_dc, sched.n_c, sched.n_c)
    return max(float(np.abs(p[:end, leg, 0] - p[0, leg, 0]).max()) for leg, end in enumerate(ends))


def test_a_plan_on_the_papers_friction_cone_does_not_slide_on_the_floor():
    """The planners' cone is mu = 0.6 "to prevent slippery"; the floor (sim.Ground, 0.8) holds the feet of a plan on it.

    The box (50, 40) cm reference asks for f_x / f_z = 0.60 in its push-off: on a 0.6 floor its rear
    feet slid 13 cm and the jump fell 37 cm short (studies/foot_slip.py).
    """
    assert world.Ground.hard().friction == world.Ground.soft().friction == 0.8
    assert _stance_slide(world.Ground.hard().friction) < 0.01
    assert _stance_slide(0.6) > 0.05


def test_the_papers_bad_landing_count_reads_the_landing_angle_and_ours_the_whole_landing():
    """The paper counts a landing angle (pitch at touch-down) above 70 deg; ours also counts a robot that tips
    over after touching down level (our landing controller's failure). No touch-down: both count a tip-over."""
    from jumpilc_core.io.trial_log import landing_check

    t = np.linspace(0.0, 1.5, 1501)
    tips_after = np.where(t > 1.1, np.deg2rad(90.0), np.deg2rad(9.0))  # lands at 9 deg, tips over later
    lands_steep = np.where(t > 0.9, np.deg2rad(75.0), 0.0)  # touches down at 75 deg
    r = landing_check(t, tips_after, 0.6, 1.0)
    assert r["bad_landing"] and not r["bad_landing_angle"]
    r = landing_check(t, lands_steep, 0.6, 1.0)
    assert r["bad_landing"] and r["bad_landing_angle"]
    assert not landing_check(t, np.zeros_like(t), 0.6, 1.0)["bad_landing_angle"]
    assert landing_check(t, tips_after, 0.6, None)["bad_landing_angle"]  # no touch-down detected, tipped over
