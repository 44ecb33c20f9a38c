"""Simulated learning runs: the learner's trial loop (:func:`jumpilc_core.ilc.run_trials`) fed by a MuJoCo plant.

The robot's controller runs on the nominal model; only the plant carries the mis-modelling; the learner reads
the trial logs only (:class:`SimulatedTrials`). :func:`learn` writes and resumes a run folder.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from .. import control
from ..ilc import ILCConfig, ILCError, Schedule, Start, Target, command_path, load_reports, save_command, transfer
from ..ilc.loop import METHODS, RunSetup, first_command, run_trials
from ..io import files, trial_log
from .plant import Plant, plant_for
from .rollout import run_trial


@dataclass
class SimulatedTrials:
    """Trials on a simulated plant (MuJoCo), the controller in the loop; labelled simulation."""

    plant_config: object
    controller_config: control.ControllerConfig
    duration: float
    meta: dict = field(default_factory=dict)
    name: str = "simulation"
    _plant: object = None
    deterministic: bool = True  # the plant reset at each trial: a trial is a function of its command (ilc.loop)

    def trial(self, k: int, command: control.JumpCommand) -> trial_log.TrialLog:
        """Simulate trial k (one plant for the whole run, reset at each trial)."""
        if self._plant is None:
            self._plant = Plant(self.plant_config)
        return run_trial(self._plant, command, self.duration, self.controller_config, meta={**self.meta, "trial": k})

    def command_csv(self, command: control.JumpCommand) -> None:
        """No command file: the simulator reads the command directly."""
        return None


# ============================================================================================
# Simulated learning
# ============================================================================================
def _check_config(out: Path, config: dict) -> None:
    """Write ``config.json``, or refuse a folder that holds a run with a different configuration."""
    cfg_path = out / "config.json"
    if cfg_path.exists():
        old = files.read_json(cfg_path)
        old_cmp = {k: v for k, v in old.items() if k != "code_version"}
        if files.to_json(old_cmp) != files.to_json(config):
            raise ILCError(f"{out} holds a run with a different configuration; use another --out")
    else:
        files.atomic_write_json(cfg_path, {**config, "code_version": files.code_version()})


def learn(start: Start, target: Target, out: str | Path, plant_config=None, cfg: ILCConfig | None = None,
          controller_config: control.ControllerConfig | None = None, max_trials: int = 20,
          duration: float = 1.5, method: str = "proposed", on_trial=None, pd_config=None,
          stop_when_reached: bool = True, learn_at_target: bool = False) -> dict:
    """Run (or resume) a simulated learning run into folder ``out``; return its summary dict.

    ``method``: one of :data:`METHODS` ("ilc-mpc" forces ``cfg.stages = "whole"``; "pd-ilc" learns
    a joint-torque feed-forward with ``pd_config``, a :class:`jumpilc_core.ilc.pd_type.PDILCConfig`).
    ``on_trial(row)`` is called after each trial (progress reporting). With ``stop_when_reached``
    False the run goes on to ``max_trials`` (the comparison tables report trials 1, 5, ..., 20);
    ``reached_at_trial`` is still the first trial within the tolerances; a trial within them is followed by the
    same command (``learn_at_target`` False, the paper's schedule: :func:`jumpilc_core.ilc.loop.run_trials`).
    """
    from ..ilc import pd_type

    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; one of {', '.join(METHODS)}")
    out = Path(out)
    cfg = cfg or ILCConfig()
    if method == "ilc-mpc":
        cfg = dataclasses.replace(cfg, stages="whole")
    pd_config = pd_config or pd_type.PDILCConfig()
    plant_config = plant_config or plant_for(target, params=start.robot_params)
    if plant_config.robot.nominal() != start.robot_params.nominal():
        raise ILCError(f"the plant is a {plant_config.robot.name!r} but {start.source} is for the robot "
                       f"{start.robot_params.name!r}; build the plant with plant_for(..., params=start.robot_params)")
    controller_config = controller_config or control.ControllerConfig()
    out.mkdir(parents=True, exist_ok=True)
    start, cfg, transferred = transfer.start_for(start, target, out, cfg)
    config = {"method": method, "target": target.to_dict(), "start": start.copy_into(out),
              "plant": plant_config.to_dict(), "ilc": cfg.to_dict(), "controller": controller_config.to_dict(),
              "duration_s": duration}
    if method == "pd-ilc":
        config["pd_ilc"] = pd_config.to_dict()
    if transferred is not None:
        config["transfer"] = transferred
    _check_config(out, config)
    sched = Schedule.of(start.command)
    if not command_path(out, 1).exists():  # absent or half-written (killed before the npz): same content
        cmd1, report0 = first_command(start, target, cfg, method)
        if report0 is not None:  # the update before trial 1 (from the skill's own last trial)
            files.atomic_write_json(out / "updates.json", {**load_reports(out), "0": report0}, overwrite=True)
        save_command(out, 1, cmd1, sched, overwrite=True)
    source = SimulatedTrials(plant_config, controller_config, duration, {"run": str(out), "method": method})
    return run_trials(out, RunSetup(start, target, cfg, method, pd_config), source, max_trials,
                      stop_when_reached=stop_when_reached, on_trial=on_trial, learn_at_target=learn_at_target)


def warm_up(trials: int = 3) -> float:
    """Compile every numba kernel a learning run uses into numba's on-disk cache; the seconds it took.

    A ``trials``-trial run of the committed forward 60 cm reference on the nominal plant, in a temporary folder that is
    then removed, once with each formulation of the update (:data:`jumpilc_core.ilc.config.FORMULATIONS`): the plant,
    the controller, the update's and the check's kernels, at the argument types of a real run, and both knot-QP
    active sets (:func:`jumpilc_core.ilc.knot_solve.compile_kernels`: a short run may never need the QR one). ``make
    setup`` calls it,
    so a learning run's first update is not its compilation (a few seconds per kernel on a fresh clone).
    """
    import tempfile
    import time

    from ..ilc import knot_solve
    from ..ilc.config import FORMULATIONS

    t0 = time.perf_counter()
    knot_solve.compile_kernels()
    with tempfile.TemporaryDirectory() as tmp:
        start = Start.from_reference(transfer.REFERENCES / "fwd60.npz")
        for formulation in FORMULATIONS:
            learn(start, Target(0.6), Path(tmp) / formulation, cfg=dataclasses.replace(ILCConfig(), formulation=formulation),
                  max_trials=trials, stop_when_reached=False)
    return time.perf_counter() - t0
