"""Learner additions tried for issue 15 on the tuning set, nominal plant and ``paper`` gap (simulation state).

Each variant of :class:`jumpilc_core.ilc.ILCConfig` learns the two tuning references (forward
55 cm and box (45, 15) cm; :data:`jumpilc_core.experiments.tuning_set.TUNING_REFERENCES`, disjoint from every table
task) from scratch (three stages) and from the learned forward 40 cm jump (Stage III), on the
nominal plant and on the same plant with the ``paper`` surrogate's robot-side sources and ground
(:meth:`jumpilc_core.sim.surrogate.Surrogate.plant_config`; simulation state, no MoCap), 20 trials
each. Per run: the trial that reached the target and the number of unsafe (bad-landing or crash)
trials; per variant the tuning cost (:func:`jumpilc_core.experiments.tuning.run_cost`: trials to the target,
25 when not reached, plus 3 per unsafe trial). A variant is adopted only if it lowers the cost and
makes no run worse.

What it showed (2026-12-18, 55 s for all six variants on 2 cores; cost, lower is better):

* the code's learner: 272;
* ``safeguard`` (ratio 1.5, shortest step 1/8): 335 -- slower on the nominal plant (forward 55 cm
  from scratch 9 -> 13 trials, from the 40 cm jump 7 -> 11; box (45, 15) cm from scratch 8 -> 12,
  from the jump 6 -> not reached); on the surrogate forward 55 cm from the jump had no unsafe trial
  (was 2) but was still not reached, and box (45, 15) cm from it 14 -> not reached: retried steps
  down to 1/8 of the length gave the same bad landing, the plant's answer there is not smooth;
* ``history_trials`` 5, ridge 1, gain cap 4: 329 -- the fitted 3x3 map swung (pitch gains of -4 to
  +6.5 after a few pairs) and asked for pitch changes of 200 deg: bad landings on the surrogate;
* ``history_trials`` 5, ridge 10, gain cap 2: 268 -- box from the 40 cm jump 6 -> 4 on the nominal
  plant, but forward 55 from it 7 -> 9 and box (45, 15) on the surrogate 14 -> not reached;
* the same, diagonal map only: 313; ridge 3, diagonal: 303;
* ``goal_gain`` (Stage III asks for g times the errors at N; the QP's own step asks for about half
  the x error, ``bench/ilc_response.py``): g = 1.5 on all components 261 -- forward 55 cm from the
  40 cm jump 7 -> 5 and box (45, 15) cm 6 -> 4 on the nominal plant, the box on the surrogate 14 -> 10
  (unsafe trials 9 -> 4), but forward 55 cm on the surrogate had 6 unsafe trials (was 2); g = 2: 291
  (forward 55 cm from the jump in 3 trials on the nominal plant, 13 unsafe trials on the surrogate);
  x only 1.5 / 2 / 3: 272 / 274 / 318; x 2, z 1.5: 288; g = 1.5 with the safeguard 347, with the
  history map 294. The surrogate's pitch answers against the model after a few trials, and any
  larger ask drives it further.

None of those was adopted (each makes some run worse); all stay switchable, off by default.

* ``skill_prior`` (from a skill, command 1 is already the Stage III update from the skill's own last
  trial towards the new target: the learner's trial 0; the skill file carries that trial's log): 251
  against the base's 272 on the same run (2026-12-18, 42 s for the two variants) -- forward 55 cm from
  the 40 cm jump 7 -> 6 (nominal), box (45, 15) cm 6 -> 5 with no unsafe trial (was 1), on the surrogate
  14 -> 13 with 4 unsafe trials (was 9); forward 55 cm on the surrogate not reached either way (2 unsafe
  trials both); from scratch nothing changes (no skill). No run is worse: **adopted**, on by default
  (``ILCConfig.skill_prior``; off in ``paper_literal``).

Rerun on top of the skill prior (2026-12-18, 47 s; base 251): ``goal_gain_1.5`` 251 (box (45, 15) cm
from the jump 5 -> 4 nominal and 13 -> 8 on the surrogate, but forward 55 cm from it 6 -> 9 and 2 -> 5
unsafe trials on the surrogate), ``goal_gain_x1.5`` 254, ``history_r10`` 246 (box from the jump 5 -> 3,
but forward 55 cm 6 -> 10 and the surrogate box 13 -> 18), ``safeguard`` 321. Still none adopted. From scratch on
the surrogate every variant had 14-20 unsafe trials of 20: the TO references' first trial there
lands with e_theta +56 deg (forward 55 cm) and +82 deg (box (45, 15) cm), from gear efficiency and
latency together (each alone +11 and +26 deg); a TO solved with the torque limit at 0.75 of the
model's lands the same (+60 and +72 deg), so an actuator margin alone does not make it executable.

Tried next, in a scratch clone at commit 88e42e0 (before the bad-landing check of trials without a
detected touch-down; one run of base, best_safe, best_safe_q, s2_pitch_w3, s2_step_half, 104 s; base
251). Not kept in the code, none adopted; the change is ``bench/patches/issue15_best_safe_and_stage2.diff``
(``git apply`` it on 88e42e0 to rerun them):

* ``best_safe`` (after a bad landing or crash, step from the safe trial with the lowest
  tolerance-scaled error at N, halving on each repeat from it): 299; ``best_safe_q`` (a quarter on each
  repeat): 284. Nominal runs unchanged (no unsafe trial there). From scratch on the surrogate there is
  rarely a safe trial to go back to (forward 55 cm: none in 20). From the 40 cm jump: the surrogate box
  13 (4 unsafe) -> not reached (15 / 12 unsafe) -- its crashes come on the way to the target (knee on the
  box while e_x shrinks from -23 to -17 cm); going back to the safe, farther trial and shrinking cycles
  (trials 3, 7, 11 nearly the same); forward 55 cm 2 -> 4 unsafe.
* ``s2_pitch_w3`` (Stage II weighs the pitch terms 3x): 248, a single run changed (forward 55 cm from
  scratch on the surrogate: 20 -> 19 unsafe trials, still 24-72 cm short); w = 2: 251, w = 5: 248 (the box
  instead, 19 -> 18). It meets the rule by one unsafe trial of a run far from any target, and its
  neighbours do not agree on which run it helps: read as noise, not adopted.
* ``s2_step_half`` (Stage II asks for half the errors): 218 -- forward 55 cm from scratch on the surrogate
  20 -> 9 unsafe (trials 10-20 safe; Stage III then holds x, z at +6.7, +6 cm and drives the pitch from +4
  to -22 deg: the pitch answering against the model), but both nominal runs from scratch slower (9 -> 12,
  8 -> 11): not adopted.

All costs above are with the learner as it was then (qu = 3e-8, stance_trust = 0.2). After the bad-landing
check of trials without a detected touch-down and ``make tuning``'s retune (qu = 1e-8, stance_trust =
0.05; ``figures/tuning.md``), base costs 233 (2026-12-18, 16 s): forward 55 cm from the 40 cm jump 6 -> 4
(nominal) and 2 -> 6 unsafe trials on the surrogate; box (45, 15) cm from it on the surrogate 13 -> 12
(4 -> 3 unsafe); from scratch on the surrogate box (45, 15) cm 19 -> 11 unsafe, forward 55 cm 20 unsafe
either way. Rerun on that base (2026-12-18, 48 s; run costs, base -> variant): ``goal_gain_1.5`` 226 --
forward 55 cm from the 40 cm jump 4 -> 3 (nominal), box (45, 15) cm from it 5 -> 3 (nominal) and 21 -> 17
on the surrogate (reached at 14 instead of 12, unsafe trials 3 -> 1), every other run equal; but on
``make tuning``'s eight tasks (nominal plant; 3 min 10 s) it costs 68 against 52 at the same Q^u and
stance trust: forward 45, 55, 70 cm and box (45, 15) cm from the 40 cm jump faster (5/4/4/5 -> 3/3/3/3),
box (55, 30) cm from it not reached in 10 (was 5) -- it hurts a tuning task, so **not adopted**
(briefly adopted in 1b12beb, reverted). ``goal_gain_1.25``: 239 (forward 55 cm from the jump 4 -> 6,
the surrogate box 21 -> 26): the response to the gain is not monotonic. ``goal_gain_x1.5`` 240, ``history_r10`` 235 (box from the jump
on the surrogate 21 -> 27), ``safeguard`` 346, ``no_skill_prior`` 240 (the skill prior still pays).

Since 2026-12-18 (fourth session) the bench also runs the tuning set's tall box, box (55, 30) cm from
the 40 cm jump (:data:`TALL_BOX`; the tuning set has no TO reference for it), on both plants: ten runs,
so costs are not comparable with the ones above. Base 323 (30 s). Then the take-off became the start of
the first *long* airborne run (:func:`jumpilc_core.io.trial_log.flight_run`: a 10-60 ms hop in the push-off,
measured on tall-box trials, had been taken for the flight, and the learner's errors continued a
"flight" that ended 25 ms after it began): base 323 again, two surrogate runs moved the opposite ways
(box (45, 15) cm from scratch 11 -> 20 unsafe trials, box (55, 30) cm from the jump 20 -> 11). On that
base (2026-12-18, 60 s for four variants):

* ``feedback_all`` (``ILCConfig.feedback_headroom = "all"``: the feed-forward's torque band is the
  motor's minus trial k's feedback torque, its commanded torque minus the feed-forward of u_k): 375.
  Forward 55 cm from scratch on the surrogate 20 -> 7 unsafe trials (safe from trial 8, ending at
  (+0.8, +0.5, -3.6) cm, cm, deg: nearly reached), but box (45, 15) cm from the jump on the surrogate
  12 -> not reached (19 unsafe), forward 55 cm from the jump on the nominal plant 4 -> 6, box (55, 30)
  cm 5 -> 7: not adopted.
* ``feedback_saturated`` (the same, only where trial k's command left the torque or voltage band; an
  anti-windup): 363. Nominal runs unchanged; on the surrogate forward 55 cm from scratch 20 -> 7
  unsafe, but box (45, 15) cm from the jump 12 -> not reached: not adopted.
* ``measured_contact`` (the SRB model's force reaches the body only where trial k measured the leg
  on the ground; the A1 leaves the ground some 14 ms before the scheduled lift-off): 383. Forward 55 cm
  from scratch 9 -> 8 and box (45, 15) cm from the jump 5 -> 4 on the nominal plant, but box (55, 30)
  cm from the jump not reached (was 5; 5 unsafe trials) and on the surrogate 11 -> 20 unsafe: not adopted.

Tried on the same base and not kept in the code (2026-12-18; each run by an environment switch in a scratch
change, ``bench/patches/issue15_freeze_rear_only.diff`` on commit 44b5056 for the first; 30 s a variant):

* No force change in the rear-only stance (the rear legs' Delta_u fixed at zero for N_dc <= t < N_c; the
  direction ``bench/srb_directions.py`` finds the model worst at): 443. **Forward 55 cm on the surrogate
  reached for the first time: from scratch at trial 14 (8 unsafe), from the 40 cm jump at 9 (1 unsafe)**;
  on the nominal plant forward 55 cm 9 -> 8 and 4 -> 3; but every box worse: box (45, 15) cm from the
  jump not reached on the nominal plant (was 5), box (55, 30) cm not reached (was 5; 20 unsafe). A box
  needs the rear legs' late push for its height. Frozen only in the last 50 / 100 / 150 ms before N_c:
  389 / 455 / 438 (50 ms: box (45, 15) cm from the jump 5 -> 2 and forward 55 cm from it on the
  surrogate reached at 12, but box (55, 30) cm not reached); only rear f_z or only rear f_x frozen,
  whole phase or last 50 ms: 429-479.
* The rear legs' Q^u in the rear-only stance 10 / 100 / 1000 times the rest (discouraged, not frozen):
  467 / 466 / 456 -- the surrogate's forward 55 cm from the jump reached at 12 / 6 / 5, every box worse.
* The rear f_z's Q^u in all-leg stance 10 / 100 times the rest (the model's wrong-signed pitch lever):
  359 / 407, no run reached that was not before.
* No feed-forward increase where trial k's motor clipped (its logged torque short of the command by more
  than tol + 10 %; with the surrogate's robot log changed to report the motor's torque before the gear
  losses, as a current-based estimate would; ``bench/patches/issue15_clip_freeze.diff`` on 650c475, base
  still 323): tol 1 N*m 350 -- nominal runs unchanged (no clipping there), forward 55 cm from scratch on the
  surrogate reached at 18, but box (45, 15) cm from the jump on the surrogate 12 -> not reached; tol 3 N*m
  363. Like the freeze above: on the surrogate a box needs the late push even where the motors clip.

``--perturb K`` runs K seeded copies of each plant besides it (trunk mass +-3 %, ground stiffness +-15 %,
on the surrogate joint friction +-30 %; :func:`jumpilc_core.experiments.tuning_set.perturbed`), to tell a variant's effect from the chaos
of one run. With K = 2 (2026-12-18, 2 min 40 s for four variants; summed cost, base 956): ``feedback_all``
1108, ``feedback_saturated`` 1052, ``measured_contact`` 1145. Each effect above holds on all three copies:
the two feedback variants make forward 55 cm from scratch on the surrogate safe from trial 8 (7 unsafe
trials in each copy against 19-20) and lose box (45, 15) cm from the jump on the surrogate (reached at
11-12 in each copy, then not reached with 16-19 unsafe); ``measured_contact`` loses box (55, 30) cm on the
nominal plant in each copy.

``rear_only_fixed`` (``ILCConfig.rear_only_fixed``: the rear legs' forces of the rear-only stance keep trial
k's values, "always" or only on a target not above the start, "flat"; the freeze above as a switch, with its
own check). Since the 40 cm skill is itself learned by the learner, ``--skill-per-variant`` starts each
variant's skill tasks from the skill its own learner makes, as ``make figures`` would (2026-12-18; 1 min 31 s
for three variants, base 323): "always" 443 (the freeze's numbers above); **"flat" 287** -- forward 55 cm from
scratch 9 -> 8 (nominal) and reached at 14 on the surrogate (was not; 8 unsafe), from the 40 cm jump 4 -> 3
and reached at 9 on the surrogate (was not; 1 unsafe), box (45, 15) cm from the jump 5 -> 3 on the nominal
plant; but box (45, 15) cm from the jump on the surrogate not reached (was 12; 5 unsafe) and box (55, 30) cm
from it 11 -> 20 unsafe (reached by neither). With ``--perturb 2`` (2 min 20 s; summed over three copies):
956 -> 799, every forward 55 cm gain in every copy (14 / 9 on the surrogate in all three), and the loss too:
box (45, 15) cm from the jump on the surrogate reached at 11-12 in base, at 20 in one copy and not at all in
two. It makes a run worse: **not adopted**. Without ``--skill-per-variant`` (the skill of the code's
learner) "flat" costs 284, and forward 55 cm from the jump on the surrogate is not reached (9 unsafe trials,
base 6). It is the closest any idea came: the forward jumps on the surrogate want the rear-only stance left
alone, a box on the surrogate needs it changed.

Why a tall box stalls on the nominal plant (box (45, 40) cm from the 40 cm jump, outside the tuning
set and every table, 2026-12-18): from trial 4 the learner asks for +2.6 cm at N each trial and gets
-0.3 to -1 cm; its commanded vertical impulse grows 116.6 -> 122.7 N*s over trials 3-10 while the
measured one stays at 107-109 N*s, the extra force landing in the last 120 ms of the rear stance,
where the rear motors are at their torque and voltage limits (clipped impulse 0.6 -> 1.2 N*m*s); the
wound-up profile then crashes (trial 12) and the joint-reference change reaches 1.4-3.9 rad. The
feedback-headroom variants do not stop it: the joint speeds of trial k+1 are higher than trial k's,
so its voltage band is narrower than the one the QP was given.

On the plant whose motor drivers close the PD on the present joint state (2026-12-18; the surrogate's
3 ms latency had delayed the PD's feedback too, :mod:`jumpilc_core.sim`), rerun without perturbed
copies (1 min 39 s for nine variants; base 285): ``rear_only_fixed_flat`` 284 (forward 55 cm from scratch on
the surrogate reached at 16, but from the jump lost: 13 -> not reached), ``history_r10`` 335,
``feedback_saturated`` 359, ``goal_gain_1.5`` 371, ``measured_contact`` 373, ``feedback_all`` 385,
``safeguard`` 388, ``rear_only_fixed`` 492; the clip freeze (patch re-applied by hand, tol 1 / 3 N*m) 333 /
393. Each makes a run worse; none adopted. On the base, forward 55 cm from the jump on the surrogate
is now reached (13, 2 unsafe trials) and box (45, 15) cm from it is not (4 unsafe).


On the 0.8 floor (``sim.Ground``; the planners keep the paper's 0.6 cone) with the learner retuned by
``make tuning`` (Q^u 1e-7, knee margin 0.01; 2026-12-18, 1 min 46 s for nine variants; base 272): run by
run, the ``history_*`` variants are the only ones that move the surrogate runs a lot. ``history_r20``
(W 5, ridge 20, gain cap 2) costs 219 and with ``--perturb 2`` 687 against the base's 820: forward 55 cm
from the 40 cm jump on the surrogate 11 -> 5 trials in all three copies, box (45, 15) cm from it not
reached -> 14-15, from scratch forward 55 cm not reached -> 17-18 (11-12 unsafe trials, base 9) and box
(45, 15) cm not reached -> 13 in two copies of three. But box (55, 30) cm from the jump on the nominal
plant takes 6 trials instead of 5 in every copy, so it makes a run worse: **not adopted**. The same
holds for ridge 10 (230), 30 (236), cap 1.5 (254), window 3 (230), and a fit only from the second or
third pair on (232, 234: the nominal box still 6); the diagonal fit keeps the box at 5 but gains little
(269). Others: ``rear_only_fixed_flat`` 264 (forward 55 cm from the jump on the nominal plant 3 -> 10),
``goal_gain_1.5`` 277, ``goal_gain_1.25`` 276, ``measured_contact`` 276, ``no_ballistic`` (the measured
errors at N after an early touch-down as well) 288 (box (55, 30) cm from the jump on the nominal plant not
reached), ``feedback_saturated`` 290, ``safeguard`` 332. None adopted.
A margin on the learner's motor band (``bench/patches/issue15_band_margin.diff`` on bf1d6e7, environment
switches; base 272): 5 % / 10 % of the battery voltage 262 / 274, the back-EMF at 1.1 times trial k's
joint speeds 268; box (55, 30) cm from the jump on the nominal plant 5 -> 7 / 9 / 9 trials in each. Not
adopted. The history map used for the pitch ask only (``bench/patches/issue15_history_components.diff`` on cc396b2,
``JUMPILC_HIST_ONLY=2`` with ``history_r20``) 251, for z and pitch (``12``) 254: the nominal tall box
still 5 -> 6. The stance trust per component (``bench/patches/issue15_trust_components.diff``,
``JUMPILC_TRUST_XZP``; on 10c1fbe): z at 0.2 / 0.05 of it 283 / 281, pitch at 3 times 288; the nominal
tall box 5 -> 6 / 6 / 9. Not adopted. The landing controller's gains (``bench/patches/issue15_landing_gains.diff`` on 2fb219f,
``JUMPILC_KP_LAND`` / ``JUMPILC_KD_LAND``; the bad landings of the nominal boxes from scratch tip over after a
touch-down at 8-13 deg): Kp, Kd 100, 10 / 200, 5 / 200, 10 cost 278 / 275 / 275 against 272 (the nominal
tall box gets a bad landing in each). Not adopted.
On ``make tuning``'s eight nominal tasks (2026-12-18, sixth session; each candidate's own 40 cm skill, 8-10 s a
candidate) ``history_r20`` costs 45 against the base's 44 (box (55, 30) cm 5 -> 6); at Q^u 3e-8 it costs 44
(the box at 5; the base at 3e-8 costs 45), at 3e-7 59, with stance trust 0.2 57, knee margin 0.005 46. So
``history_r20_qu3e-8`` here: 212 against 272 (41 s for four variants; ``qu3e-8`` alone 266), and with
``--perturb 2`` 705 against 820 (58 s): box (45, 15) cm from the jump on the surrogate not reached -> 8 in
all three copies, the tall box on the nominal plant 5 in all three; but forward 55 cm from the jump slower
on both plants (nominal 3 / 4 / 3 -> 4 / 5 / 3, surrogate 11 / 11 / 10 -> 12 / 13 / 12). It makes runs
worse: **not adopted**, and no history variant is in the code's defaults.
The controller's swing lead (``ControllerConfig.swing_lead``; variants may now set controller fields, split off by
:func:`jumpilc_core.experiments.tuning_set.configs`; 2026-12-18, 30 s for three variants, base 272): 0.04 s 265, 0.06 s 255 -- on the
surrogate box (45, 15) cm from scratch 9 -> 5 / 3 unsafe trials and forward 55 cm from the jump 11 -> 10 / 9, but the
nominal tall box from the jump 5 -> 8 in both. ``make tuning`` chose 0 (``figures/tuning.md``). The history map on
z only (``issue15_history_components.diff``, ``JUMPILC_HIST_ONLY=1``) with a diagonal fit: ridge 20 284, ridge 5
(cap 3) 262 (the nominal tall box 5 -> 7). None adopted.
Seventh session's code (the correction transfer, Q^u 3e-6; 2026-12-18, eighth session, ``--skill-per-variant``,
1 min 51 s for five variants; base 220): ``history_r20`` 230, ``history_r10`` 230, ``feedback_saturated`` 208
(forward 55 cm from scratch on the surrogate reached at 12, but box (45, 15) cm from scratch 7 -> 8 nominal),
``rear_only_fixed_flat`` 254. The stage lengths of a run from scratch (``ILCConfig.stage1_trials`` /
``stage2_trials``, the paper's 5 and 5; 2 min for six, 1 min 6 s for three): ``stages_1_2`` **170**, ``stages_1_1`` /
``stages_1_3`` / ``stages_1_5`` 188, ``stages_2_1`` 186, ``stages_3_3`` 198, ``stages_2_2`` / ``stages_2_3`` 204,
``stages_5_2`` 217. On the nominal plant forward 55 cm and box (45, 15) cm from scratch are reached at trial 3
with Stage I of one trial (7 with the paper's five: Stage I holds the pitch error at about 6-10 deg, and x, z
are within tolerance from trial 2); on the surrogate the unsafe trials of a run from scratch fall from 7-8 to
3-4 (Stage I's tip-overs), and forward 55 cm from scratch is reached at 7 with (1, 2) and (2, 1). The cost:
box (55, 30) cm from the 40 cm jump (nominal) 2 -> 3 with Stage I of one trial (its skill is learned
differently). ``make tuning`` then sweeps both lengths on the tuning set (``jumpilc_core.experiments.tuning``).
``--gap tuning`` runs the gap tasks on the tuning set's own gap plant (surrogate level ``tuning``) instead of
``paper``. ``clipped_hold`` (``ILCConfig.clipped_hold``: where trial k's log shows a motor clipped its command,
the next feed-forward asks it for no more that way; tenth session, on the code of 8e71938, ``--gap tuning``,
about 4 min for two variants while a test suite ran): 206 against the base's 130 -- the nominal runs unchanged,
and on the gap plant nothing is reached (forward 55 cm from scratch 4 -> not, from the jump 5 -> not, box (45, 15) cm
14 -> not and 4 -> not): the motors that clip are the rear legs' in the push, and holding them leaves the QP no
way to add the impulse the weaker plant lacks. **Not adopted**; off by default.

Seventeenth session (2026-12-21, code of 65aa35f; not kept in the code: ``bench/patches/
issue15_stage2_unsafe_history_normalized_goal_qe.diff`` adds the three switches, these variants and the same
candidates to ``bench/tuning_noise.py``; ``--perturb 2``, 30-80 s a run of this script; costs summed over the
three copies, base 390 with ``--gap tuning``, 585 with ``--gap paper``):

* ``stage2_after_unsafe`` (a Stage III update after a trial that landed bad or crashed is Stage II's, from the
  trial's log): on every run 516 -- box (45, 15) cm from the jump on the tuning gap 3 -> 17-19 (6 unsafe trials),
  box (55, 30) cm from it 12-14 -> 20 unsafe; only in runs from scratch 374 (the gap box from scratch reached at
  12 on one copy of three, never before) and 546 on the ``paper`` gap (that box's unsafe trials 8, 8, 6 -> 3, 3, 7).
  Stage II of 5 trials (``stages_1_5``) costs 345 here, with or without the switch: the switch adds nothing a
  longer Stage II does not.
* the history map fitted on pairs divided by their predicted move's norm (the ridge then counts as pseudo-pairs
  of the model; with ridge 20 on unnormalised pairs the fitted map stays within 0.1 of I for x and z in the
  ``paper`` surrogate's forward 60 cm from the jump, where the plant answered 0.3 of the x move and about 0 of
  the z move), ridge 1, capped per component: 350 (gap box from scratch reached at 11-17 on all three copies;
  the gap runs from the jump 1-2 trials slower); on ``bench/tuning_noise.py``'s tuning set (``--copies 2``, 2 min)
  +4, +3, -1 on the fifteen tasks and -3, -12, -5 on the two extra ones; ridge 0.5 / 2 capped per component, ridge
  1 diagonal capped per component, ridge 1 with the norm cap: +3, +3, -1 / +4, +4, 0 / +7, +10, 0 / +3, +2, -1 on
  the fifteen. None is below the base on the fifteen tasks by more than 1.
* Stage III's Q^e on (x, z, pitch) in tolerance units at z's weight (12, 3, 0.98; the paper's is 1, 3, 3 in
  every stage, which weighs a pitch tolerance 37 times an x tolerance): +15, +14, +10 on the fifteen tuning tasks
  (copies 0-2); (3, 3, 3) +8, +6, +3; (6, 3, 1.5) +10, +7, +4. The paper's weights are better.

None adopted.

    .venv/bin/python bench/learner_variants.py [--out DIR] [--variants base,safeguard] [--gap paper|tuning]
                                               [--perturb K] [--skill-per-variant]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from jumpilc_core import experiments, ilc, sim
from jumpilc_core.experiments import tuning, tuning_set
from jumpilc_core.sim import surrogate

VARIANTS = {
    "base": {},  # the code's learner (since the skill prior's adoption: with it)
    "safeguard": {"safeguard": True},
    "history_r1": {"history_trials": 5, "history_ridge": 1.0, "history_max_gain": 4.0},
    "history_r10": {"history_trials": 5, "history_ridge": 10.0, "history_max_gain": 2.0},
    "history_r10_diag": {"history_trials": 5, "history_ridge": 10.0, "history_max_gain": 2.0, "history_diagonal": True},
    "history_r3_diag": {"history_trials": 5, "history_ridge": 3.0, "history_max_gain": 2.0, "history_diagonal": True},
    "goal_gain_1.5": {"goal_gain": (1.5, 1.5, 1.5)},
    "goal_gain_1.25": {"goal_gain": (1.25, 1.25, 1.25)},
    "goal_gain_2": {"goal_gain": (2.0, 2.0, 2.0)},
    "goal_gain_x1.5": {"goal_gain": (1.5, 1.0, 1.0)},
    "goal_gain_x2": {"goal_gain": (2.0, 1.0, 1.0)},
    "goal_gain_x3": {"goal_gain": (3.0, 1.0, 1.0)},
    "goal_gain_x2_z1.5": {"goal_gain": (2.0, 1.5, 1.0)},
    "goal_gain_1.5_safeguard": {"goal_gain": (1.5, 1.5, 1.5), "safeguard": True},
    "goal_gain_1.5_history_r10": {"goal_gain": (1.5, 1.5, 1.5), "history_trials": 5, "history_ridge": 10.0,
                                  "history_max_gain": 2.0},
    "no_skill_prior": {"skill_prior": False},
    "measured_contact": {"measured_contact": True},
    "rear_only_fixed_flat": {"rear_only_fixed": "flat"},
    "rear_only_fixed": {"rear_only_fixed": "always"},
    "feedback_all": {"feedback_headroom": "all"},
    "feedback_saturated": {"feedback_headroom": "saturated"},  # the code's learner before the skill prior was adopted
    "no_ballistic": {"ballistic_after_touchdown": False},  # the measured errors at N after an early touch-down too
    "history_r20": {"history_trials": 5, "history_ridge": 20.0, "history_max_gain": 2.0},
    "history_r30": {"history_trials": 5, "history_ridge": 30.0, "history_max_gain": 2.0},
    "history_r10_g1.5": {"history_trials": 5, "history_ridge": 10.0, "history_max_gain": 1.5},
    "history_r10_w3": {"history_trials": 3, "history_ridge": 10.0, "history_max_gain": 2.0},
    "history_r20_qu3e-8": {"history_trials": 5, "history_ridge": 20.0, "history_max_gain": 2.0, "qu": 3e-8},
    "qu3e-8": {"qu": 3e-8},
    "history_r20_diag_w5": {"history_trials": 5, "history_ridge": 20.0, "history_max_gain": 2.0, "history_diagonal": True},
    "swing_lead_0.04": {"swing_lead": 0.04},
    "swing_lead_0.06": {"swing_lead": 0.06},
    "history_r5_diag": {"history_trials": 5, "history_ridge": 5.0, "history_max_gain": 3.0, "history_diagonal": True},
    "history_r20_diag": {"history_trials": 5, "history_ridge": 20.0, "history_max_gain": 2.0, "history_diagonal": True},
    "stages_1_2": {"stage1_trials": 1, "stage2_trials": 2},
    "stages_2_2": {"stage1_trials": 2, "stage2_trials": 2},
    "stages_2_3": {"stage1_trials": 2, "stage2_trials": 3},
    "stages_3_3": {"stage1_trials": 3, "stage2_trials": 3},
    "stages_1_5": {"stage1_trials": 1, "stage2_trials": 5},
    "stages_5_2": {"stage1_trials": 5, "stage2_trials": 2},
    "stages_1_1": {"stage1_trials": 1, "stage2_trials": 1},
    "stages_1_3": {"stage1_trials": 1, "stage2_trials": 3},
    "stages_2_1": {"stage1_trials": 2, "stage2_trials": 1},
    "clipped_hold": {"clipped_hold": True},
}
MAX_TRIALS = 20


TALL_BOX = next(t for t in tuning_set.TUNING_TASKS if t.start == "skill" and t.z >= 0.3)
"""The tuning set's tall box (from the 40 cm jump only: the tuning set has no TO reference for it)."""
TARGETS = {**tuning_set.TUNING_REFERENCES, f"box{TALL_BOX.x * 100:.0f}x{TALL_BOX.z * 100:.0f}": (TALL_BOX.x, TALL_BOX.z)}


