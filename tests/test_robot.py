"""One model per robot (A1, Go1, Go2): Pinocchio, MuJoCo and the 2D sagittal model agree (Issues 2, 17)."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from jumpilc_core.model import legs, mujoco_spec, robot

RNG_SEED = 20261212
URDF_MASS = {"a1": 13.741, "go1": 13.100529, "go2": 16.085}
"""Each URDF's link masses summed by hand from the files (issue 17 quotes 13.10 and 16.09 kg)."""
GEOMETRY = {"a1": (0.1805, 0.2), "go1": (0.1881, 0.213), "go2": (0.1934, 0.213)}
"""Hip (thigh-joint) x offset and thigh = calf length, m, read from each URDF by hand."""


@pytest.fixture(scope="module", params=robot.ROBOTS)
def models(request):
    p = robot.RobotParams.load(request.param)
    pm = robot.pinocchio_model(p)
    spec = mujoco.MjSpec()
    mujoco_spec.add_robot_to_spec(spec, root="free", params=p)
    mm = spec.compile()
    return pm, mm, p


def test_total_mass_is_urdf_mass(models):
    pm, mm, p = models
    urdf_mass = robot.load_description(p).total_mass
    assert urdf_mass == pytest.approx(URDF_MASS[p.name], abs=1e-6)
    assert sum(I.mass for I in pm.inertias) == pytest.approx(urdf_mass, abs=1e-6)
    # MuJoCo's tree starts at the trunk: the URDF's 'base' link above it (Go1: 1 mg) is not in it
    assert mm.body_subtreemass[mm.body("trunk").id] == pytest.approx(urdf_mass, abs=2e-6)


def test_each_body_mass_and_inertia_agree(models):
    pm, mm, _ = models
    pairs = [("trunk", "root_joint")] + [(n.replace("_joint", ""), n) for n in robot.JOINT_NAMES]
    for body_name, joint_name in pairs:
        b = mm.body(body_name)
        I_pin = pm.inertias[pm.getJointId(joint_name)]
        assert b.mass[0] == pytest.approx(I_pin.mass, abs=2e-6), body_name  # Go1: + the 1 mg 'base' link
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
    pm, mm, _ = models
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


@pytest.mark.parametrize("name", robot.ROBOTS)
def test_planar_root_matches_free_root_kinematics(name):
    p = robot.RobotParams.load(name)
    spec = mujoco.MjSpec()
    mujoco_spec.add_robot_to_spec(spec, root="planar", base_height=0.0, params=p)
    mm = spec.compile()
    md = mujoco.MjData(mm)
    spec2 = mujoco.MjSpec()
    mujoco_spec.add_robot_to_spec(spec2, root="free", base_height=0.0, params=p)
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


@pytest.mark.parametrize("name", robot.ROBOTS)
def test_sagittal_model_mass_and_geometry(name):
    p = robot.RobotParams.load(name)
    ms = robot.sagittal_model(p)
    # all links but the URDF's 'base' above the trunk (Go1: 1 mg)
    assert sum(I.mass for I in ms.inertias) == pytest.approx(robot.load_description(p).total_mass, abs=2e-6)
    g = legs.leg_geometry(p)
    hip_x, length = GEOMETRY[name]
    assert g.thigh_length == pytest.approx(length) and g.calf_length == pytest.approx(length)
    assert g.hip_x["front"] == pytest.approx(hip_x) and g.hip_x["rear"] == pytest.approx(-hip_x)


