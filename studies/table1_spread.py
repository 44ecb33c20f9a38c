"""How much of a Table I count is the case, how much the one plant it ran on? The proposed ILC on perturbed copies.

Table I runs each learner once per case (forward 60 cm on soft ground, hard ground, with a 2 kg payload) on one
plant. This script runs the proposed ILC again on K seeded copies of a case's plant (:func:`jumpilc_core.experiments.tuning_set.perturbed`:
trunk mass +-3 %, ground stiffness +-15 %, joint friction +-30 % where the plant has any), on the nominal plant or with
a surrogate level's robot-side gap (``--gap paper``: Table I's second regime; simulation state, no MoCap), from the
forward 60 cm TO reference, up to 20 trials, stopping at the target. Copy 0 is the table's own plant and reproduces
its count. It chooses nothing: it says whether a row's count is what the case costs the learner or one draw of it.
Simulation. Unsafe trials: bad landings and crash trials.

``--workers``: local Dask workers (1: in this process; the results do not depend on it). Simulation; about 4 min on
2 workers at ``--copies 4`` with every case (run folders kept in ``--out`` and reused while the code is). Results:
``studies/results/table1_spread.md`` (and ``rows.json`` in ``--out``).

    .venv/bin/python studies/table1_spread.py [--gap paper|none] [--copies 4] [--cases "soft ground,2 kg payload"]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.experiments import results, runner, tuning_set  # noqa: E402
from studies import results_file  # noqa: E402

OUT = results_file.BUILD / "table1_spread"


def _job(args) -> dict:
    out, case, gap, copy = args
    runner._job_logging()
    folder = Path(out) / f"{gap}_{results._slug(case)}_copy{copy}"
    plant = tuning_set.perturbed(experiments.table1_plant(case, gap), copy)
    s = sim.learn(ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6), folder, plant,
                  max_trials=20, on_trial=runner._trial_line(folder.name))
    unsafe = sum(bool(r["bad_landing"] or r["crashed"]) for r in s["trials"])
    return {"case": case, "gap": gap, "copy": copy, "reached_at": s["reached_at_trial"], "unsafe_trials": unsafe}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gap", default="paper", help="a surrogate level, or none: the nominal plant (default: %(default)s)")
    ap.add_argument("--copies", type=int, default=4, help="perturbed copies besides the plant itself")
    ap.add_argument("--cases", default=",".join(experiments.CONDITIONS), help="Table I cases, comma-separated")
    ap.add_argument("--out", type=Path, default=None,
                    help="run folders (default: build/studies/table1_spread/code-<code key>, reused while the code is)")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    cases = a.cases.split(",")
    unknown = [c for c in cases if c not in experiments.CONDITIONS]
    if unknown:
        raise SystemExit(f"--cases: unknown {unknown}; Table I's are {list(experiments.CONDITIONS)}")
    out = a.out or OUT / f"code-{experiments.code_key()}"
    rows = experiments.run_tasks(_job, [(out, c, a.gap, i) for c in cases for i in range(a.copies + 1)], a.workers)
    table = []
    for c in cases:
        cells = ", ".join(f"{r['reached_at'] or '-'} ({r['unsafe_trials']} unsafe)" for r in rows if r["case"] == c)
        print(f"{c} ({a.gap}): {cells}")
        table.append({"case": c, "gap": a.gap, **{f"copy {r['copy']}": f"{r['reached_at'] or '-'} ({r['unsafe_trials']} unsafe)"
                                                  for r in rows if r["case"] == c}})
    out.mkdir(parents=True, exist_ok=True)
    (out / "rows.json").write_text(json.dumps(rows, indent=1))
    results_file.write(__file__, __doc__, "Table I's proposed ILC, forward 60 cm from its TO reference, up to 20 trials, "
                       f"on copies 0-{a.copies} of each case's plant (copy 0: the table's own). Cell: the trial that "
                       "reached the target (\"-\": not in 20) and the unsafe trials (bad landings and crash trials).\n\n"
                       + results_file.table(table))


if __name__ == "__main__":
    main()
