"""The one declared tuning set: its tasks and plants, the candidates the studies sweep, and the criterion.

Every tuned value is chosen on these tasks only (:mod:`jumpilc_core.experiments.tuning`); they are disjoint from every
Table I and Table II task and plant (a test checks it).
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from .. import control, ilc, sim
from ..ilc import config


TUNING_REFERENCES = {"fwd55": (0.55, 0.0), "box45x15": (0.45, 0.15)}
"""TO references of the tuning set (``data/references/<name>.npz``, ``make references``): name -> (x, z) m."""
LAB_TUNING_REFERENCES = {"lab_fwd20": (0.2, 0.0), "lab_fwd30": (0.3, 0.0), "lab_fwd80": (0.8, 0.0)}
"""The paper's lab's references of the tuning set (``data/references/<name>.npz``, ``make lab-references``): the
lab's flat jumps no table uses (issue 41: its d40, d60 and h20_d60 files are table inputs): name -> (x, z) m."""


@dataclass(frozen=True)
class TuningTask:
    """A tuning task: target (m) and start: "skill", the learned forward 40 cm jump; "reference", its TO reference;
    "plant_skill", the forward 40 cm jump learned again on the task's own (gap) plant from the skill (Stage III), as
    Table II's surrogate rows start from the 40 cm jump learned on the surrogate (:data:`START_TEXT`)."""

    name: str
    x: float
    z: float
    start: str
    reference: str | None = None  # a key of TUNING_REFERENCES or LAB_TUNING_REFERENCES for start == "reference"
    ground: str = "hard"
    max_trials: int = 10
    payload_kg: float = 0.0
    plant: str = "nominal"  # or a surrogate level whose robot-side sources and ground the plant has (simulation state)

    @property
    def target(self) -> ilc.Target:
        """The learner's target."""
        return ilc.Target(self.x, self.z)


TUNING_TASKS = (
    TuningTask("forward 45 cm from the 40 cm jump", 0.45, 0.0, "skill"),
    TuningTask("forward 55 cm from the 40 cm jump", 0.55, 0.0, "skill"),
    TuningTask("forward 70 cm from the 40 cm jump", 0.70, 0.0, "skill"),
    TuningTask("box (45, 15) cm from the 40 cm jump", 0.45, 0.15, "skill"),
    TuningTask("box (55, 30) cm from the 40 cm jump", 0.55, 0.30, "skill"),
    TuningTask("forward 55 cm from the 40 cm jump, soft ground", 0.55, 0.0, "skill", ground="soft"),
    TuningTask("forward 40 cm with a 2 kg payload from the 40 cm jump", 0.40, 0.0, "skill", payload_kg=2.0),
    TuningTask("forward 55 cm from scratch", 0.55, 0.0, "reference", "fwd55", "hard", 20),
    TuningTask("forward 55 cm from scratch, soft ground", 0.55, 0.0, "reference", "fwd55", "soft", 20),
    TuningTask("box (45, 15) cm from scratch", 0.45, 0.15, "reference", "box45x15", "hard", 20),
    TuningTask("forward 45 cm from the 40 cm jump, tuning gap", 0.45, 0.0, "skill", plant="tuning"),
    TuningTask("box (45, 15) cm from the 40 cm jump, tuning gap", 0.45, 0.15, "skill", plant="tuning"),
    TuningTask("forward 55 cm from scratch, tuning gap", 0.55, 0.0, "reference", "fwd55", max_trials=20, plant="tuning"),
    TuningTask("forward 55 cm from the 40 cm jump learned on the tuning gap", 0.55, 0.0, "plant_skill", plant="tuning"),
    TuningTask("box (45, 15) cm from the 40 cm jump learned on the tuning gap", 0.45, 0.15, "plant_skill",
               plant="tuning"),
    TuningTask("forward 20 cm from the lab's reference", 0.2, 0.0, "reference", "lab_fwd20", "hard", 20),
    TuningTask("forward 30 cm from the lab's reference", 0.3, 0.0, "reference", "lab_fwd30", "hard", 20),
    TuningTask("forward 80 cm from the lab's reference", 0.8, 0.0, "reference", "lab_fwd80", "hard", 20),
    TuningTask("forward 30 cm with a 2 kg payload from the lab's reference", 0.3, 0.0, "reference", "lab_fwd30", "hard",
               20, payload_kg=2.0),
)
"""The one tuning set (every tuned value is chosen on it and on nothing else)."""
SKILL = "fwd40"
"""The simple jump the skill tasks start from."""
START_TEXT = {"skill": "learned 40 cm jump (Stage III)", "reference": "TO reference",
              "plant_skill": "40 cm jump learned on this plant from the learned one (Stage III)"}
"""How :func:`markdown` names each start of a tuning task."""
BASELINE_TASKS = tuple(t for t in TUNING_TASKS if t.start == "reference" and t.reference in TUNING_REFERENCES)
"""The tuning tasks the baselines are tuned on (they learn from our TO's reference; the lab's tuning references, added
in issue 41, are not among them yet)."""
SKILL_TASKS = tuple(t for t in TUNING_TASKS if t.start == "skill")
"""The tuning tasks that start from the learned 40 cm jump (the paper's transfer is tuned on them)."""

QU_CANDIDATES = (1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9)
"""Q^u per 1 ms sample: the paper's 1e-5, 1e-6 (the paper's value read per 10 ms sample) and others."""
CONTROLLER_CANDIDATES = {"takeoff_guard": (False, True), "swing_lead": (0.0, 0.02, 0.04, 0.06, 0.08, 0.1),
                         "kd_land": (5.0, 2.0, 10.0, 20.0), "kp_land": (100.0, 50.0, 200.0)}
