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


def test_synchronised_clocks_pass_the_check_and_the_offset_is_found_within_the_tolerance(trial_files):
    run, take, rlog, _ = trial_files
    tk, rl = mocap.read_take(take, "Robot"), mocap.read_robot_log(rlog)
    found, mismatch = clock.find_offset(tk, rl)
    assert abs(found) < 0.01 and mismatch < 0.002  # a few ms of bias (compliant ground), under 2 mm r.m.s.
    log = mocap.build_trial_log(tk, rl)
    assert log.meta["clock"]["source"] == "checked" and log.meta["clock"]["offset_s"] == 0.0
    assert log.meta["clock"]["found_s"] == pytest.approx(found, abs=1e-4)


def test_a_clock_off_by_200_ms_is_an_error_found_with_auto_and_overridden_as_given(trial_files):
    run, take, rlog, ahead = trial_files
    tk, rl, rl_ahead = mocap.read_take(take, "Robot"), mocap.read_robot_log(rlog), mocap.read_robot_log(ahead)
    with pytest.raises(ValueError, match=rf"{ahead}: the clocks disagree: .*pass --offset-ms -19\d"):
        mocap.build_trial_log(tk, rl_ahead)
    auto = mocap.build_trial_log(tk, rl_ahead, offset_s="auto")
    assert auto.meta["clock"]["source"] == "data" and auto.meta["clock"]["offset_s"] == pytest.approx(-SHIFT_S, abs=0.012)
    ref = _errors(mocap.build_trial_log(tk, rl), run)
    got = _errors(auto, run)
    # half the tolerances: "auto" is a few ms off on this plant (mocap.clock), about 0.1 cm of e_x per ms
    for key, tol in (("e_x_cm", 0.5), ("e_z_cm", 1.0), ("e_theta_deg", 1.0)):
        assert got[key] == pytest.approx(ref[key], abs=tol)
    exact = _errors(mocap.build_trial_log(tk, rl_ahead, offset_s=-SHIFT_S), run)  # the true offset, given:
    for key in ("e_x_cm", "e_z_cm", "e_theta_deg"):  # the same trial as with synchronised clocks
        assert exact[key] == pytest.approx(ref[key], abs=1e-6)
    given = mocap.build_trial_log(tk, rl_ahead, offset_s=-SHIFT_S)
    assert given.meta["clock"]["source"] == "given" and not given.meta["clock"]["disagrees"]
    wrong = mocap.build_trial_log(tk, rl_ahead, offset_s=-0.1)  # an override is used, and flagged
    assert wrong.meta["clock"]["offset_s"] == -0.1 and wrong.meta["clock"]["disagrees"]


def test_ingest_and_next_trial_take_the_offset_options(trial_files, tmp_path, capsys):
    run, take, rlog, ahead = trial_files
    out = tmp_path / "t.npz"
    assert cli.main(["ingest", "--mocap", str(take), "--rigid-body", "Robot", "--robot-log", str(ahead),
                     "--out", str(out)]) != 0
    err = capsys.readouterr().err
    assert "the clocks disagree" in err and str(ahead) in err and "--offset-ms -19" in err and not out.exists()
    assert cli.main(["ingest", "--mocap", str(take), "--rigid-body", "Robot", "--robot-log", str(ahead),
                     "--offset-ms", "auto", "--marker-offset", "0", "0", "0", "--out", str(out)]) == 0
    line = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert line["clock"]["source"] == "data" and line["clock"]["offset_s"] == pytest.approx(-SHIFT_S, abs=0.012)
    with pytest.raises(SystemExit):
        cli.main(["ingest", "--mocap", str(take), "--rigid-body", "Robot", "--offset-ms", "nan", "--out", str(out)])
    assert cli.main(["hw", "next-trial", str(run), "--mocap", str(take), "--robot-log", str(ahead),
                     "--offset-ms", "-200"]) == 0
    log = trial_log.TrialLog.load(ilc.trial_path(run, 1))
    assert log.meta["clock"] == {**log.meta["clock"], "offset_s": -SHIFT_S, "source": "given", "disagrees": False}
