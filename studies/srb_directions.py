"""Which input directions the learner's SRB model gets right: probe a trial's command on the plant, per leg and phase.

The learner's step is a force change Delta_u with the joint-reference change that follows it
(``ilc.joint_reference_change``). Here each probe is one such step along one direction -- a 2D leg's
normal or tangential force, +A N over one phase (all-leg stance 0..N_dc, rear-only stance N_dc..N_c)
-- added to trial k's command of a learning run, run on the plant, and compared at N (the learner's
errors, :func:`jumpilc_core.ilc.learning_errors`) with the SRB model's prediction; also the force
change alone, without the reference change. Run: forward 55 cm from the learned 40 cm jump (a
tuning task), trial k = 3, on the nominal plant and on the ``paper`` surrogate's plant (simulation
state, no MoCap).

Also trial k's rear-right calf torque, commanded against applied, at a few stance instants. ``--sources`` adds the
model with one ``paper``-level source alone per name. Simulation; a few seconds per plant (plus learning the 40 cm
skill once if it is not cached). Results: ``studies/results/srb_directions.md``.

    .venv/bin/python studies/srb_directions.py [--amplitude 1.0] [--trial 3] [--sources gear_efficiency,latency_s]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.io import trial_log  # noqa: E402
from jumpilc_core.model import srb  # noqa: E402
from jumpilc_core.sim import surrogate  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

TASK = (0.55, 0.0)  # forward 55 cm, a tuning-set target (jumpilc_core.experiments.tuning_set.TUNING_TASKS)
DIRECTIONS = (("front f_z, all-leg stance", 1, "all"), ("front f_x, all-leg stance", 0, "all"),
              ("rear f_z, all-leg stance", 3, "all"), ("rear f_x, all-leg stance", 2, "all"),
              ("rear f_z, rear-only stance", 3, "rear"), ("rear f_x, rear-only stance", 2, "rear"),
              ("rear, through the CoM, all-leg stance", "com", "all"),
              ("rear, through the CoM, rear-only stance", "com", "rear"))
"""(label, column of u: front x, front z, rear x, rear z, or "com": the rear legs' force along foot -> CoM,
which the SRB model says turns nothing; phase)."""
SCALE = np.array([100.0, 100.0, np.rad2deg(1.0)])


def probe(run: Path, k: int, plant: sim.Plant, target: ilc.Target, amplitude: float) -> list[dict]:
    """Measured and predicted change at N of each direction's step added to trial k's command of ``run``."""
    start = ilc.Start.from_skill(experiments.cached_skill("fwd40"))
    body = start.target_state(target)
    cmd = ilc.load_command(run, k)
    log = trial_log.TrialLog.load(ilc.trial_path(run, k))
    sched = ilc.Schedule.of(cmd)
    n, n_c = sched.n, sched.n_c
    model = srb.SRBParams.from_robot(cmd.q_ref[0])
    B = srb.input_matrices(log, n_c, model, sched.dt)
    u = np.asarray(cmd.u)

    def at_n(c) -> np.ndarray:
        return -ilc.learning_errors(sim.run_trial(plant, c, 1.1), body, n)[n, :3] * SCALE

    base = at_n(cmd)
    rows = []
    for label, col, phase in DIRECTIONS:
        du = np.zeros((n_c, 4))
        when = slice(0, sched.n_dc) if phase == "all" else slice(sched.n_dc, n_c)
        if col == "com":
            r = np.stack([log.x[:n_c], log.z[:n_c]], axis=1) - srb.foot_positions(log)[:n_c, 1]
            du[when, 2:] = amplitude * (r / np.linalg.norm(r, axis=1, keepdims=True))[when]
        else:
            du[when, col] = amplitude
        du *= sched.stance_mask()
        forces = cmd.with_u(np.r_[u[:n_c] + du, u[n_c:]])
        step = forces.with_joint_offset(ilc.joint_reference_change(log, du, sched, model))
        rows.append({"direction": label, "predicted": (srb.predict_state_change(B, du, n, sched.dt)[n, :3] * SCALE).tolist(),
                     "measured": (at_n(step) - base).tolist(), "forces_only": (at_n(forces) - base).tolist()})
    return rows


def rear_calf_torques(run: Path, k: int) -> list[tuple[int, float, float]]:
    """Trial k's rear-right calf torque, (ms, commanded N*m, applied N*m), at a few stance instants."""
    log = trial_log.TrialLog.load(ilc.trial_path(run, k))
    return [(t, float(log.tau_cmd[t, 8]), float(log.tau_applied[t, 8])) for t in (100, 300, 450, 550, 590)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--amplitude", type=float, default=1.0, help="N per 2D leg over the phase")
    ap.add_argument("--trial", type=int, default=3)
    ap.add_argument("--sources", default="",
                    help="comma-separated paper-level sources: also probe the model with each one alone (e.g. gear_efficiency)")
    a = ap.parse_args()
    target = ilc.Target(*TASK)
    ideal, paper = surrogate.level("ideal"), surrogate.level("paper")
    plants = [("nominal", sim.plant_for(target)), ("paper surrogate", paper.plant_config(target))]
    plants += [(f"model + {k}", dataclasses.replace(ideal, **{k: getattr(paper, k)}).plant_config(target))
               for k in filter(None, a.sources.split(","))]
    out, body = {}, []
    f = lambda v: "(" + ", ".join(f"{x:+.2f}" for x in v) + ")"  # noqa: E731
    with tempfile.TemporaryDirectory() as tmp:
        for name, pc in plants:
            run = Path(tmp) / name.replace(" ", "_").replace("+", "plus")
            sim.learn(ilc.Start.from_skill(experiments.cached_skill("fwd40")), target, run, pc,
                      ilc.ILCConfig(stages="goal"), max_trials=a.trial, stop_when_reached=False)  # trial k exists
            out[name] = probe(run, a.trial, sim.Plant(pc), target, a.amplitude)
            print(f"{name} (trial {a.trial}, +{a.amplitude:g} N; change at N in cm, cm, deg)")
            for r in out[name]:
                print(f"  {r['direction']:40s} measured {f(r['measured'])}  SRB {f(r['predicted'])}  forces only {f(r['forces_only'])}")
            calf = rear_calf_torques(run, a.trial)
            print("  rear calf torque, commanded / applied (N*m): " + ", ".join(f"{t} ms {c:.1f} / {p:.1f}" for t, c, p in calf))
            out[name + " rear calf"] = calf
            body += [f"## {name}", "", results_file.table(
                [{"direction": r["direction"], "measured": f(r["measured"]), "SRB model": f(r["predicted"]),
                  "forces only": f(r["forces_only"])} for r in out[name]]), "",
                "Rear-right calf torque, commanded / applied (N*m): "
                + ", ".join(f"{t} ms {c:.1f} / {p:.1f}" for t, c, p in calf) + ".", ""]
    results_file.write(__file__, __doc__, f"Forward 55 cm from the learned forward 40 cm jump, trial {a.trial} of a "
                       f"Stage III run on each plant; a step of +{a.amplitude:g} N per 2D leg over one phase. Change at N "
                       "in (x cm, z cm, pitch deg): measured on the plant, predicted by the SRB model, and the force "
                       "change without the joint-reference change.\n\n" + "\n".join(body))


if __name__ == "__main__":
    main()
