"""What the MoCap measurement costs the learner: a tuning task on a surrogate level through MoCap files, with the
level's MoCap noise and without parts of it (simulation; the surrogate is simulation too; chooses nothing).

The tuning set's gap tasks run in simulation state (:mod:`jumpilc_core.experiments.tuning`: the learner reads the simulator's
trunk state), Table II's surrogate rows through MoCap files (the trunk from a simulated Motive take: 240 Hz, 0.5 mm
and 0.2 deg of noise, 0.5 % occluded frames; :mod:`jumpilc_core.sim.surrogate`). This script learns one tuning
reference from scratch on a level through MoCap files (``experiments.surrogate_run``), with the level's MoCap as it
is and with the position noise, the rotation noise or the occlusions alone, none of them, and other noise seeds,
then prints each run's trials and ``jumpilc diagnose``'s verdict of its end.

Variants (:data:`VARIANTS`): the level's MoCap as it is, no noise, the position noise, the rotation noise or the
occlusions alone, other noise seeds, no noise at 1 kHz. Simulation; about 5-15 s of CPU a run, a minute or two for every
variant (run folders kept under ``build/studies/mocap_noise/`` and reused while the code is). Results:
``studies/results/mocap_noise.md``.

    .venv/bin/python studies/mocap_noise.py [--level tuning] [--task fwd55|box45x15] [--variants as_is,no_noise,...]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc  # noqa: E402
from jumpilc_core.analysis import response  # noqa: E402
from jumpilc_core.experiments import results  # noqa: E402
from jumpilc_core.sim import surrogate  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

OUT = results_file.BUILD / "mocap_noise"
TASKS = {"fwd55": (0.55, 0.0), "box45x15": (0.45, 0.15)}
"""The tuning set's TO references (:data:`jumpilc_core.experiments.tuning_set.TUNING_REFERENCES`), by name -> target (m)."""
QUIET = dict(mocap_noise_pos_m=0.0, mocap_noise_rot_deg=0.0, mocap_occlusion_rate=0.0)
VARIANTS = {"as_is": {}, "no_noise": QUIET, "pos_only": dict(mocap_noise_rot_deg=0.0, mocap_occlusion_rate=0.0),
            "rot_only": dict(mocap_noise_pos_m=0.0, mocap_occlusion_rate=0.0),
            "occl_only": dict(mocap_noise_pos_m=0.0, mocap_noise_rot_deg=0.0),
            "seed1": dict(seed=1), "seed2": dict(seed=2), "1khz_no_noise": {**QUIET, "mocap_rate_hz": 1000.0}}
"""MoCap variants: changes on the level's spec."""


def run(level: str, task: str, variant: str) -> dict:
    """One learning run from scratch through MoCap files; its result row."""
    x, z = TASKS[task]
    spec = dataclasses.replace(surrogate.level(level), **VARIANTS[variant])
    out = OUT / f"code-{experiments.code_key()}" / f"{level}_{task}_{variant}"
    start = ilc.Start.from_reference(experiments.REFERENCES / f"{task}.npz")
    row = results._row_of(experiments.surrogate_run(out, start, ilc.Target(x, z), 20, spec))
    return {**row, "folder": str(out)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", default="tuning")
    ap.add_argument("--task", default="fwd55", choices=sorted(TASKS))
    ap.add_argument("--variants", default=",".join(VARIANTS))
    a = ap.parse_args()
    variants = a.variants.split(",")
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        raise SystemExit(f"--variants: unknown {unknown}; the variants are {list(VARIANTS)}")
    summary, sections = [], []
    for v in variants:
        row = run(a.level, a.task, v)
        print(f"{a.task} from scratch on {a.level} through MoCap files, {v}: reached at {row['reached_at']}, "
              f"bad landings {row['bad_landing_trials']}")
        for k, e in enumerate(row["errors"], 1):
            print(f"  trial {k:2d}: e_x {e[0]:+6.2f} cm  e_z {e[1]:+6.2f} cm  e_theta {e[2]:+7.2f} deg")
        s = response.stall(row["folder"])
        verdicts = [f"{c} over the last {len(s['last_trials'])} trials before the end: {s['components'][c]['verdict']}"
                    for c in (s["stalled"] if row["reached_at"] is None or row["reached_at"] > 5 else ())]
        for line in verdicts:
            print("  " + line)
        summary.append({"variant": v, "changes on the level": ", ".join(f"{k}={x:g}" for k, x in VARIANTS[v].items())
                        or "none", "reached at": row["reached_at"],
                        "bad landings": ", ".join(map(str, row["bad_landing_trials"])) or "none"})
        sections += [f"## {v}", "", results_file.table([{"trial": k, "e_x (cm)": round(e[0], 2), "e_z (cm)": round(e[1], 2),
                                                          "e_theta (deg)": round(e[2], 2)}
                                                         for k, e in enumerate(row["errors"], 1)]), ""]
        sections += [f"`jumpilc diagnose`: {line}." for line in verdicts] + ([""] if verdicts else [])
    results_file.write(__file__, __doc__, f"`{a.task}` from scratch (its TO reference) on the `{a.level}` level through "
                       "MoCap files, 20 trials, per MoCap variant (\"-\": not reached).\n\n"
                       + results_file.table(summary) + "\n\n" + "\n".join(sections))

if __name__ == "__main__":
    main()
