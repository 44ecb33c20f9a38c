"""The Go1 and Go2 (issue 17): references within their own limits, robot identity carried by every file (simulation)."""

import json
import warnings

import numpy as np
import pytest

from jumpilc_core import cli, ilc, sim, to
from jumpilc_core.experiments import other_robots
from jumpilc_core.model import robot

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

GO1_FWD40 = other_robots.reference_dir("go1") / "fwd40.npz"


@pytest.mark.parametrize("name", ["go1", "go2"])
def test_committed_references_respect_their_robots_limits(name):
    """Each robot's references (notebook 08) stay within that robot's torque, speed and voltage limits,
    re-derived here from the URDF and the config (not from the TO's own check)."""
    import xml.etree.ElementTree as ET

    p = robot.RobotParams.load(name)
    root = ET.parse(robot.urdf_path(p.urdf)).getroot()
    lim = {k: root.find(f"joint[@name='RR_{k}_joint']/limit") for k in ("thigh", "calf")}
    for task, _, _ in other_robots.TASKS:
        ref = to.Reference.load(other_robots.reference_dir(name) / f"{task}.npz")
        assert ref.meta["robot"]["name"] == name and ref.meta["status"] == "Solve_Succeeded"
        tau = ref.tau / 2  # per motor: the 2D joint lumps a left/right pair
        qd = ref.joint_speeds[:-1]
        for j, kind in enumerate(("thigh", "calf", "thigh", "calf")):
            g = p.gear_ratio[robot.KIND_INDEX[kind]]
            assert np.abs(tau[:, j]).max() <= float(lim[kind].get("effort")) + 1e-6
            assert np.abs(ref.joint_speeds[:, j]).max() <= float(lim[kind].get("velocity")) + 1e-6
            volt = p.winding_resistance / (p.torque_constant * g) * tau[:, j] + p.torque_constant * g * qd[:, j]
            assert np.abs(volt).max() <= p.battery_voltage + 1e-6
        f = ref.f  # (front x, front z, rear x, rear z) on the robot
        for fx, fz in ((f[:, 0], f[:, 1]), (f[:, 2], f[:, 3])):
            assert np.all(np.abs(fx) <= ref.meta["config"]["mu"] * fz + 1e-6)
        ratios = other_robots.binding_limits(ref)
        assert max(ratios.values()) <= 1.0 + 1e-6 and ratios["friction_cone"] > 0.5


def test_a_reference_of_one_robot_with_another_is_an_error_naming_both(tmp_path, capsys):
    start = ilc.Start.from_reference(GO1_FWD40)
    assert start.robot_params.name == "go1" and start.robot_params == robot.RobotParams.load("go1")
    with pytest.raises(ValueError, match=r"made for the robot 'go1', not for 'a1' \(--robot a1\)"):
        ilc.Start.from_reference(GO1_FWD40, robot_name="a1")
    args = ["learn", "--reference", str(GO1_FWD40), "--target-x", "0.4", "--robot", "go2", "--out", str(tmp_path / "r")]
    assert cli.main(args) == 1
    err = capsys.readouterr().err
    assert "'go1'" in err and "'go2'" in err and not (tmp_path / "r").exists()
    a1_plant = sim.plant_for(ilc.Target(0.4))  # an A1 plant for a Go1 reference
    with pytest.raises(ilc.ILCError, match="the plant is a 'a1' but .* is for the robot 'go1'"):
        sim.learn(start, ilc.Target(0.4), tmp_path / "mixed", a1_plant, max_trials=1)


def test_a_go1_run_and_its_skill_record_the_robot(tmp_path, capsys):
    """A short Go1 run (CLI): the plant, the trial logs and the exported skill all say go1; a Go2 use is refused."""
    run = tmp_path / "go1_run"
    args = ["learn", "--reference", str(GO1_FWD40), "--target-x", "0.4", "--robot", "go1", "--max-trials", "2",
            "--out", str(run)]
    assert cli.main(args) == 0
    capsys.readouterr()
    cfg = json.loads((run / "config.json").read_text())
    assert cfg["plant"]["robot"]["name"] == "go1"
    from jumpilc_core.io import trial_log

    log = trial_log.TrialLog.load(run / "trials" / "trial_001.npz")
    assert log.meta["plant_config"]["robot"]["name"] == "go1"
    p = robot.RobotParams.load("go1")
    np.testing.assert_allclose(log.voltage, p.per_joint(p.rho_kind) * log.tau_applied
                               + p.per_joint(p.sigma_kind) * log.qd)  # the Go1's motor model, per joint kind
    skill = ilc.export_skill(run, tmp_path / "go1_skill.npz")
    assert ilc.Start.from_skill(skill).robot_params.name == "go1"
    with pytest.raises(ValueError, match="made for the robot 'go1', not for 'go2'"):
        ilc.Start.from_skill(skill, robot_name="go2")
