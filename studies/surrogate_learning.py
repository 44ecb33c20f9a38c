"""Which of the ``paper`` surrogate's sources stops the learner: Stage III runs with one source removed or added alone.

Forward 55 cm from the learned forward 40 cm jump (a tuning task), :data:`MAX_TRIALS` trials, the code's learner,
on: the ``paper`` surrogate's plant with one source set back to the model's value ("paper minus"), and the model
(``ideal``) with only that source ("model plus"); simulation state, no MoCap (like
:meth:`jumpilc_core.sim.surrogate.Surrogate.plant_config`). Per run: the trial that reached the target, the unsafe
(bad-landing or crash) trials, and e_theta of the first trials. ``figures/surrogate_sources.md`` shows each
source's effect on the first trial of the 40 cm jump; this shows its effect on learning. ``--sources`` limits the
sources, ``--workers`` the local Dask workers (1: in this process; the results do not depend on it). Simulation;
about 25 s of CPU in all. Results: ``studies/results/surrogate_learning.md``.

    .venv/bin/python studies/surrogate_learning.py [--sources gear_efficiency,latency_s] [--workers 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.sim import surrogate  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

TASK = (0.55, 0.0)
MAX_TRIALS = 15


def _job(args) -> dict:
    out, mode, name = args
    ideal, paper = surrogate.level("ideal"), surrogate.level("paper")
    spec = (dataclasses.replace(paper, **{name: getattr(ideal, name)}) if mode == "paper minus"
            else dataclasses.replace(ideal, **{name: getattr(paper, name)}))
    target = ilc.Target(*TASK)
    start = ilc.Start.from_skill(experiments.cached_skill("fwd40"))
    s = sim.learn(start, target, Path(out) / f"{mode.replace(' ', '_')}_{name}", spec.plant_config(target),
                  ilc.ILCConfig(stages="goal"), max_trials=MAX_TRIALS)
    return {"mode": mode, "source": name, "reached_at": s["reached_at_trial"],
            "unsafe_trials": sum(bool(r["bad_landing"] or r["crashed"]) for r in s["trials"]),
            "e_theta_deg": [round(r["e_theta_deg"], 1) for r in s["trials"]][:6]}


def main() -> None:
    ideal, paper = surrogate.level("ideal"), surrogate.level("paper")
    names = [k for k in surrogate.PLANT_SOURCES if getattr(ideal, k) != getattr(paper, k)]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sources", default=",".join(names), help="the sources (default: every one the level sets)")
    ap.add_argument("--workers", type=int, default=2, help="local Dask workers (default: %(default)s)")
    a = ap.parse_args()
    chosen = a.sources.split(",")
    unknown = [n for n in chosen if n not in names]
    if unknown:
        raise SystemExit(f"--sources: unknown {unknown}; the level's sources are {names}")
    experiments.cached_skill("fwd40")
    with tempfile.TemporaryDirectory() as tmp:
        rows = experiments.run_tasks(_job, [(tmp, m, n) for m in ("paper minus", "model plus") for n in chosen],
                                     a.workers)
    for r in rows:
        print(f"{r['mode']:12s} {r['source']:22s} reached {r['reached_at'] or '-':>3}  unsafe {r['unsafe_trials']:2d}  "
              f"e_theta {r['e_theta_deg']}")
    table = [{"mode": r["mode"], "source": r["source"], "reached at": r["reached_at"], "unsafe trials": r["unsafe_trials"],
              "e_theta of trials 1-6 (deg)": ", ".join(f"{v:g}" for v in r["e_theta_deg"])} for r in rows]
    results_file.write(__file__, __doc__, f"Forward 55 cm from the learned forward 40 cm jump, Stage III, up to "
                       f"{MAX_TRIALS} trials, simulation state. \"paper minus\": the `paper` level with the source "
                       "set back to the model's value; \"model plus\": the model with only that source. "
                       "\"-\": not reached.\n\n" + results_file.table(table))


if __name__ == "__main__":
    main()
