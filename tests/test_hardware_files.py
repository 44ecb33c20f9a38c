"""Issue 43: the hardware loop refuses every bad file of the issue's list, naming the file, the place and the value,
and leaves the run folder as it was. The run: the paper surrogate (simulation) on the forward 60 cm reference, two
trials ingested and trial 3 executed, as in the issue's repros."""

import dataclasses
import fcntl
import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from jumpilc_core import cli, experiments, hardware, ilc, offscreen, to
from jumpilc_core.io import files, mocap
from jumpilc_core.sim import surrogate
from test_hardware_rerun import _state

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


FILE_SPEC = surrogate.Surrogate(trunk_mass_scale=1.10, trunk_com_shift_m=(0.0, 0.0, 0.0), calf_length_delta_m=-0.005,
                                joint_damping_nms=0.1, joint_friction_nm=0.5, latency_s=0.003, motor_torque_scale=0.85,
                                gear_efficiency=0.75, battery_voltage_v=19.5, ground_k_npm=1.2e4, ground_d_nspm=2.0e3)
"""The surrogate these file tests' trials come from: a fixed gap (the ``paper`` level before issue 41 recalibrated it),
so that what they check of the file path does not move with the hardware regime's calibration."""


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """The run folder (trials 1 and 2 ingested, trial 3 executed) and its incoming files."""
    run = tmp_path_factory.mktemp("hw43") / "run"
    hardware.init(run, ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6))
    sur = FILE_SPEC
    for _ in (1, 2):
        take, rlog = hardware.surrogate_run_trial(run, sur)
        hardware.next_trial(run, take, rlog, "Robot", 0.0)
    hardware.surrogate_run_trial(run, sur)
    return run


def _copy(base, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(base, run)
    return run, run / "incoming"


def _refused(run, take, rlog, match, **kw):
    """next_trial refuses (the message matching ``match``) and the run folder is unchanged (the bad file aside)."""
    before = _state(run)
    with pytest.raises((ValueError, RuntimeError)) as e:
        hardware.next_trial(run, take, rlog, "Robot", **kw)
    assert _state(run) == before
    assert e.match(match)
    return str(e.value)


def _robot_log(inc, k=3, **changes):
    rl = mocap.read_robot_log(inc / f"trial_{k:03d}_robot.csv")
    return dataclasses.replace(rl, **changes)


def test_d1_a_take_or_a_log_of_another_trial_or_run_is_refused(base, tmp_path):
    run, inc = _copy(base, tmp_path)
    _refused(run, inc / "trial_001_take.csv", inc / "trial_003_robot.csv",
             r"trial_001_take.csv: this take \(digest \w+\) was ingested with trial 1 \(as .*trial_001_take.csv\)")
    _refused(run, inc / "trial_003_take.csv", inc / "trial_002_robot.csv",
             r"trial_002_robot.csv: this robot log \(digest \w+\) was ingested with trial 2")
    # a re-export of trial 1's take (the same capture, other bytes) is the same take
    text = (inc / "trial_001_take.csv").read_bytes().replace(b"Rotation Type,Quaternion",
                                                             b"Rotation Type,Quaternion ")
    (inc / "reexport.csv").write_bytes(text)
    _refused(run, inc / "reexport.csv", inc / "trial_003_robot.csv", r"this take \(the same capture\) was ingested "
                                                                        "with trial 1")
    # the files of another run's trial (its trial 1 on the mild surrogate): its log ran another command
    other = tmp_path / "other"
    hardware.init(other, ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6))
    take, rlog = hardware.surrogate_run_trial(other, surrogate.level("mild"))
    _refused(run, take, rlog, r"trial_001_robot.csv: the logged commanded torques are \d+\.\d+ N\*m r\.m\.s\. from "
                              r"what this command asks .*another command")
    assert hardware.next_trial(run, inc / "trial_003_take.csv", inc / "trial_003_robot.csv", "Robot", 0.0)["k"] == 3


