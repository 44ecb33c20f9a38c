"""The robot's 1 kHz jump controller: joint PD on the reference plus the contact-force feed-forward (paper App. B).

* :mod:`.layout` -- the sensor and command rows the loop passes, and the phase labels.
* :mod:`.command` -- :class:`JumpCommand`, what one trial executes, and the joint reference played at each instant.
* :mod:`.controller` -- :class:`ControllerConfig` (gains, swing lead, landing) and :class:`JumpController`.
* :mod:`.kernels` -- the compiled inner loop (numba), shared by the simulator and a robot.
* :mod:`.handset` -- a hand-set jump for demos and benchmarks.
"""

from .command import JumpCommand, reference_at, reference_clock
from .controller import ControllerConfig, JumpController
from .handset import handset_jump, sagittal_reference_from_keyframes
from .kernels import control_kernel, feedforward_torques, leg_jacobian
from .layout import (CMD_KD, CMD_KP, CMD_QD_DES, CMD_Q_DES, CMD_TAU_FF, COMMAND_LAYOUT, COMMAND_SIZE, PHASES,
                     SENSOR_LAYOUT, SENSOR_SIZE)

__all__ = ["JumpCommand", "reference_at", "reference_clock", "ControllerConfig", "JumpController", "handset_jump",
           "sagittal_reference_from_keyframes", "control_kernel", "feedforward_torques", "leg_jacobian", "CMD_KD",
           "CMD_KP", "CMD_QD_DES", "CMD_Q_DES", "CMD_TAU_FF", "COMMAND_LAYOUT", "COMMAND_SIZE", "PHASES",
           "SENSOR_LAYOUT", "SENSOR_SIZE"]
