"""TODO: docstring of jumpilc_core.hardware."""
from .loop import (LEG_AXES, MotiveFiles, UpdateFailed, command_csv, init, next_trial, pending_trial, take_digest)
from .surrogate_robot import (motor_torque_estimate, surrogate_loop, surrogate_run_trial)