def test_d2_a_robot_log_in_ms_is_refused(base, tmp_path):
    run, inc = _copy(base, tmp_path)
    rl = _robot_log(inc)
    bad = mocap.write_robot_log(tmp_path / "ms.csv", dataclasses.replace(rl, t=rl.t * 1000))
    _refused(run, inc / "trial_003_take.csv", bad, rf"{bad}: one sample every 1000 ms; the command changes every 1 ms "
                                                   r".*\(is the time column in ms\?\)")
    with pytest.raises(mocap.ImplausibleInput, match=rf"{bad}: the time column steps by 1 per sample: a sample rate "
                                                     r"of 1 Hz, .*in ms\?"):
        mocap.check_robot_log(mocap.read_robot_log(bad))  # jumpilc ingest's check (no command)


def _edit_take(src: Path, dest: Path, line: int, col: int, value: str) -> Path:
    rows = src.read_bytes().decode().split("\r\n")
    cells = rows[line - 1].split(",")
    cells[col] = value
    rows[line - 1] = ",".join(cells)
    dest.write_bytes("\r\n".join(rows).encode())
    return dest


@pytest.mark.parametrize("value, match", [("1e308", r"line 108 \(t = 0.4167 s\): trunk position \(1e\+308, .* m is not "
                                                     "within 100 m"),
                                          ("99", r"line 108 \(t = 0.4167 s\): the trunk moves 99.07 m in 4.17 ms")])
def test_d3_a_position_spike_is_refused_with_its_line(base, tmp_path, value, match):
    run, inc = _copy(base, tmp_path)
    bad = _edit_take(inc / "trial_003_take.csv", tmp_path / "spike.csv", 108, 6, value)
    _refused(run, bad, inc / "trial_003_robot.csv", f"{bad}: {match}")


def test_d4_centimetres_labelled_metres_are_refused(base, tmp_path):
    run, inc = _copy(base, tmp_path)
    rows = (inc / "trial_003_take.csv").read_bytes().decode().split("\r\n")
    for i in range(7, len(rows)):
        c = rows[i].split(",")
        if len(c) > 8 and c[6]:
            c[6:9] = [repr(100 * float(v)) for v in c[6:9]]
            rows[i] = ",".join(c)
    bad = tmp_path / "cm.csv"
    bad.write_bytes("\r\n".join(rows).encode())
    _refused(run, bad, inc / "trial_003_robot.csv", rf"{bad}: line \d+ .*Length Units: Meters")
    # the same motion without noise: the gravity check names the factor
    take = mocap.read_take(inc / "trial_003_take.csv", "Robot")
    from jumpilc_core.io.mocap import plausibility

    smooth = dataclasses.replace(take, pos=100 * mocap.resample(take, take.rate_hz).pos)
    smooth = dataclasses.replace(smooth, pos=np.apply_along_axis(lambda a: np.convolve(a, np.ones(9) / 9, "same"), 0,
                                                                 smooth.pos))
    with pytest.raises(plausibility.ImplausibleInput, match="100 times too large.*look like centimetres|Length Units"):
        plausibility.check_take(smooth)


def _lab_file(tmp_path) -> dict:
    from jumpilc_core.to import mat_import

    return mat_import.lab_layout(to.Reference.load(experiments.REFERENCES / "fwd40.npz"))


@pytest.mark.parametrize("case, match", [
    ("signs", "outside the joint's range .*signs flipped"), ("degrees", "outside the joint's range .*degrees"),
    ("force_sign", "friction .*wrong sign"), ("integer", "'Q' holds integers"), ("complex", "'Q' holds complex"),
    ("text", "'Q' holds text"), ("cell", "'Q' holds a cell array")])
