"""Issue 16: the robot log's clock is checked against the MoCap's from the data, and found or overridden on request."""

import dataclasses
import json
import warnings

import pytest

from jumpilc_core import cli, experiments, hardware, ilc
from jumpilc_core.io import mocap, trial_log
from jumpilc_core.io.mocap import clock

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

SHIFT_S = 0.2  # the robot's clock runs 200 ms ahead: MoCap time = robot time - 0.2 s


@pytest.fixture(scope="module")
def trial_files(tmp_path_factory):
    """One surrogate trial (simulation, mild level): its take, its robot log, and the log with a clock 200 ms ahead."""
    from jumpilc_core.sim import surrogate

    run = tmp_path_factory.mktemp("clock") / "run"
    hardware.init(run, ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"), ilc.Target(0.4))
    take, rlog = hardware.surrogate_run_trial(run, surrogate.level("mild"))
    rl = mocap.read_robot_log(rlog)
    ahead = mocap.write_robot_log(rlog.with_name("ahead_robot.csv"), dataclasses.replace(rl, t=rl.t + SHIFT_S))
    return run, take, rlog, ahead


def _errors(log, run):
    cfg = json.loads((run / "config.json").read_text())
    start = ilc.Start.from_config(cfg["start"])
    return ilc.summary_row(1, 1, log, start.target_state(ilc.Target(0.4)), ilc.Schedule.of(start.command).n, None)


def test_synchronised_clocks_the_offset_is_found_applied_and_stated(trial_files):
    run, take, rlog, _ = trial_files
    tk, rl = mocap.read_take(take, "Robot"), mocap.read_robot_log(rlog)
    found = clock.find_offset(tk, rl)
    assert abs(found.offset_s) < 0.003 and found.mismatch_m < 0.002  # the estimate's own error: a few ms (mocap.clock)
    start = ilc.Start.from_run(run)
    tol = hardware.loop.clock_tolerance(start, ilc.Target(0.4), ilc.ILCConfig())
    v = start.target_state(ilc.Target(0.4))[-1, 3]  # the reference's forward speed at N: 0.87 m/s
    assert 0.8 < v < 1.0 and tol == pytest.approx(0.25 * 0.01 / v)  # a quarter of 1 cm at that speed: 2.9 ms
    log = mocap.build_trial_log(tk, rl, clock_tolerance_s=tol)
    c = log.meta["clock"]
    assert c["source"] == "found" and c["offset_s"] == pytest.approx(found.offset_s, abs=1e-4)
    assert c["tolerance_s"] == tol and c["uncertainty_s"] <= tol
    assert "found from the data" in clock.ClockOffset(**c).statement()
    # the default's error on these synchronised clocks moves e_x by about a quarter of its tolerance at most
    exact = _errors(mocap.build_trial_log(tk, rl, offset_s=0.0), run)
    assert abs(_errors(log, run)["e_x_cm"] - exact["e_x_cm"]) < 0.3
    with pytest.raises(clock.ClockError, match=rf"{take} and {rlog}: the clock offset found from the data, .* is "
                                               r"uncertain by \+-\d\.\d ms, more than the clock tolerance 0\.1 ms"):
        mocap.build_trial_log(tk, rl, clock_tolerance_s=1e-4)


def test_a_clock_off_by_200_ms_is_found_and_applied_and_a_given_offset_used_as_given(trial_files):
    run, take, rlog, ahead = trial_files
    tk, rl, rl_ahead = mocap.read_take(take, "Robot"), mocap.read_robot_log(rlog), mocap.read_robot_log(ahead)
    auto = mocap.build_trial_log(tk, rl_ahead)
    assert auto.meta["clock"]["source"] == "found" and auto.meta["clock"]["offset_s"] == pytest.approx(-SHIFT_S, abs=0.003)
    assert mocap.build_trial_log(tk, rl_ahead, offset_s="auto").meta["clock"] == auto.meta["clock"]
    ref = _errors(mocap.build_trial_log(tk, rl, offset_s=0.0), run)
    got = _errors(auto, run)
    for key, tol in (("e_x_cm", 0.3), ("e_z_cm", 0.5), ("e_theta_deg", 0.5)):
        assert got[key] == pytest.approx(ref[key], abs=tol)
    exact = _errors(mocap.build_trial_log(tk, rl_ahead, offset_s=-SHIFT_S), run)  # the true offset, given:
    for key in ("e_x_cm", "e_z_cm", "e_theta_deg"):  # the same trial as with synchronised clocks
        assert exact[key] == pytest.approx(ref[key], abs=1e-6)
    given = mocap.build_trial_log(tk, rl_ahead, offset_s=-SHIFT_S)
    assert given.meta["clock"]["source"] == "given" and not given.meta["clock"]["disagrees"]
    wrong = mocap.build_trial_log(tk, rl_ahead, offset_s=-0.1)  # an override is used, and flagged
    assert wrong.meta["clock"]["offset_s"] == -0.1 and wrong.meta["clock"]["disagrees"]
    assert "THEY DISAGREE" in clock.ClockOffset(**wrong.meta["clock"]).statement()


def test_ingest_and_next_trial_take_the_offset_options(trial_files, tmp_path, capsys):
    run, take, rlog, ahead = trial_files
    out = tmp_path / "t.npz"
    assert cli.main(["ingest", "--mocap", str(take), "--rigid-body", "Robot", "--robot-log", str(ahead),
                     "--marker-offset", "0", "0", "0", "--out", str(out)]) == 0
    cap = capsys.readouterr()
    line = json.loads(cap.out.strip().splitlines()[-1])
    assert line["clock"]["source"] == "found" and line["clock"]["offset_s"] == pytest.approx(-SHIFT_S, abs=0.003)
    assert "found from the data" in cap.err
    with pytest.raises(SystemExit):
        cli.main(["ingest", "--mocap", str(take), "--rigid-body", "Robot", "--offset-ms", "nan", "--out", str(out)])
    assert cli.main(["hw", "next-trial", str(run), "--mocap", str(take), "--robot-log", str(ahead),
                     "--offset-ms", "-200"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["clock_offset_ms"] == -200.0 and "as given" in cap.err
    log = trial_log.TrialLog.load(ilc.trial_path(run, 1))
    assert log.meta["clock"] == {**log.meta["clock"], "offset_s": -SHIFT_S, "source": "given", "disagrees": False}
