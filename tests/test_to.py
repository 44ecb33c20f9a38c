"""Trajectory optimisation (Issue 3): CasADi dynamics = Pinocchio, constraints re-checked, MuJoCo first trial."""

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from jumpilc_core import sim, to
from jumpilc_core.model import robot, world


@pytest.fixture(scope="module")
def dyn():
    return to.SagittalDynamics()


def test_dynamics_match_pinocchio_at_random_states(dyn):
    pm = robot.sagittal_model()
    pd = pm.createData()
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = np.r_[rng.uniform(-1, 1, 2), rng.uniform(-1, 1), rng.uniform(-2.5, 2.5, 4)]
        v = rng.uniform(-10, 10, 7)
        a = rng.uniform(-50, 50, 7)
        M = pin.crba(pm, pd, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(np.array(dyn.M(q)), M, atol=1e-8)
        np.testing.assert_allclose(np.array(dyn.h(q, v)).ravel(), pin.nonLinearEffects(pm, pd, q, v), atol=1e-8)
        np.testing.assert_allclose(np.array(dyn.inverse_dynamics(q, v, a)).ravel(), pin.rnea(pm, pd, q, v, a),
                                   atol=1e-8)
        pin.computeJointJacobians(pm, pd, q)
        pin.framesForwardKinematics(pm, pd, q)
        for foot in ("front_foot", "rear_foot"):
            fid = pm.getFrameId(foot)
            J = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
            np.testing.assert_allclose(np.array(dyn.foot_jacobian[foot](q)), J, atol=1e-8)
            np.testing.assert_allclose(np.array(dyn.points[foot](q)).ravel(), pd.oMf[fid].translation[[0, 2]],
                                       atol=1e-12)


@pytest.fixture(scope="module")
def fwd60(tmp_path_factory):
    path = tmp_path_factory.mktemp("refs") / "fwd60.npz"
    return to.reference(0.6, 0.0, out=path), path


def test_forward_60_reference_satisfies_every_constraint(fwd60):
    ref, _ = fwd60
    assert ref.meta["status"] == "Solve_Succeeded"
    checks = to.check_reference(ref)
    assert set(checks) >= {"dynamics", "stance_feet", "friction", "voltage", "torque", "joint_speed", "clearance",
                           "final_target", "swing_force", "min_normal_force", "joint_angle", "initial"}
    assert max(checks.values()) <= 1e-6, checks
    # the task: 60 cm forward, back on flat ground, level, about 400 ms of flight
    assert ref.body[-1, 0] - ref.body[0, 0] == pytest.approx(0.6, abs=1e-6)
    assert ref.n_fl * ref.dt == pytest.approx(0.4)
    assert np.all(ref.f[ref.n_dc + ref.n_sc:] == 0)
    assert np.all(ref.f[ref.n_dc:, :2] == 0)
    # it actually jumps: upward take-off speed for the flight
    assert ref.body[ref.n_dc + ref.n_sc, 4] > 1.0


def test_integrating_the_solution_reproduces_its_trajectory(fwd60):
    ref, _ = fwd60
    Q1, V1 = to.integrate(ref, one_step=True)  # every step, from the solution's own knot
    np.testing.assert_allclose(Q1, ref.q, atol=1e-9)
    np.testing.assert_allclose(V1, ref.v, atol=1e-9)
    Q, V = to.integrate(ref)  # open loop over the whole jump (measured drift ~2e-6)
    np.testing.assert_allclose(Q, ref.q, atol=1e-4)
    np.testing.assert_allclose(V, ref.v, atol=1e-4)


def test_reference_cache_and_files(fwd60):
    ref, path = fwd60
    meta = json.loads(path.with_suffix(".json").read_text())
    for key in ("task", "config", "status", "iterations", "solve_s", "code_version", "digest"):
        assert key in meta
    again = to.reference(0.6, 0.0, out=path)  # same inputs: the file is reused, no solve
    assert again.meta["solve_s"] == ref.meta["solve_s"]
    np.testing.assert_array_equal(again.q, ref.q)
    other = to.reference(0.6, 0.0, out=path, config=to.TOConfig(n_fl=38))  # different inputs: solved anew
    assert other.meta["digest"] != ref.meta["digest"] and other.n_fl == 38
    back = to.Reference.load(path)
    assert back.meta["digest"] == other.meta["digest"]
    with np.load(path) as z:  # 1 ms interpolations are in the file
        assert z["f_1ms"].shape == ((other.n_dc + other.n_sc) * 10, 4)
        assert z["body_1ms"].shape[0] == (other.n_dc + other.n_sc + other.n_fl) * 10 + 1


def test_first_trial_in_mujoco_lands_near_the_target(fwd60):
    ref, _ = fwd60
    cmd = ref.to_command()
    np.testing.assert_allclose(cmd.u[::10][: ref.n_dc], ref.f[: ref.n_dc], atol=1e-9)
    plant = sim.Plant(sim.PlantConfig(mode="3d", ground=world.Ground.hard()))
    log = sim.run_trial(plant, cmd, 1.5)
    assert log.takeoff_t is not None and log.touchdown_t is not None
    flight = log.touchdown_t - log.takeoff_t
    assert 0.3 < flight < 0.5
    assert not log.crashed and not log.bad_landing
    e = log.eval_state
    # measured (hard ground, 3D): |e_x| 1.4 cm, |e_z| 0.7 cm, |e_theta| 9 deg at t = N (figures/table1.md, trial 1)
    assert abs(e[0] - log.x[0] - 0.6) < 0.025
    assert abs(e[1] - ref.body[-1, 1]) < 0.02
    assert abs(np.rad2deg(e[2] - ref.body[-1, 2])) < 12.0
    assert abs(log.x[-1] - log.x[0] - 0.6) < 0.05  # and it stays there after landing


def test_box_reference_lands_all_feet_on_the_box():
    task = to.JumpTask(0.5, 0.2)
    ref = to.solve(task)
    checks = to.check_reference(ref)
    assert max(checks.values()) <= 1e-6, checks
    box = to.box_for(task, to.TOConfig())
    dyn = to.SagittalDynamics()
    for foot in ("front_foot", "rear_foot"):
        p = np.array(dyn.points[foot](ref.q[-1])).ravel()
        assert p[0] > box.front_x
        assert p[1] == pytest.approx(0.2 + robot.RobotParams.default().foot_radius, abs=1e-6)
    assert ref.q[-1, 1] == pytest.approx(0.2 + robot.RobotParams.default().landing_height)


def test_infeasible_task_raises_clearly():
    with pytest.raises(RuntimeError, match="failed"):
        to.solve(to.JumpTask(3.0), to.TOConfig(max_iter=30))


def test_reference_digest_covers_every_module_of_the_package(tmp_path, monkeypatch):
    import pkgutil

    from jumpilc_core.to import cache

    from jumpilc_core.model import legs, world

    sources = cache._sources()
    own = [p.name for p in sources if p.parent.name == "to"]
    assert own == sorted(own) and len(sources) == len(own) + 3
    assert {n[:-3] for n in own} | {m[:-3] for m in cache.NOT_SOLVER} == \
        {m.name for m in pkgutil.iter_modules(to.__path__)} | {"__init__"}
    assert sources[-3:] == [Path(m.__file__) for m in (robot, legs, world)]
    names = [p.name for p in sources]
    task, cfg, params = to.JumpTask(0.6), to.TOConfig(), robot.RobotParams.default()
    base = to.reference_digest(task, cfg, params)
    for changed in names:  # a one-byte change to any module of the package gives a new digest
        d = tmp_path / changed[:-3]
        d.mkdir()
        for p in sources:
            (d / p.name).write_bytes(p.read_bytes() + (b"#" if p.name == changed else b""))
        monkeypatch.setattr(cache, "_sources", lambda d=d: [d / p.name for p in sources])
        assert to.reference_digest(task, cfg, params) != base, changed
    d = tmp_path / "unchanged"
    d.mkdir()
    for p in sources:
        (d / p.name).write_bytes(p.read_bytes())
    monkeypatch.setattr(cache, "_sources", lambda: [d / p.name for p in sources])
    assert to.reference_digest(task, cfg, params) == base


def test_a_reference_planned_with_a_torque_margin_stays_within_it_and_the_check_holds_it_there(tmp_path):
    """TOConfig.torque_margin (issue 15): box (45, 15) cm needs 30.8 N*m of a motor at the full limit; planned with
    0.85 it stays within 0.85 x 33.5 N*m, the check re-derives that bound from the file's config, and a file that
    claims a margin its torques break is flagged."""
    full = to.reference(0.45, 0.15, out=tmp_path / "full.npz", config=to.TOConfig(torque_margin=1.0))
    cfg = to.TOConfig(torque_margin=0.85)
    ref = to.reference(0.45, 0.15, out=tmp_path / "margin.npz", config=cfg)
    limit = robot.RobotParams.default().torque_limit[0]
    assert abs(full.motor_torque_voltage()[0]).max() > 0.86 * limit
    assert abs(ref.motor_torque_voltage()[0]).max() <= 0.85 * limit + 1e-6
    assert ref.meta["config"]["torque_margin"] == 0.85 and max(ref.meta["checks"].values()) <= 1e-6
    assert to.reference_digest(to.JumpTask(0.45, 0.15), cfg.for_robot(), robot.RobotParams.default()) != \
        to.reference_digest(to.JumpTask(0.45, 0.15), to.TOConfig(torque_margin=1.0).for_robot(), robot.RobotParams.default())
    full.meta["config"] = {**full.meta["config"], "torque_margin": 0.85}
    assert to.check_reference(full)["torque"] > 1.0
    # a reference from before the field was planned at the full limit; a margin outside (0, 1] is refused
    old = {k: v for k, v in full.meta["config"].items() if k != "torque_margin"}
    assert to.TOConfig.from_dict(old).torque_margin == 1.0
    for bad in (0.0, 1.2, -0.5):
        with pytest.raises(ValueError, match="torque_margin must be in"):
            to.TOConfig(torque_margin=bad)
