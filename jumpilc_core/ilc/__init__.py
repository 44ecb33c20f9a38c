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
Data flow: reference or skill -> command (joint reference + force profile u_k) -> trial (simulated
or hardware) -> trial log -> :func:`ilc_update` -> u_{k+1}. The update is a pure function of the
trial log, the current force profile, the body reference and the stage; it never sees simulator state.

The QP (sparse lifted form, :mod:`.problem`). Variables: the free input changes Delta_u (stance
legs only, 1 ms, t < N_c) and the predicted state changes Delta_x_t of the SRB model
(:mod:`jumpilc_core.model.srb`) with Delta_x_{t+1} = A Delta_x_t + B_{k,t} Delta_u_t as equality rows. Cost:

    sum_{t in S_i} (e_{k,t} - Delta_x_t)^T Q^e (e_{k,t} - Delta_x_t) + sum_t Delta_u_t^T Q^u Delta_u_t,

e_{k,t} = x_ref,t - x_{k,t}, stage windows S1 = [1, N_c] (contact priority), S2 = [N_dc, N] (hybrid),
S3 = {N} (goal priority); 'whole' = [1, N] (the ILC-MPC baseline). It is the paper's compact QP
(W = 2(G^T Q^e G + Q^u), h = -2 G^T Q^e e) without forming G: eliminating Delta_x gives exactly that
QP (tested). Q^u is per 1 ms force sample, the paper's 1e-5 is 1e-5 in that unit (the one
convention: :mod:`.config`). Constraint families (:mod:`.constraints`): force bounds f_min <= f_z
<= f_max and friction |f_x| <= mu f_z on scheduled stance legs, zero force on swing legs and in
flight (those entries are not variables), per motor the feed-forward torque T_{k,t} u_{k+1}
(T = -J(q_{k,t})^T R_{k,t}^T / 2 per foot, the controller's map) within the torque limit and the
battery band at the measured joint speed [(-V - sigma qd)/rho, (V - sigma qd)/rho] ("torque/voltage"),
and, on Delta_x, leg reach and knee clearance; plus the SRB dynamics rows. Solved with PIQP (or
Clarabel, OSQP; each on a bounded iteration budget) under an explicit fallback policy
(:mod:`.solve`); every solution, of every family above, is then re-checked by independent code
that does not read the QP's matrices (:mod:`.check`), and a solution that fails any check at 1e-6
is refused. Each update's report and
summary row carry its ``qp_status``; summaries count them (``qp_status_counts``).

Additions to the paper's QP, each measured necessary on our MuJoCo plant and each switchable in
:class:`ILCConfig` (:meth:`ILCConfig.paper_literal` switches every one off and sets the paper's
Q^u: the paper's QP as written; where it is infeasible or unsolved the run says so and stops):

* **The joint reference follows the learned forces** (``follow_reference``). With the joint PD
  (Kp 100, Kd 2) tracking a fixed q_d, a commanded force change barely reaches the ground: the PD
  pins the stance kinematics, and the take-off is stroke-limited (studies/ilc_sensitivity.py: +10 N
  commanded on the rear legs gave -1.4 N measured; the learner then stalled at e.g. 5 cm and 6 deg
  off after 20 trials). So, with the force update, the stance legs' reference moves by Delta q: the
  SRB-predicted body change Delta x_t put over the feet where trial k measured them, through the
  URDF leg's inverse kinematics (:func:`joint_reference_change`; the offset fades out over 60 ms
  after each leg's scheduled lift-off). From a skill, the learner adapts the transferred joint
  reference along with the forces.
* **What a skill transfers** (``transfer``, :mod:`.transfer`): the paper reuses the skill's own
  command for every goal (``"skill"``); by the tuning set's choice, a run from a skill starts from
  the skill's learned correction (its command minus its own TO reference) on the new target's TO
  reference (``"correction"``, one TO solve of a few seconds per target). A run that learns from a
  skill's own command weighs the force change with ``skill_qu`` (chosen for the paper's transfer).
* **Leg workspace** (``reach_margin``, ``knee_margin``): the predicted stance motion keeps each
  stance foot within the leg's reach at the calf-joint limit (:func:`reach_constraints`) and each
  knee above the ground (:func:`knee_constraints`), both linearised at trial k. Without the first,
  the foot leaves the ground before the schedule and the fixed-schedule SRB model no longer holds;
  without the second, the deeper crouch that a longer or higher jump asks for puts the knees on the
  ground (box (50, 20) cm from the 40 cm skill: knee contact in all 8 trials it took).
* **Stance trust region** (``stance_trust``): a small weight on the predicted stance-motion change
  (x, z, pitch per 1 ms instant) keeps each step near the motion the legs just showed they can make.
* **Errors after an early touch-down from the flight model** (``ballistic_after_touchdown``,
  :func:`learning_errors`): a trial that lands before N is measured at N in its landing (legs
  compressing, impact pitch rates of several rad/s), which no force profile can steer through the
  SRB flight model; the learner continues the last airborne state ballistically instead. Summary
  errors stay as measured at N. Without it, transfer from the 40 cm skill stalled at about 5 cm on
  forward 60 cm (the goal-stage cost was dominated by the impact pitch rate).
* **A moved target gets the matching final velocity** (``target_velocity_shift``,
  :meth:`Start.target_state`): the final velocities change by the position change over the
  scheduled flight time.
* **Band relaxed where trial k's speeds leave it empty** (``relax_band``): if u_k itself is outside some motor's
  battery band at the joint speeds trial k reached (near lift-off, where back-EMF leaves a fast calf
  no driving torque), the strict QP is infeasible; it is then re-solved with those rows allowed to
  stay as far outside as u_k, on the same side (``band_rows_relaxed`` in the report), and checked
  with the same allowance.
* **Workspace rows relaxed where trial k's stance breaks them** (``relax_workspace``): on a plant whose legs are
  not the model's, trial k's measured stance can be beyond the model's leg reach or knee clearance; the strict QP
  is then infeasible, and is re-solved with those rows allowed to get no worse than trial k's
  (``workspace_rows_relaxed``), the check bounding them by trial k's own stance, which it re-derives.

* **Solver fallbacks** (``fallback_solver``, ``accept_almost_solved``): a stalled solver is
  followed by the other one, once; a stalled solver's last iterate (at its iteration budget) is
  used only if it passes the full independent check.

Every tuned value (the transfer, Q^u, the stance trust weight, the two margins) is chosen on the one declared
tuning set (:mod:`jumpilc_core.experiments.tuning`, disjoint from every Table I and II task).

Runs (:func:`run_trials`): a folder with ``config.json``, ``commands/trial_NNN.npz`` (what each trial
executed: joint reference and forces), ``trials/trial_NNN.npz`` (trial logs), ``forces/u_NNN.npy``
(each trial's force profile), ``updates.json`` (QP reports) and ``summary.json``; atomic writes,
nothing overwritten, a killed run resumes from its last complete trial with identical results; a
failed update ends the run with ``summary["stopped"]`` saying why.
Errors reported as actual minus target at t = N (the paper's figures): e_x, e_z (cm), e_theta (deg).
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
