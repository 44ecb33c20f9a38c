"""TODO: docstring of jumpilc_core.sim."""
from .learning import (SimulatedTrials, learn)
from .plant import (BOX_FOOT_CONAFFINITY, GROUND_CONAFFINITY, Measurement, Plant, PlantConfig, build_model, plant_for, sagittal_to_joints)
from .rollout import (run_trial)
