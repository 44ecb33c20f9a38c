"""Issue 16: with filtered MoCap velocities, MoCap noise moves the learner's error at t = N by under a quarter tolerance."""

import dataclasses
import shutil
import warnings

import numpy as np
import pytest

from jumpilc_core import experiments, hardware, ilc
from jumpilc_core.io import mocap
from jumpilc_core.sim import surrogate

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.mark.parametrize("level", ["mild", "paper"])
def test_mocap_noise_moves_the_learners_final_error_by_under_a_quarter_tolerance(tmp_path, level):
    spec = surrogate.level(level)
    clean = dataclasses.replace(spec, mocap_noise_pos_m=0.0, mocap_noise_rot_deg=0.0, mocap_occlusion_rate=0.0)
    assert spec.mocap_noise_pos_m > 0 and spec.mocap_noise_rot_deg > 0
    start, target = ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"), ilc.Target(0.4)
    body, sched, cfg = start.target_state(target), ilc.Schedule.of(start.command), ilc.ILCConfig()
    quarter = 0.25 * np.array([cfg.tol_x, cfg.tol_z, cfg.tol_pitch])
    errors = {}
    for name, sur in (("clean", clean), *((f"seed {s}", dataclasses.replace(spec, seed=s)) for s in (1, 2, 3))):
        run = tmp_path / name.replace(" ", "_")
        hardware.init(run, start, target)
        take, rlog = hardware.surrogate_run_trial(run, sur)
        log = mocap.build_trial_log(mocap.read_take(take, "Robot"), mocap.read_robot_log(rlog))
        errors[name] = ilc.learning_errors(log, body, sched.n)[sched.n, :3]
        shutil.rmtree(run)
    for name, e in errors.items():
        diff = np.abs(e - errors["clean"])
        assert np.all(diff < quarter), (level, name, diff / quarter)
