"""The rows the 1 kHz loop passes: one sensor row in, one command row out (column layouts), and the phase labels.

The same rows serve the simulator (:mod:`jumpilc_core.sim`) and a robot; the compiled kernels index them by these
columns.
"""

from __future__ import annotations


PHASES = ("all-leg contact", "rear-leg contact", "flight", "landed")

# one sensor row: trunk origin position (3), quaternion w,x,y,z (4), world linear velocity of the
# origin (3), world angular velocity (3), q (12), qd (12), ground force per foot (4 x 3)
SENSOR_LAYOUT = {"pos": (0, 3), "quat": (3, 7), "linvel": (7, 10), "angvel": (10, 13), "q": (13, 25),
                 "qd": (25, 37), "foot_force": (37, 49)}
SENSOR_SIZE = 49
# one command row: tau_pd (12), tau_ff (12), tau_cmd (12), u (front x, front z, rear x, rear z), phase, and what a
# robot's motor drivers receive (a Unitree LowCmd: per motor q, dq, Kp, Kd; tau is tau_ff): the PD set-points and
# gains, so that a plant with a command latency can close the PD on its own, present joint state (sim._motor_pd_kernel)
COMMAND_LAYOUT = {"tau_pd": (0, 12), "tau_ff": (12, 24), "tau_cmd": (24, 36), "u": (36, 40), "phase": (40, 41),
                  "q_des": (41, 53), "qd_des": (53, 65), "kp": (65, 77), "kd": (77, 89)}
COMMAND_SIZE = 89
CMD_TAU_FF, CMD_Q_DES, CMD_QD_DES, CMD_KP, CMD_KD = (COMMAND_LAYOUT[k][0] for k in ("tau_ff", "q_des", "qd_des", "kp", "kd"))
"""First columns of the row's feed-forward and LowCmd parts (the compiled kernels index the row with them)."""


