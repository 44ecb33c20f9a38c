"""Issue 16: run folders hold their own start and check the trial files they resume from."""

import re
import shutil
import warnings

import pytest

from jumpilc_core import experiments, hardware, ilc, sim
from jumpilc_core.io import files
from jumpilc_core.model import robot

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

REF = experiments.REFERENCES / "fwd40.npz"


def _learn(out, target=0.4, trials=2):
    return sim.learn(ilc.Start.from_reference(REF), ilc.Target(target), out,
                     sim.plant_for(ilc.Target(target), mode="planar"), max_trials=trials, duration=1.1)


def test_a_foreign_or_moved_trial_file_is_refused_on_resume(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _learn(a, 0.4, 2)
    _learn(b, 0.42, 1)
    assert (a / "start.npz").read_bytes() == REF.read_bytes()  # learn keeps its own copy of the start
    assert ilc.Start.from_run(a).digest == ilc.Start.from_reference(REF).digest
    log = files.read_npz(ilc.trial_path(a, 1))
    assert "run_id" in str(log["meta_json"]) and "command_digest" in str(log["meta_json"])
    shutil.copy(ilc.trial_path(a, 2), ilc.trial_path(b, 2))  # another run's trial 2 put into run b
    with pytest.raises(ilc.ILCError, match=rf"{ilc.trial_path(b, 2)} is not this run's trial 2: run_id is"):
        _learn(b, 0.42, 3)
    shutil.copy(ilc.trial_path(a, 1), ilc.trial_path(a, 2))  # run a's trial 1 copied over its trial 2
    with pytest.raises(ilc.ILCError, match=r"is not this run's trial 2: trial is 1, expected 2, command_digest"):
        _learn(a, 0.4, 3)


def test_a_hardware_run_uses_its_own_copy_of_the_reference(tmp_path, monkeypatch):
    work = tmp_path / "lab"
    work.mkdir()
    shutil.copy(REF, work / "ref.npz")
    monkeypatch.chdir(work)
    hardware.init("run", ilc.Start.from_reference("ref.npz"), ilc.Target(0.4))  # a cwd-relative path
    assert (work / "run" / "start.npz").read_bytes() == REF.read_bytes()
    other = experiments.REFERENCES / "fwd50.npz"
    shutil.copy(other, work / "ref.npz")  # another file at the recorded path: not used
    monkeypatch.chdir(tmp_path)  # and another working directory
    start = ilc.Start.from_run(work / "run")
    assert start.digest == ilc.Start.from_reference(REF).digest and start.source == "ref.npz"
    assert hardware.pending_trial(work / "run") == 1
    (work / "run" / "start.npz").write_bytes(other.read_bytes())  # the run's copy changed
    with pytest.raises(files.FileContentError, match=r"start.npz: content digest .* records"):
        ilc.Start.from_run(work / "run")


def test_a_reference_for_another_robot_is_refused_unless_allowed(tmp_path, capsys):
    """Issue 16: a reference's robot metadata (another robot's limits) used to be ignored."""
    import json

    import numpy as np

    from jumpilc_core import cli

    z = dict(np.load(REF, allow_pickle=False))
    meta = json.loads(str(z["meta_json"]))
    meta["robot"]["torque_limit"] = [23.7, 23.7, 23.7]  # e.g. a Go1's hip motor everywhere
    z["meta_json"] = np.array(json.dumps(meta))
    other = tmp_path / "other.npz"
    np.savez(other, **z)
    ours = list(robot.RobotParams.default().torque_limit)
    with pytest.raises(ValueError, match=rf"{other}: made for another robot .*torque_limit "
                                         + re.escape(f"[23.7, 23.7, 23.7] (ours {ours})")):
        ilc.Start.from_reference(other)
    assert ilc.Start.from_reference(other, allow_other_robot=True).kind == "reference"
    args = ["hw", "init", "--reference", str(other), "--target-x", "0.4", "--out", str(tmp_path / "hw")]
    assert cli.main(args) == 1 and "--allow-other-robot" in capsys.readouterr().err
    assert not (tmp_path / "hw").exists()
    assert cli.main(args + ["--allow-other-robot"]) == 0
