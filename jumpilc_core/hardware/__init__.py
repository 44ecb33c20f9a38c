"""The file-driven hardware loop: command files out, motion capture and robot logs in (:mod:`.loop`); the surrogate
robot that answers those files in simulation (:mod:`.surrogate_robot`).
"""

from .loop import LEG_AXES, MotiveFiles, UpdateFailed, command_csv, init, next_trial, pending_trial, take_digest
from .surrogate_robot import motor_torque_estimate, surrogate_loop, surrogate_run_trial

__all__ = ["LEG_AXES", "MotiveFiles", "UpdateFailed", "command_csv", "init", "next_trial", "pending_trial",
           "take_digest", "motor_torque_estimate", "surrogate_loop", "surrogate_run_trial"]
