"""Full-body 2D trajectory optimisation of a jump (paper Sec. III-C) with CasADi + IPOPT.

Design (Crocoddyl's split: a model, a problem, a solver, a result), one module per concept
------------------------------------------------------------------------------------------
* :mod:`.dynamics` — :class:`SagittalDynamics`, the 7-DoF sagittal A1 (x, z, pitch, front hip/knee,
  rear hip/knee; left and right legs lumped) as CasADi expressions, derived by Newton-Euler from the
  parameters of :func:`jumpilc_core.model.robot.sagittal_model` (the one robot source): M(q) a + h(q, v),
  M = d(ID)/da, h = ID(q, v, 0). Tests compare them and the foot Jacobians with Pinocchio. The NLP
  uses the inverse dynamics directly (compact, no matrix inverse).
* :mod:`.task` — :class:`JumpTask`, what to jump: forward distance x of the trunk CoM and height z of
  the landing surface (0: flat ground; z > 0: a box whose top the four feet land on), final pitch;
  :class:`TOConfig`, the problem's knobs: phases N_dc, N_sc, N_fl at dt = 10 ms (defaults 0.4 s,
  0.2 s, 0.4 s: about 400 ms of flight), postures, limits, weights, IPOPT options; the postures, the
  box of a task (:func:`box_for`) and the contact schedule.
* :mod:`.problem` — the NLP (semi-implicit Euler transcription) as SX expressions with bounds:
  M(q_k)(v_{k+1}-v_k)/dt + h(q_k, v_k) = S tau_k + J_c(q_k)^T f_k, q_{k+1} = q_k + dt v_{k+1}.
  Constraints: initial configuration at rest; stance feet fixed on the ground, swing feet and flight
  without force; final trunk x, z, pitch and the pre-landing joint posture; joint angle, speed
  and torque limits of the robot's URDF per joint kind (A1: 21 rad/s, 33.5 N*m per motor, doubled for a
  lumped pair), the torque's times ``TOConfig.torque_margin`` (an actuator margin; 1 by default); the motor voltage |rho*tau/2 + sigma*qd| <= the battery's (A1: 21.5 V) per motor; friction cone mu = 0.6 and f_z >= f_min on stance feet;
  clearance of feet, knees and trunk corners from the ground and the box. Cost: torque, torque and
  force rates (smoothness), joint speeds.
* :mod:`.solver` — :func:`solve`: IPOPT (MUMPS) on the problem, built once per configuration; warm
  start :func:`initial_guess`, a hand-made guess (crouch, extend, ballistic arc).
* :mod:`.result` — :class:`Reference`, the result at 10 ms and at 1 ms (linear interpolation): trunk
  CoM body trajectory p_d, pitch, joint q_d, qd_d, forces f_d per 2D leg (ground force on the robot),
  tau_d, schedule, solver status; :meth:`Reference.to_command` gives the controller's first-trial
  command; ``.npz`` + ``.json`` files.
* :mod:`.check` — :func:`check_reference` re-checks every constraint with independent code (Pinocchio,
  numpy); :func:`integrate` re-simulates the solution.
* :mod:`.cache` — :func:`reference`, the cached entry point: ``data/references/<name>.npz`` + ``.json``;
  the same inputs (task, config, the code of this package and the robot parameters) reuse the file.

Units: SI (m, rad, N, N*m, s). Forces ``f`` are (front x, front z, rear x, rear z).
"""

from .cache import reference, reference_digest
from .check import VIOLATIONS, check_reference, integrate
from .dynamics import SagittalDynamics
from .problem import TERRAIN_SHARPNESS, JumpProblem, build_problem
from .result import FORCE_COLS, JOINT_COLS, STATE_COLS, Reference
from .solver import initial_guess, solve
from .task import JumpTask, TOConfig, box_for, initial_posture, landing_posture

__all__ = ["FORCE_COLS", "JOINT_COLS", "STATE_COLS", "TERRAIN_SHARPNESS", "VIOLATIONS", "JumpProblem", "JumpTask",
           "Reference", "SagittalDynamics", "TOConfig", "box_for", "build_problem", "check_reference",
           "initial_guess", "initial_posture", "integrate", "landing_posture", "reference", "reference_digest",
           "solve"]
