"""TODO: docstring of jumpilc_core.control."""
from .command import (JumpCommand, reference_at, reference_clock)
from .controller import (ControllerConfig, JumpController)
from .handset import (handset_jump, sagittal_reference_from_keyframes)
from .kernels import (control_kernel, feedforward_torques, leg_jacobian)
from .layout import (CMD_KD, CMD_KP, CMD_QD_DES, CMD_Q_DES, CMD_TAU_FF, COMMAND_LAYOUT, COMMAND_SIZE, PHASES, SENSOR_LAYOUT, SENSOR_SIZE)