def plant_copy(plant: str, target: ilc.Target, i: int):
    """The plant config of run ``i`` (``plant``: "nominal" or a surrogate level; 0: the plant itself; i > 0: a seeded
    copy with the trunk mass, the ground stiffness and, on a surrogate, the joint friction drawn around it,
    :func:`jumpilc_core.experiments.tuning_set.perturbed`)."""
    base = sim.plant_for(target) if plant == "nominal" else surrogate.level(plant).plant_config(target)
    return tuning_set.perturbed(base, i)


def variant_skill(out: Path, variant: str) -> Path:
    """The forward 40 cm skill learned by the variant's own learner (``--skill-per-variant``), as ``make figures`` would."""
    path = Path(out) / variant / "skill_fwd40.npz"
    if not path.exists():
        run = Path(out) / variant / "skill_fwd40_run"
        cfg, cc = tuning_set.configs(VARIANTS[variant])
        sim.learn(ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"), ilc.Target(experiments.SIMPLE["fwd40"]),
                  run, cfg=cfg, controller_config=cc, max_trials=20)
        ilc.export_skill(run, path)
    return path


def _skill_job(args) -> str:
    return str(variant_skill(*args))


def _job(args) -> dict:
    out, variant, task, kind, plant, i, own_skill = args
    x, z = TARGETS[task]
    target = ilc.Target(x, z)
    if kind == "scratch":
        start, stages = ilc.Start.from_reference(experiments.REFERENCES / f"{task}.npz"), "three"
    else:
        skill = variant_skill(out, variant) if own_skill else experiments.cached_skill("fwd40")
        start, stages = ilc.Start.from_skill(skill), "goal"
    cfg, cc = tuning_set.configs(VARIANTS[variant], ilc.ILCConfig(stages=stages))  # controller fields: ControllerConfig
    name = f"{task}_{kind}_{plant}" + (f"_p{i}" if i else "")
    s = sim.learn(start, target, Path(out) / variant / name, plant_copy(plant, target, i), cfg, cc, max_trials=MAX_TRIALS)
    unsafe = sum(bool(r["bad_landing"] or r["crashed"]) for r in s["trials"])
    return {"variant": variant, "task": task, "start": kind, "plant": plant, "copy": i,
            "reached_at": s["reached_at_trial"], "unsafe_trials": unsafe, "cost": tuning.run_cost(s, MAX_TRIALS)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None,
                    help="run folders (default: build/bench/learner_variants/code-<code key>, reused while the code is)")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--gap", default="paper", help="the surrogate level of the gap plant (default: %(default)s; "
                                                   "tuning: the tuning set's own)")
    ap.add_argument("--perturb", type=int, default=0,
                    help="also run K seeded perturbed copies of each plant (tuning.perturbed); costs are summed")
    ap.add_argument("--skill-per-variant", action="store_true",
                    help="each variant starts the skill tasks from the 40 cm jump learned by its own learner")
    a = ap.parse_args()
    a.out = a.out or Path("build/bench/learner_variants") / f"code-{experiments.code_key()}"
    experiments.cached_skill("fwd40")  # learned once, before the parallel runs
    if a.skill_per_variant:
        experiments.run_tasks(_skill_job, [(a.out, v) for v in a.variants.split(",")], a.workers)
    jobs = [(a.out, v, t, k, p, i, a.skill_per_variant) for v in a.variants.split(",") for t in TARGETS
            for k in (("scratch", "skill") if t in tuning_set.TUNING_REFERENCES else ("skill",)) for p in ("nominal", a.gap)
            for i in range(a.perturb + 1)]
    rows = experiments.run_tasks(_job, jobs, a.workers)
    for v in a.variants.split(","):
        mine = [r for r in rows if r["variant"] == v]
        cells = " ".join(f"{r['task']}/{r['start']}/{r['plant']}" + (f"/p{r['copy']}" if r["copy"] else "")
                         + f": {r['reached_at'] or '-'} ({r['unsafe_trials']})" for r in mine)
        print(f"{v:18s} cost {sum(r['cost'] for r in mine):4d}  {cells}")
    (a.out / "rows.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
