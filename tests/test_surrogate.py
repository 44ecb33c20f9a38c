"""Surrogate specs as files (issue 15): round trip, refused fields and values, the paper level's gap (simulation)."""

import dataclasses
import json
import math
import warnings

import numpy as np
import pytest

from jumpilc_core import cli, hardware, ilc, sim, to
from jumpilc_core.io import mocap
from jumpilc_core.model import world
from jumpilc_core.sim import surrogate

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.mark.parametrize("level", sorted(surrogate.LEVEL_NAMES))
def test_spec_file_round_trip_through_the_cli(tmp_path, capsys, level):
    path = tmp_path / f"{level}.json"
    assert cli.main(["surrogate", "spec", "--level", level, "--out", str(path)]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["spec"] == str(path)
    d = json.loads(path.read_text())
    assert d["level"] == level and d["trunk_com_shift_m"] == list(surrogate.level(level).trunk_com_shift_m)
    assert surrogate.load(path) == surrogate.level(level)
    assert cli.main(["surrogate", "spec", "--level", level, "--out", str(path)]) == 1  # never overwritten
    assert "exists" in capsys.readouterr().err


def test_cli_level_names_are_the_modules():
    from jumpilc_core.cli import hardware_loop

    assert set(hardware_loop.LEVEL_NAMES) == set(surrogate.LEVEL_NAMES)


def test_mild_level_is_the_issue_6_surrogate():
    mild = surrogate.level("mild").plant_config(ilc.Target(0.6))
    assert mild.ground == world.Ground(1.2e4, 2.0e3) and mild.latency_steps == 3
    assert mild.motor_torque_scale == 1.0 and mild.gear_efficiency == 1.0 and mild.battery_voltage is None
    assert dict(mild.robot.mass_scale) == {"trunk": 1.08} and mild.robot.calf_length_delta == -0.005


def test_the_tuning_level_differs_from_both_table_surrogates_in_every_source():
    tuning_gap, paper, mild = (surrogate.level(n) for n in ("tuning", "paper", "mild"))
    assert set(surrogate.TUNING_GAP) == set(surrogate.PLANT_SOURCES) - {"ground_friction"}
    for name, value in surrogate.TUNING_GAP.items():
        assert getattr(tuning_gap, name) == value, name
        assert value != getattr(paper, name) and value != getattr(mild, name), name
    plant = tuning_gap.plant_config(ilc.Target(0.45))
    assert plant.motor_torque_scale == 0.9 and plant.gear_efficiency == 0.8 and plant.latency_steps == 2
    assert plant.battery_voltage == 20.0 and plant.ground.stiffness == 1.5e4


def _spec(tmp_path, **changes):
    d = surrogate.level("mild").to_dict() | changes
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(d))
    return path