def test_d5_d10_reference_import_refuses_what_fails_its_checks_naming_file_and_field(tmp_path, capsys, case, match):
    d = _lab_file(tmp_path)
    Q = d["Q"].copy()
    if case == "signs":
        Q[3:7], Q[10:14] = -Q[3:7], -Q[10:14]
    elif case == "degrees":
        Q[2:7], Q[9:14] = np.rad2deg(Q[2:7]), np.rad2deg(Q[9:14])
    elif case == "force_sign":
        d["F"] = -d["F"]
    elif case == "integer":
        Q = np.round(Q).astype(np.int32)
    elif case == "complex":
        Q = Q + 0.5j
    elif case == "text":
        Q = "Q"
    elif case == "cell":
        Q = np.array([Q, "x"], dtype=object)
    mat, out = tmp_path / f"{case}.mat", tmp_path / f"{case}.npz"
    scipy.io.savemat(mat, {**d, "Q": Q})
    assert cli.main(["reference", "import", str(mat), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"{mat}: " in err and e_match(match, err), err
    assert not out.exists() and not out.with_suffix(".json").exists()


def e_match(pattern, text):
    import re

    return re.search(pattern, text) is not None


def test_d10_an_infinite_flight_is_refused_naming_the_option(tmp_path, capsys):
    assert cli.main(["reference", "--x", "0.4", "--flight", "1e308", "--out", str(tmp_path / "r.npz")]) == 2
    assert "--flight: 1e+308 s is longer than 2 s" in capsys.readouterr().err
    assert not (tmp_path / "r.npz").exists()


def _errors(run, take, rlog, offset):
    """Trial 3's row from these files with ``offset`` (a fresh copy of the run each time)."""
    return hardware.next_trial(run, take, rlog, "Robot", offset)


def test_d6_a_10_ms_clock_offset_is_found_and_applied_by_default(base, tmp_path):
    run, inc = _copy(base, tmp_path)
    rl = _robot_log(inc)
    late = mocap.write_robot_log(tmp_path / "late.csv", dataclasses.replace(rl, t=rl.t + 0.010))
    take = inc / "trial_003_take.csv"
    true = _errors(run, take, inc / "trial_003_robot.csv", 0.0)["e_x_cm"]
    run2, _ = _copy(base, tmp_path / "b")
    unchecked = _errors(run2, take, late, 0.0)["e_x_cm"]  # the clocks taken as one: what the old default did
    assert abs(unchecked - true) > 1.0  # 10 ms moves e_x by more than the 1 cm tolerance
    run3, _ = _copy(base, tmp_path / "c")
    row = _errors(run3, take, late, None)  # the default: found, applied
    log = mocap.build_trial_log(mocap.read_take(take, "Robot"), mocap.read_robot_log(late))
    assert log.meta["clock"]["source"] == "found" and log.meta["clock"]["offset_s"] == pytest.approx(-0.010, abs=0.003)
    assert abs(row["e_x_cm"] - true) < 0.5  # the estimate's own error: a few ms at 1.34 m/s (0.45 cm at stop 51)


def test_d7_a_second_command_on_a_locked_run_is_refused_with_a_clear_message(base, tmp_path, capsys):
    run, inc = _copy(base, tmp_path)
    before = _state(run)
    fd = os.open(run, os.O_RDONLY)  # another process's lock on the folder
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        argv = ["hw", "next-trial", str(run), "--mocap", str(inc / "trial_003_take.csv"), "--robot-log",
                str(inc / "trial_003_robot.csv"), "--offset-ms", "0"]
        assert cli.main(argv) == 1
        err = capsys.readouterr().err
        assert f"{run}: another jumpilc command is working on this run folder now" in err and "Errno" not in err
        assert cli.main(["surrogate", "run-trial", str(run)]) == 1
        assert "another jumpilc command is working" in capsys.readouterr().err
    finally:
        os.close(fd)
    assert _state(run) == before


def test_d8_a_run_reads_no_path_outside_its_folder(base, tmp_path, capsys):
    run, inc = _copy(base, tmp_path)
    outside = tmp_path / "outside.npz"
    shutil.copy(run / "start.npz", outside)  # the same bytes: only the path is wrong
    for value in (str(outside), "../outside.npz"):
        cfg = json.loads((run / "config.json").read_text())
        cfg["start"]["file"] = value
        (run / "config.json").write_text(json.dumps(cfg))
        before = _state(run)
        assert cli.main(["hw", "next-trial", str(run), "--mocap", str(inc / "trial_003_take.csv"), "--robot-log",
                         str(inc / "trial_003_robot.csv")]) == 1
        err = capsys.readouterr().err
        assert f"{run / 'config.json'} start.file: {value!r} is not a path inside {run}" in err
        assert _state(run) == before
    (run / "start.npz").unlink()
    (run / "start.npz").symlink_to(outside)
    cfg["start"]["file"] = "start.npz"
    (run / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(files.FileContentError, match=r"start.file: 'start.npz' leads out of .* symbolic link"):
        ilc.Start.from_run(run)


def test_d9_a_legs_swapped_log_is_refused_as_not_this_commands(base, tmp_path):
    run, inc = _copy(base, tmp_path)
    rl = _robot_log(inc)
    perm = np.r_[6:12, 0:6]
    bad = mocap.write_robot_log(tmp_path / "swapped.csv", dataclasses.replace(
        rl, q=rl.q[:, perm], qd=rl.qd[:, perm], tau=rl.tau[:, perm], tau_cmd=rl.tau_cmd[:, perm],
        foot_force_z=rl.foot_force_z[:, [2, 3, 0, 1]]))
    msg = _refused(run, inc / "trial_003_take.csv", bad, rf"{bad}: the \w+ \w+ joints are \d\.\d+ rad r\.m\.s\. from "
                                                          r"the command's reference .*legs swapped")
    assert "--offset-ms" not in msg


def test_d11_a_failed_step_leaves_no_folder_and_a_rerun_removes_a_killed_writes_temp(base, tmp_path, monkeypatch):
    from jumpilc_core.ilc import loop as ilc_run

    run = tmp_path / "fresh"
    hardware.init(run, ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6))
    take, rlog = hardware.surrogate_run_trial(run, surrogate.level("paper"))
    before = _state(run)

    def failing(*a, **kw):
        raise ilc.ILCError("trial 1: the QP is infeasible (simulated failure)")

    with monkeypatch.context() as m:
        m.setattr(ilc_run, "next_command", failing)
        with pytest.raises(ilc.ILCError, match="simulated failure"):
            hardware.next_trial(run, take, rlog, "Robot", 0.0)
    assert not (run / "trials").exists() and _state(run) == before
    (run / ".updates.json.x1y2z3.tmp").write_text('{"1": ')  # what a kill inside files.atomic_write_bytes leaves
    hardware.next_trial(run, take, rlog, "Robot", 0.0)
    assert not list(run.rglob("*.tmp"))


def test_d11_a_log_without_foot_forces_reports_without_a_warning(base, tmp_path):
    run, inc = _copy(base, tmp_path)
    bad = mocap.write_robot_log(tmp_path / "no_forces.csv", _robot_log(inc, foot_force_z=None))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")
        assert cli.main(["hw", "next-trial", str(run), "--mocap", str(inc / "trial_003_take.csv"), "--robot-log",
                         str(bad), "--offset-ms", "0"]) == 0
    assert (run / "reports" / "trial_003.png").exists()


HIDE_OSMESA = '''import ctypes
_init = ctypes.CDLL.__init__
def _hidden(self, name, *a, **kw):
    if name is not None and "OSMesa" in str(name):
        raise OSError(f"{name}: cannot open shared object file: No such file or directory")
    return _init(self, name, *a, **kw)
ctypes.CDLL.__init__ = _hidden
'''


def test_d12_without_libosmesa_physics_runs_and_rendering_says_what_it_needs(tmp_path):
    """A machine without libOSMesa, simulated: a ``sitecustomize`` that makes loading it fail as it does there."""
    (tmp_path / "sitecustomize.py").write_text(HIDE_OSMESA)
    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYTHONPATH": str(tmp_path)}
    code = ("import jumpilc_core, mujoco\nfrom jumpilc_core import control, offscreen, sim\n"
            "log = sim.run_trial(sim.Plant(sim.PlantConfig(mode='planar')), control.handset_jump(), 0.2)\n"
            "print(len(log), offscreen.available())\n"
            "from jumpilc_core import viz\n"
            "try:\n    viz.render_strobe(sim.Plant(sim.PlantConfig()), log, [0.1], 32, 32)\n"
            "except offscreen.RenderingUnavailable as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = out.stdout.strip().splitlines()
    assert lines[0] == "200 False" and lines[1].startswith(offscreen.MESSAGE) and "libOSMesa" in lines[1]


def test_d13_a_stance_against_the_plan_is_refused_until_the_runs_axes_are_known(base, tmp_path, monkeypatch):
    """Stop 52: the direction check catches a wrong forward axis; once a trial of the run read with the same options
    passed it, a later trial whose stance sits back (a failed push-off) is recorded, not refused (the surrogate's
    hardware regime lost 4 of 44 runs so). Another reading of the take is checked again."""
    from jumpilc_core.hardware import checks

    seen = []
    real = checks.check_direction

    def spy(*a, **kw):
        seen.append(kw.get("refuse", True))
        return real(*a, **kw)

    monkeypatch.setattr(checks, "check_direction", spy)
    run, inc = _copy(base, tmp_path)
    takes = json.loads((run / "takes.json").read_text())
    from jumpilc_core.hardware import loop

    assert takes["1"]["read"] == takes["2"]["read"] == loop.read_options("Robot", {})
    hardware.next_trial(run, inc / "trial_003_take.csv", inc / "trial_003_robot.csv", "Robot", 0.0)
    assert seen == [False]
    run2, inc2 = _copy(base, tmp_path / "other")
    hardware.next_trial(run2, inc2 / "trial_003_take.csv", inc2 / "trial_003_robot.csv", "Robot", 0.0,
                        max_gap_s=0.05)
    assert seen == [False, True]
    from jumpilc_core.io import trial_log

    log = trial_log.TrialLog.load(run / "trials" / "trial_003.npz")
    cmd = ilc.load_command(run, 3)
    body = ilc.Start.from_run(run).target_state(ilc.Target(0.6), True)
    back = dataclasses.replace(log, base_pos=log.base_pos * np.array([-1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="forward axis"):
        real(back, cmd, body, "take.csv")
    assert real(back, cmd, body, "take.csv", refuse=False)["against_plan"] is True


def test_d14_a_commanded_torque_is_held_to_what_the_runs_controller_can_ask():
    """Stop 52: a PD at Kp = 100 N*m/rad asks up to 524 N*m of an A1 thigh across its range (a robot that tipped
    over); the run's bound lets that through and still refuses a log in N*mm."""
    from jumpilc_core import control
    from jumpilc_core.hardware import checks
    from jumpilc_core.io.mocap import plausibility

    top = checks.max_commanded_torque(control.ControllerConfig())
    assert top[1] > 100.0 * (4.1887902 + 1.0471976) > 10 * 33.5
    n = 200
    t = np.arange(n) * 1e-3
    q = np.tile([0.0, 0.9, -1.8] * 4, (n, 1))
    rl = mocap.RobotLog(t=t, q=q, qd=np.zeros_like(q), tau=np.zeros_like(q), tau_cmd=np.zeros_like(q),
                        foot_force_z=np.full((n, 4), 30.0), meta={"file": "log.csv"})
    tipped = dataclasses.replace(rl, tau_cmd=np.where(np.arange(12) == 7, -450.0, 0.0)[None, :].repeat(n, 0))
    plausibility.check_robot_log(tipped, max_tau_cmd=top)
    with pytest.raises(plausibility.ImplausibleInput, match="10 x the motor's peak"):
        plausibility.check_robot_log(tipped)
    in_nmm = dataclasses.replace(rl, tau_cmd=rl.tau_cmd + 1000.0 * 20.0)
    with pytest.raises(plausibility.ImplausibleInput, match="the most the run's controller can ask"):
        plausibility.check_robot_log(in_nmm, max_tau_cmd=top)