"""Controller values swept before the learner's (s; ``ControllerConfig`` fields), in this order."""
TRANSFER_CANDIDATES = {"transfer": config.TRANSFERS, "skill_prior": (True, False)}
"""What a run from a skill starts from (``ILCConfig.transfer``, :mod:`jumpilc_core.ilc.transfer`) and whether its trial
1 is already an update from the skill's own trial (``skill_prior``; adopted in issue 15 with runs on a table's plant,
chosen again here on the tuning set alone, issue 41), swept next."""
STAGE_CANDIDATES = {"stage1_trials": (5, 1, 2, 3), "stage2_trials": (5, 1, 2, 3)}
"""Trials of Stage I, then of Stage II, in a run from scratch (the paper's are 5 and 5), swept after the transfer."""
ILC_CANDIDATES = {"stance_trust": (0.01, 0.05, 0.2, 0.5), "reach_margin": (0.001, 0.003, 0.01, 0.02),
                  "knee_margin": (0.002, 0.005, 0.01), "history_trials": (0, 3, 5), "history_ridge": (10.0, 20.0, 40.0),
                  "history_max_gain": (2.0, 1.5, 4.0),
                  "goal_gain": ((1.0, 1.0, 1.0), (1.0, 1.0, 1.5), (1.0, 1.0, 2.0), (1.5, 1.5, 1.5),
                                (1.0, 1.5, 1.5), (1.5, 1.0, 1.5))}
"""The other ILC values, swept one after the other, each at the values chosen before it (coordinate descent)."""
PD_GAINS = tuple(itertools.product((5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0), (0.0, 0.05, 0.1, 0.5)))
"""(L_p, L_d) of the PD-type ILC."""
MPC_WEIGHTS = tuple(itertools.product((50.0, 200.0, 1000.0), (1e-5, 1e-4, 1e-3)))
"""(position weight, R) of the SRB-MPC."""
TUNED_ILC_FIELDS = (*TRANSFER_CANDIDATES, *STAGE_CANDIDATES, "qu", *ILC_CANDIDATES)
"""The learner's values :func:`ilc_study` chooses, in its order."""
UNREACHED_PENALTY = 5
BAD_TRIAL_PENALTY = 3


def split_controller(values: dict) -> tuple[dict, dict]:
    """``values`` (field -> value) as (the controller's fields, the learner's fields)."""
    return ({k: v for k, v in values.items() if k in CONTROLLER_CANDIDATES},
            {k: v for k, v in values.items() if k not in CONTROLLER_CANDIDATES})


def configs(changes: dict, base: ilc.ILCConfig | None = None) -> tuple[ilc.ILCConfig, control.ControllerConfig]:
    """The learner's and the controller's settings of a candidate (its changes on ``base`` and the code's controller)."""
    ctrl, rest = split_controller(changes)
    return (dataclasses.replace(base or ilc.ILCConfig(), **rest),
            dataclasses.replace(control.ControllerConfig(), **ctrl))


def _plant(task: TuningTask, copy: int = 0):
    """A tuning task's plant; ``copy`` > 0: its seeded perturbed copy (:func:`perturbed`)."""
    from ..model import world
    from ..sim import surrogate

    if task.plant != "nominal":  # the gap plant's ground replaces the task's
        plant = dataclasses.replace(surrogate.level(task.plant).plant_config(task.target),
                                    payload=world.Payload(task.payload_kg) if task.payload_kg > 0 else None)
    else:
        plant = sim.plant_for(task.target, ground=world.Ground.named(task.ground), payload_kg=task.payload_kg)
    return perturbed(plant, copy)


PERTURBATION = {"trunk_mass": 0.03, "ground_stiffness": 0.15, "joint_friction": 0.3}
"""Relative half-widths of the uniform draws of a plant's perturbed copy (:func:`perturbed`)."""


def perturbed(plant, copy: int):
    """Copy ``copy`` of a plant config: 0, the plant itself; otherwise its trunk mass, ground stiffness and joint
    friction (none on the model) each scaled by 1 + a uniform draw within :data:`PERTURBATION`, seeded by ``copy``
    (the same draws for every plant of one copy). The tuning study's noise is measured on such copies
    (``studies/tuning_noise.py``, :func:`choice_margin`)."""
    if copy == 0:
        return plant
    a, b, c = np.random.default_rng(copy).uniform(-1.0, 1.0, 3) * list(PERTURBATION.values())
    scale = dict(plant.robot.mass_scale)
    scale["trunk"] = scale.get("trunk", 1.0) * (1 + a)
    return dataclasses.replace(plant, robot=plant.robot.replace(mass_scale=tuple(scale.items())),
                               ground=dataclasses.replace(plant.ground, stiffness=plant.ground.stiffness * (1 + b)),
                               joint_friction=plant.joint_friction * (1 + c))


CHOICE_NOISE_PER_TASK = 1.0
"""The spread (standard deviation) of one tuning task's cost difference between two candidates over seeded perturbed
copies of the plants (``studies/tuning_noise.py``; module docstring, criterion)."""


def choice_margin(n_tasks: int) -> float:
    """By how much a candidate's cost must be lower than the code's value's over ``n_tasks`` tasks to replace it: the
    noise of such a difference, :data:`CHOICE_NOISE_PER_TASK` x sqrt(n_tasks) (module docstring, criterion)."""
    return CHOICE_NOISE_PER_TASK * float(np.sqrt(n_tasks))