@pytest.mark.parametrize("name", robot.ROBOTS)
@pytest.mark.parametrize("mirror_trunk,rtol", [(True, 1e-9), (False, 5e-3)])
def test_symmetric_3d_motion_gives_2d_trunk_accelerations(mirror_trunk, rtol, name):
    """Abduction locked at 0, left/right legs moving together: 3D x, z, pitch and joint accelerations = 2D.

    The legs of the URDF are exact mirror images, the trunk is not (CoM 4.1 mm to the left and
    small products of inertia Ixy, Iyz), which couples roll and yaw into the 3D motion. With the
    trunk mirrored (lateral CoM and Ixy, Iyz set to 0, which the 2D model cannot see anyway) the two
    models agree to round-off; with the URDF's trunk, to 0.5 % of the largest acceleration (trunk 3e-4, legs 2e-3 measured).
    """
    p = robot.RobotParams.load(name)
    legs_mirrored = name != "go1"
    if mirror_trunk and not legs_mirrored:
        # the Go1 URDF's left and right legs are not exact mirror images: with the trunk mirrored, out-of-plane
        # accelerations up to 2 rad/s^2 or m/s^2 remain and in-plane ones agree to 7e-4 of the largest (measured)
        rtol = 2e-3
    pm = robot.pinocchio_model(p)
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
    ms = robot.sagittal_model(p)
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
        if mirror_trunk and legs_mirrored:  # out-of-plane accelerations vanish by symmetry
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
    mujoco_spec.add_robot_to_spec(spec, params=heavy)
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
    np.testing.assert_allclose(p.rho_kind, 0.348 / (0.118 * 8.5))
    np.testing.assert_allclose(p.sigma_kind, 0.118 * 8.5)
    # the no-load speed V_bat / sigma is close to the A1's 21 rad/s joint speed limit
    np.testing.assert_allclose(p.battery_voltage / p.sigma_kind, 21.0, rtol=0.05)


@pytest.mark.parametrize("name", robot.ROBOTS)
def test_limits_are_the_urdfs_per_joint_kind(name):
    """Torque and speed limits come from the URDF (hip, thigh, calf), and map onto the 12 joints and the 2D joints."""
    import xml.etree.ElementTree as ET

    p = robot.RobotParams.load(name)
    root = ET.parse(robot.urdf_path(p.urdf)).getroot()
    for leg in robot.LEGS:
        for kind in robot.JOINT_KINDS:
            lim = root.find(f"joint[@name='{leg}_{kind}_joint']/limit")
            i = robot.JOINT_NAMES.index(f"{leg}_{kind}_joint")
            assert p.per_joint(p.torque_limit)[i] == float(lim.get("effort"))
            assert p.per_joint(p.joint_speed_limit)[i] == float(lim.get("velocity"))
    assert list(p.per_sagittal(p.torque_limit)) == [p.torque_limit[1], p.torque_limit[2]] * 2
    # every joint's no-load speed V_bat / sigma is within 5 % of its URDF speed limit (the motor figures agree)
    np.testing.assert_allclose(p.battery_voltage / p.sigma_kind, p.joint_speed_limit, rtol=0.05)


def test_go2_names_are_made_canonical():
    """The Go2's hips hang on 'base' and its feet on '<leg>_foot_joint': renamed so every robot reads alike."""
    desc = robot.load_description(robot.RobotParams.load("go2"))
    assert desc.links["trunk"].mass == pytest.approx(6.921, abs=1e-3)
    assert desc.joint("FL_foot_fixed").child == "FL_foot"
    assert "base" not in desc.links


def test_unknown_robot_is_an_error_naming_the_choices():
    with pytest.raises(ValueError, match="unknown robot 'b1'; one of a1, go1, go2"):
        robot.RobotParams.load("b1")


@pytest.mark.parametrize("name", robot.ROBOTS)
def test_standing_configuration_puts_feet_under_hips(name):
    p = robot.RobotParams.load(name)
    ms = robot.sagittal_model(p)
    sd = ms.createData()
    s = legs.standing_configuration(0.28, p)
    q = np.array([0.0, 0.28, 0.0, s["hip"], s["knee"], s["hip"], s["knee"]])
    pin.framesForwardKinematics(ms, sd, q)
    g = legs.leg_geometry(p)
    for pair in ("front", "rear"):
        foot = sd.oMf[ms.getFrameId(f"{pair}_foot")].translation
        assert foot[0] == pytest.approx(g.hip_x[pair], abs=1e-9)
        assert foot[2] == pytest.approx(p.foot_radius, abs=1e-9)