def test_unknown_and_missing_fields_are_named(tmp_path):
    with pytest.raises(ValueError, match=r"spec\.json: unknown field\(s\) ground_stiffness, latency_ms"):
        surrogate.load(_spec(tmp_path, latency_ms=3, ground_stiffness=1e4))
    d = surrogate.level("mild").to_dict()
    del d["battery_voltage_v"]
    (tmp_path / "short.json").write_text(json.dumps(d))
    with pytest.raises(ValueError, match=r"short\.json: missing field\(s\) battery_voltage_v"):
        surrogate.load(tmp_path / "short.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"bad\.json: not valid JSON"):
        surrogate.load(tmp_path / "bad.json")


@pytest.mark.parametrize("field, value, message", [
    ("motor_torque_scale", 0.0, r"motor_torque_scale must be in \(0, 1.5\], got 0.0"),
    ("gear_efficiency", 1.2, "gear_efficiency must be in"),
    ("battery_voltage_v", -3.0, "battery_voltage_v must be in"),
    ("latency_s", 0.0025, "whole number of 1 ms"),
    ("ground_k_npm", "stiff", "ground_k_npm must be a finite number, got 'stiff'"),
    ("joint_friction_nm", -0.1, "joint_friction_nm must be in"),
    ("trunk_com_shift_m", [0.01, 0.0], r"trunk_com_shift_m must be \[x, y, z\]"),
    ("seed", True, "seed must be an integer"),
    ("mocap_occlusion_rate", 0.5, r"mocap_occlusion_rate must be in \[0, 0.5\)"),
])
def test_bad_values_are_refused_naming_file_and_field(tmp_path, field, value, message):
    with pytest.raises(ValueError, match=message) as e:
        surrogate.load(_spec(tmp_path, **{field: value}))
    assert str(e.value).startswith(str(tmp_path / "spec.json"))


def test_nan_is_refused():
    with pytest.raises(ValueError, match="latency_s must be a finite number, got nan"):
        surrogate.Surrogate(latency_s=math.nan)


def test_motor_sources_act_in_the_plant_only():
    """Weaker motors, gear losses and battery sag change the applied torque, never the command."""
    pc = surrogate.Surrogate(motor_torque_scale=0.85, gear_efficiency=0.75, battery_voltage_v=19.5).plant_config(
        ilc.Target(0.4))
    plant = sim.Plant(pc)
    np.testing.assert_allclose(pc.motor_torque_limit, 0.85 * 33.5)
    assert pc.motor_voltage == 19.5
    qd = np.full(12, 2.0)
    tau = plant.apply_motor_model(np.full(12, 10.0), qd)  # driving: gear losses apply
    np.testing.assert_allclose(tau, 0.75 * 10.0)
    tau = plant.apply_motor_model(np.full(12, -10.0), qd)  # braking: no gear loss
    np.testing.assert_allclose(tau, -10.0)
    lo, hi = plant.motor_limits(np.zeros(12))
    assert hi.max() == pytest.approx(0.85 * 33.5)
    nominal = sim.Plant(sim.plant_for(ilc.Target(0.4)))
    np.testing.assert_allclose(nominal.apply_motor_model(np.full(12, 10.0), qd), 10.0)


def test_a_run_refuses_a_second_spec(tmp_path, capsys):
    ref = tmp_path / "fwd40.npz"
    to.reference(0.4, 0.0, out=ref)
    run = tmp_path / "hw"
    hardware.init(run, ilc.Start.from_reference(ref), ilc.Target(0.4))
    spec = tmp_path / "paper.json"
    surrogate.save(surrogate.level("paper"), spec, "paper")
    assert cli.main(["surrogate", "run-trial", str(run), "--surrogate", str(spec)]) == 0
    assert json.loads((run / "surrogate.json").read_text())["gear_efficiency"] == surrogate.level("paper").gear_efficiency
    take = json.loads(capsys.readouterr().out.strip().splitlines()[-1])["mocap"]
    hardware.next_trial(run, take, run / "incoming" / "trial_001_robot.csv", "Robot")
    with pytest.raises(ValueError, match="another surrogate spec.*gear_efficiency"):
        hardware.surrogate_run_trial(run, surrogate.level("mild"))


def test_the_committed_hardware_regime_meets_the_calibrations_observations(tmp_path):
    """Issue 41, item 1: the forward 40 cm jump learned in simulation from the lab's reference (today's code) lands at
    15-23 cm on its first trial on the committed ``paper`` level (the paper: 19 cm) with a landing angle under 10 deg;
    on the model it lands within 3 cm of 40; the calibrated source's range ends still meet both observations."""
    from jumpilc_core.experiments import calibration

    skill = ilc.Start.from_skill(calibration.skill(tmp_path))
    obs = calibration.observations()
    spec_file = surrogate.hardware_calibration()
    row = calibration.first_trial(skill, surrogate.level("paper"))
    assert calibration.fits(row, obs), row
    assert abs(calibration.first_trial(skill, calibration.base_spec())["landing_x_m"] - 0.4) < 0.03
    for name, (lo, hi) in spec_file["ranges"].items():
        for v in (lo, hi):
            assert calibration.fits(calibration.first_trial(skill, dataclasses.replace(surrogate.level("paper"),
                                                                                       **{name: v})), obs), (name, v)
    assert set(spec_file["sources"]) <= set(calibration.CANDIDATES) and spec_file["reasons"]


def test_the_surrogates_robot_log_reports_the_drivers_torque_estimate_not_the_joints(tmp_path):
    """A driver estimates torque from its motor current: it does not see the gear losses (A1's tauEst)."""
    ref = tmp_path / "fwd40.npz"
    to.reference(0.4, 0.0, out=ref)
    run = tmp_path / "hw"
    start = ilc.Start.from_reference(ref)
    hardware.init(run, start, ilc.Target(0.4))
    spec = surrogate.level("paper")
    _, robot_csv = hardware.surrogate_run_trial(run, spec)
    reported = mocap.read_robot_log(robot_csv)
    log = sim.run_trial(sim.Plant(spec.plant_config(ilc.Target(0.4))), start.command, 1.5)  # the same trial again
    driving = log.tau_applied * log.qd > 0
    assert driving.mean() > 0.2
    np.testing.assert_allclose(reported.tau[driving] * spec.gear_efficiency, log.tau_applied[driving], atol=2e-3)
    np.testing.assert_allclose(reported.tau[~driving], log.tau_applied[~driving], atol=2e-3)
