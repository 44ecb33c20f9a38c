"""One A1 model: Pinocchio, MuJoCo and the 2D sagittal model agree (Issue 2)."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from jumpilc_core import robot

RNG_SEED = 20261212


@pytest.fixture(scope="module")
def models():
    pm = robot.pinocchio_model()
    spec = mujoco.MjSpec()
    robot.add_robot_to_spec(spec, root="free")
    mm = spec.compile()
    return pm, mm


def test_total_mass_is_urdf_mass(models):
    pm, mm = models
    urdf_mass = robot.load_description().total_mass
    assert urdf_mass == pytest.approx(13.741, abs=1e-9)
    assert sum(I.mass for I in pm.inertias) == pytest.approx(urdf_mass, abs=1e-6)
    assert mm.body_subtreemass[mm.body("trunk").id] == pytest.approx(urdf_mass, abs=1e-6)


def test_each_body_mass_and_inertia_agree(models):
    pm, mm = models
    pairs = [("trunk", "root_joint")] + [(n.replace("_joint", ""), n) for n in robot.JOINT_NAMES]
    for body_name, joint_name in pairs:
        b = mm.body(body_name)
        I_pin = pm.inertias[pm.getJointId(joint_name)]
        assert b.mass[0] == pytest.approx(I_pin.mass, abs=1e-6), body_name
        np.testing.assert_allclose(b.ipos, I_pin.lever, atol=1e-6, err_msg=body_name)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, b.iquat)
        R = R.reshape(3, 3)
        I_mj = R @ np.diag(b.inertia) @ R.T
        np.testing.assert_allclose(I_mj, I_pin.inertia, atol=1e-6, err_msg=body_name)


def _random_configuration(rng, pm):
    lo = np.array([pm.lowerPositionLimit[pm.idx_qs[pm.getJointId(n)]] for n in robot.JOINT_NAMES])
    hi = np.array([pm.upperPositionLimit[pm.idx_qs[pm.getJointId(n)]] for n in robot.JOINT_NAMES])
    joints = rng.uniform(lo, hi)
    pos = rng.uniform(-1, 1, 3)
    quat_wxyz = rng.normal(size=4)
    quat_wxyz /= np.linalg.norm(quat_wxyz)
    return pos, quat_wxyz, joints


def test_foot_positions_agree_at_random_configurations(models):
    pm, mm = models
    pd = pm.createData()
    md = mujoco.MjData(mm)
    iq, _ = robot.pinocchio_indices(pm)
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(20):
        pos, quat, joints = _random_configuration(rng, pm)
        md.qpos[:3], md.qpos[3:7], md.qpos[7:] = pos, quat, joints
        mujoco.mj_kinematics(mm, md)
        q = np.zeros(pm.nq)
        q[:3] = pos
        q[3:7] = [quat[1], quat[2], quat[3], quat[0]]
        q[iq] = joints
        pin.framesForwardKinematics(pm, pd, q)
        for leg in robot.LEGS:
            p_pin = pd.oMf[pm.getFrameId(f"{leg}_foot")].translation
            np.testing.assert_allclose(md.site(f"{leg}_foot").xpos, p_pin, atol=1e-6)


def test_planar_root_matches_free_root_kinematics():
    spec = mujoco.MjSpec()
    robot.add_robot_to_spec(spec, root="planar", base_height=0.0)
    mm = spec.compile()
    md = mujoco.MjData(mm)
    spec2 = mujoco.MjSpec()
    robot.add_robot_to_spec(spec2, root="free", base_height=0.0)
    m2 = spec2.compile()
    d2 = mujoco.MjData(m2)
    x, z, pitch = 0.3, 0.25, 0.4
    joints = np.tile([0.0, 0.9, -1.7], 4)
    md.qpos[:] = [x, z, pitch, *joints]
    d2.qpos[:] = [x, 0, z, np.cos(pitch / 2), 0, np.sin(pitch / 2), 0, *joints]
    mujoco.mj_kinematics(mm, md)
    mujoco.mj_kinematics(m2, d2)
    np.testing.assert_allclose(md.site_xpos, d2.site_xpos, atol=1e-12)
    # pitch positive is nose-down: the front hip is lower than the rear hip
    assert md.site("FR_knee").xpos[2] < md.site("RR_knee").xpos[2]


def test_sagittal_model_mass_and_geometry():
    ms = robot.sagittal_model()
    assert sum(I.mass for I in ms.inertias) == pytest.approx(robot.load_description().total_mass, abs=1e-9)
    g = robot.leg_geometry()
    assert g.thigh_length == pytest.approx(0.2) and g.calf_length == pytest.approx(0.2)
    assert g.hip_x["front"] == pytest.approx(0.1805) and g.hip_x["rear"] == pytest.approx(-0.1805)


@pytest.mark.parametrize("mirror_trunk,rtol", [(True, 1e-9), (False, 5e-3)])
def test_symmetric_3d_motion_gives_2d_trunk_accelerations(mirror_trunk, rtol):
    """Abduction locked at 0, left/right legs moving together: 3D x, z, pitch and joint accelerations = 2D.

    The legs of the URDF are exact mirror images, the trunk is not (CoM 4.1 mm to the left and
    small products of inertia Ixy, Iyz), which couples roll and yaw into the 3D motion. With the
    trunk mirrored (lateral CoM and Ixy, Iyz set to 0, which the 2D model cannot see anyway) the two
    models agree to round-off; with the URDF's trunk, to 0.5 % of the largest acceleration (trunk 3e-4, legs 2e-3 measured).
    """
    pm = robot.pinocchio_model()
    hips = [pm.getJointId(f"{leg}_hip_joint") for leg in robot.LEGS]
    q_ref = pin.neutral(pm)
    red = pin.buildReducedModel(pm, hips, q_ref)
    if mirror_trunk:
        tid = red.getJointId("root_joint")
        I = red.inertias[tid]
        c = I.lever.copy()
        c[1] = 0.0
        J = I.inertia.copy()
        J[0, 1] = J[1, 0] = J[1, 2] = J[2, 1] = 0.0
        red.inertias[tid] = pin.Inertia(I.mass, c, J)
    rd = red.createData()
    ms = robot.sagittal_model()
    sd = ms.createData()
    rng = np.random.default_rng(RNG_SEED + 1)
    fid = red.getFrameId("trunk")
    for _ in range(20):
        x, z, th = rng.uniform(-0.5, 0.5, 3)
        xd, zd, thd = rng.uniform(-2, 2, 3)
        qs = rng.uniform(-1.5, 1.5, 4)  # front hip, front knee, rear hip, rear knee
        vs = rng.uniform(-10, 10, 4)
        tau2 = rng.uniform(-60, 60, 4)
        q2 = np.array([x, z, th, *qs])
        v2 = np.array([xd, zd, thd, *vs])
        a2 = pin.aba(ms, sd, q2, v2, np.r_[np.zeros(3), tau2])

        q3 = pin.neutral(red)
        v3 = np.zeros(red.nv)
        tau3 = np.zeros(red.nv)
        q3[:3] = [x, 0.0, z]
        q3[3:7] = [0.0, np.sin(th / 2), 0.0, np.cos(th / 2)]
        R = pin.Quaternion(q3[3:7]).toRotationMatrix()
        v3[:3] = R.T @ np.array([xd, 0.0, zd])
        v3[3:6] = [0.0, thd, 0.0]
        for pair, (right, left) in robot.LEG_PAIRS.items():
            k = 0 if pair == "front" else 2
            for leg in (right, left):
                for kind, i in (("thigh", k), ("calf", k + 1)):
                    jid = red.getJointId(f"{leg}_{kind}_joint")
                    q3[red.idx_qs[jid]] = qs[i]
                    v3[red.idx_vs[jid]] = vs[i]
                    tau3[red.idx_vs[jid]] = tau2[i] / 2
        a3 = pin.aba(red, rd, q3, v3, tau3)
        pin.forwardKinematics(red, rd, q3, v3, a3)
        pin.updateFramePlacements(red, rd)
        acc = pin.getFrameClassicalAcceleration(red, rd, fid, pin.LOCAL_WORLD_ALIGNED)
        scale = np.abs(a2).max()
        np.testing.assert_allclose([acc.linear[0], acc.linear[2], acc.angular[1]], a2[:3], atol=rtol * scale)
        if mirror_trunk:  # out-of-plane accelerations vanish by symmetry
            np.testing.assert_allclose([acc.linear[1], acc.angular[0], acc.angular[2]], 0.0, atol=1e-8)
        for pair, (right, left) in robot.LEG_PAIRS.items():
            k = 0 if pair == "front" else 2
            for leg in (right, left):
                for kind, i in (("thigh", k), ("calf", k + 1)):
                    jid = red.getJointId(f"{leg}_{kind}_joint")
                    assert a3[red.idx_vs[jid]] == pytest.approx(a2[3 + i], abs=rtol * scale)


def test_parameter_override_reaches_every_model():
    base = robot.RobotParams.default()
    heavy = base.replace(mass_scale=(("trunk", 1.5),))
    pm = robot.pinocchio_model(heavy)
    spec = mujoco.MjSpec()
    robot.add_robot_to_spec(spec, params=heavy)
    mm = spec.compile()
    ms = robot.sagittal_model(heavy)
    expected = 13.741 + 3.0
    assert sum(I.mass for I in pm.inertias) == pytest.approx(expected)
    assert mm.body_subtreemass[1] == pytest.approx(expected)
    assert sum(I.mass for I in ms.inertias) == pytest.approx(expected)
    with pytest.raises(KeyError, match="unknown link"):
        robot.load_description(base.replace(mass_scale=(("torso", 1.1),)))


def test_motor_constants():
    p = robot.RobotParams.default()
    assert p.rho == pytest.approx(0.348 / (0.118 * 8.5))
    assert p.sigma == pytest.approx(0.118 * 8.5)
    # the no-load speed V_bat / sigma is close to the A1's 21 rad/s joint speed limit
    assert p.battery_voltage / p.sigma == pytest.approx(21.0, rel=0.05)


def test_standing_configuration_puts_feet_under_hips():
    ms = robot.sagittal_model()
    sd = ms.createData()
    s = robot.standing_configuration(0.28)
    q = np.array([0.0, 0.28, 0.0, s["hip"], s["knee"], s["hip"], s["knee"]])
    pin.framesForwardKinematics(ms, sd, q)
    g = robot.leg_geometry()
    for pair in ("front", "rear"):
        p = sd.oMf[ms.getFrameId(f"{pair}_foot")].translation
        assert p[0] == pytest.approx(g.hip_x[pair], abs=1e-9)
        assert p[2] == pytest.approx(robot.RobotParams.default().foot_radius, abs=1e-9)
