"""Issue 43: the formats labs record in. MoCap from C3D (ezc3d) besides Motive CSV, robot logs from ROS 2 bags (rosbags:
sqlite3 and MCAP storage) besides the robot-log CSV, written by those libraries' own writers and read into the same
trial log (a surrogate trial, simulation)."""

import shutil
import warnings

import numpy as np
import pytest

from jumpilc_core import cli, experiments, hardware, ilc
from jumpilc_core.io import mocap
from jumpilc_core.sim import surrogate

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """A forward 40 cm run whose trial 1 was executed on the mild surrogate: the run, its take and its robot log."""
    run = tmp_path_factory.mktemp("formats") / "run"
    hardware.init(run, ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"), ilc.Target(0.4))
    take, rlog = hardware.surrogate_run_trial(run, surrogate.level("mild"))
    return run, take, rlog


def test_a_c3d_written_by_ezc3d_reads_as_the_motive_take(executed, tmp_path):
    _, take_csv, _ = executed
    take = mocap.read_take(take_csv, "Robot")
    path = mocap.write_c3d(tmp_path / "take.c3d", take.t, take.pos, take.quat, occluded=(40, 41))
    c3d = mocap.read_take_file(path, "Robot")  # Z up from its POINT:Y_SCREEN
    assert c3d.meta["format"] == "C3D" and c3d.meta["up_axis"] == "z" and c3d.rate_hz == take.rate_hz
    assert c3d.dropped[40] and c3d.dropped[41] and c3d.meta["gaps_interpolated"] == 1
    ok = ~c3d.dropped
    np.testing.assert_allclose(c3d.t, take.t)
    np.testing.assert_allclose(c3d.pos[ok], take.pos[ok], atol=2e-6)  # float32 mm
    # the body's axes are the capture's at the first frame: orientations relative to the first one
    rel = mocap.pitch_from_quat(take.quat) - mocap.pitch_from_quat(take.quat[:1])
    np.testing.assert_allclose(mocap.pitch_from_quat(c3d.quat)[ok], rel[ok], atol=1e-4)  # (the first frame noisy)
    with pytest.raises(mocap.C3dError, match=r"rigid body 'Nobody': 0 markers .* subjects in the file: Robot"):
        mocap.read_c3d(path, "Nobody")


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_ros2_bag_written_by_rosbags_reads_as_the_robot_log_csv(executed, tmp_path, storage):
    _, _, rlog_csv = executed
    rl = mocap.read_robot_log(rlog_csv)
    bag = mocap.write_bag(tmp_path / f"bag_{storage}", rl, storage=storage)
    got = mocap.read_robot_log_file(bag)
    assert got.meta["format"] == "ROS 2 bag" and got.meta["capture_id"].startswith("ros2:/joint_states@")
    np.testing.assert_allclose(got.t, rl.t - rl.t[0], atol=1e-9)
    for name in ("q", "qd", "tau", "tau_cmd", "foot_force_z"):
        np.testing.assert_allclose(getattr(got, name), getattr(rl, name), atol=1e-12, err_msg=name)
    if storage == "mcap":  # the storage file alone
        one = mocap.read_robot_log_file(next(bag.glob("*.mcap")))
        np.testing.assert_array_equal(one.q, got.q)
    with pytest.raises(mocap.BagError, match=r"no topic '/joints' \(the joint states\); topics: /foot_force/FL"):
        mocap.read_bag(bag, joint_topic="/joints")


def test_next_trial_from_a_c3d_and_a_bag_gives_the_trial_of_the_csv_files(executed, tmp_path, capsys):
    run, take_csv, rlog_csv = executed
    take = mocap.read_take(take_csv, "Robot")
    c3d = mocap.write_c3d(tmp_path / "take.c3d", take.t, take.pos, take.quat)
    bag = mocap.write_bag(tmp_path / "bag", mocap.read_robot_log(rlog_csv), storage="mcap")
    a, b = tmp_path / "a", tmp_path / "b"
    shutil.copytree(run, a)
    shutil.copytree(run, b)
    want = hardware.next_trial(a, take_csv, rlog_csv, "Robot", 0.0)
    assert cli.main(["hw", "next-trial", str(b), "--mocap", str(c3d), "--robot-log", str(bag), "--offset-ms", "0"]) == 0
    import json

    got = json.loads(capsys.readouterr().out)
    assert got["k"] == want["k"] == 1
    assert got["e_x_cm"] == pytest.approx(want["e_x_cm"], abs=0.02)
    assert got["e_z_cm"] == pytest.approx(want["e_z_cm"], abs=0.02)
    assert got["e_theta_deg"] == pytest.approx(want["e_theta_deg"], abs=0.5)  # the C3D body's axes: its first frame
    takes = json.loads((b / "takes.json").read_text())["1"]
    assert takes["mocap"] == str(c3d) and takes["robot_log"] == str(bag) and takes["robot_log_capture"]
