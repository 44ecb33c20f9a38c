"""How the plant answers the learner: predicted vs measured change of the final error, per update of a run folder.

For each update k of a learning run (simulated or hardware/surrogate), the QP's predicted final
error after the update (``updates.json``: ``predicted_final_error``) is compared with what trial
k+1 measured (the learner's own errors at N, :func:`jumpilc_core.ilc.learning_errors`). The ratio
measured / predicted per component (x, z, pitch) is the plant's sensitivity relative to the SRB
model: 1 is a perfect model, 0 no response, < 0 a response against the prediction (issue 15: on
the ``paper`` surrogate, x answered at 0.23-0.6, pitch at 0.08-0.37, and pitch reversed sign from
trial 12 of the forward 40 cm run, which then diverged).

    .venv/bin/python bench/ilc_response.py RUN_FOLDER
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from jumpilc_core import files, ilc, trial

SCALE = np.array([100.0, 100.0, np.rad2deg(1.0)])  # m, m, rad -> cm, cm, deg


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a learning run folder (config.json, trials/, updates.json)")
    run = ap.parse_args().run
    cfg = files.read_json(run / "config.json")
    start, target = ilc.Start.from_config(cfg["start"]), ilc.Target(**cfg["target"])
    body, n = start.target_state(target), ilc.Schedule.of(start.command).n
    updates = files.read_json(run / "updates.json")
    err = {}
    k = 1
    while ilc.trial_path(run, k).exists():
        err[k] = ilc.learning_errors(trial.TrialLog.load(ilc.trial_path(run, k)), body, n)[n][:3]
        k += 1
    print("update  predicted change (cm, cm, deg)     measured change          measured / predicted")
    for k in sorted(err):
        if str(k) not in updates or k + 1 not in err:
            continue
        dp = (np.array(updates[str(k)]["predicted_final_error"][:3]) - err[k]) * SCALE
        dm = (err[k + 1] - err[k]) * SCALE
        ratio = np.where(np.abs(dp) > 1e-3, dm / np.where(np.abs(dp) > 1e-3, dp, 1.0), np.nan)
        fmt = lambda v: " ".join(f"{x:+7.2f}" for x in v)  # noqa: E731
        print(f"{k:6d}  {fmt(dp)}   {fmt(dm)}   {fmt(ratio)}")


if __name__ == "__main__":
    main()
