"""The learners (paper Sec. III-D): the three-stage ILC, its one-window ILC-MPC variant, the PD-type ILC, and the loop.

Where things are
----------------
* :mod:`.config` -- :class:`ILCConfig` (every setting); :mod:`.schedule` -- :class:`Schedule` (contact schedule,
  stage windows).
* :mod:`.start` -- :class:`Target`, :class:`Start` (a TO reference or a skill), :func:`export_skill`;
  :mod:`.transfer` -- what a skill carries to a new target.
* :mod:`.error_signal` -- the errors the learner uses (:func:`learning_errors`).
* :mod:`.constraints` -- one builder per constraint family of the QP.
* :mod:`.problem` -- the QP as data (:class:`QPProblem`) and its builder.
* :mod:`.knots` -- the same QP on the reference's 10 ms knot grid (the fast formulation, the default:
  ``ILCConfig.formulation = "knots"``), and :mod:`.knot_solve` -- its solve by constraint generation; the 1 ms QP of
  :mod:`.problem` stays the reference formulation and the paper's.
* :mod:`.solve` -- the solver call and the fallback policy.
* :mod:`.check` -- the independent check of a solution.
* :mod:`.update` -- one update (build, solve, check), the joint-reference change, the next command.
* :mod:`.sensitivity` -- Stage III's final sensitivity corrected from the run's history (window and ridge chosen on
  the tuning set), and :mod:`.loop`'s Stage III goal gain (tuning set).
* :mod:`.pd_type` -- the PD-type ILC baseline (a joint-torque feed-forward learned from joint errors).
* :mod:`.loop` -- the resumable trial loop over a pluggable trial source (:class:`TrialSource`): a simulated plant
  (:func:`jumpilc_core.sim.learn`) or a robot's files (:mod:`jumpilc_core.hardware`). The learner never builds a plant.
* :mod:`.runfolder` -- the files of a run folder.

Design
------
Data flow: reference or skill -> command (joint reference + force profile u_k) -> trial (simulated or hardware) ->
trial log -> :func:`ilc_update` -> u_{k+1}. The update is a pure function of the trial log, the current force
profile, the body reference and the stage; it never sees simulator state. It is the paper's compact QP (by default on
the reference's 10 ms knot grid, :mod:`.knots`) in a sparse lifted form (the SRB model's state changes as variables with its dynamics as equality rows), solved under an explicit
fallback policy and re-checked by independent code (:mod:`.check`) before it is used. The QP, every addition to the
paper's (each a switch of :class:`ILCConfig`; :meth:`ILCConfig.paper_literal` turns them all off) and the run folders
are described in ``docs/learner.md``.
"""

from . import transfer
from .check import check_force_profile, check_solution
from .config import STAGES, ILCConfig, ILCError
from .constraints import input_constraints, knee_constraints, reach_constraints, torque_bounds, torque_map
from .error_signal import body_errors, learning_errors
from .loop import METHODS, RunSetup, TrialSource, first_command, reached, run_trials, summary_row
from .problem import Layout, QPProblem, build_problem
from .runfolder import command_path, load_command, load_reports, save_command, trial_path
from .schedule import Schedule
from .start import Start, Target, export_skill
from .update import condensed_update, ilc_update, joint_reference_change, next_command

__all__ = ["STAGES", "ILCConfig", "ILCError", "Schedule", "Start", "Target", "export_skill", "body_errors",
           "learning_errors", "input_constraints", "knee_constraints", "reach_constraints", "torque_bounds",
           "torque_map", "Layout", "QPProblem", "build_problem", "check_force_profile", "check_solution",
           "ilc_update", "condensed_update", "joint_reference_change", "next_command", "METHODS", "RunSetup",
           "TrialSource", "first_command", "reached", "run_trials", "summary_row", "transfer",
           "command_path", "load_command", "load_reports", "save_command", "trial_path"]
