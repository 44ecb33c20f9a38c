"""How the plant answers the learner: predicted vs measured move of the body at N, per update of a run folder.

For each update k of a learning run (simulated or hardware/surrogate): trial k's error at N (the
learner's own, target minus actual, :func:`jumpilc_core.ilc.learning_errors`), the move of the
body at N the QP predicted for its step (``updates.json``: ``predicted_final_error`` is that move
minus the error), and the move trial k+1 measured. The ratio measured / predicted per component
(x, z, pitch) is the plant's sensitivity relative to the SRB model: 1 is a perfect model, 0 no
response, < 0 a response against the prediction. Comparing the predicted move with the error shows
how much of the error the step asked to remove.

Fixed 2026-12-18: until then the script subtracted the error instead of adding it, so its
"predicted change" was the move minus twice the error, and the ratios it printed (quoted in the
issue 15 note of 2026-12-16: x 0.23-0.6, pitch 0.08-0.37) were wrong for x. Measured now, forward
55 cm from the learned 40 cm jump (the tuning task; ``bench/learner_variants.py`` writes the run):
on the nominal plant each step asks for about half the x error (6.9 of 15.1 cm at update 1) and
the plant delivers 0.57-0.84 of the predicted x move; on the ``paper`` surrogate x is delivered at
0.6-0.9 for four updates, then 0.35-0.55, and against the prediction from update 13; pitch: the
step asks for nearly the whole pitch error and the surrogate delivers 0.06-0.6 of it, often with
the opposite sign from update 6.

    .venv/bin/python bench/ilc_response.py RUN_FOLDER

Since 2026-12-21 ``jumpilc diagnose RUN`` (:mod:`jumpilc_core.analysis.response`) measures the same answer from a run folder's
summary and update reports alone (the table's errors at N, no trial log), and names the cause of each component a
run ends outside its tolerance; this script stays for the learner's own errors (the flight continued after an
early touch-down), which only the trial logs give.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from jumpilc_core import ilc
from jumpilc_core.io import files, trial_log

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
        err[k] = ilc.learning_errors(trial_log.TrialLog.load(ilc.trial_path(run, k)), body, n)[n][:3]
        k += 1
    print("update  error before (cm, cm, deg)     predicted move            measured move             measured / predicted")
    for k in sorted(err):
        if str(k) not in updates or k + 1 not in err:
            continue
        # predicted_final_error = Delta x_N - e_k,N (actual minus target): the body's predicted move is
        # Delta x_N = predicted_final_error + e_k,N; measured move: x_{k+1} - x_k = e_k - e_{k+1} (e = ref - x)
        dp = (np.array(updates[str(k)]["predicted_final_error"][:3]) + err[k]) * SCALE
        dm = (err[k] - err[k + 1]) * SCALE
        ratio = np.where(np.abs(dp) > 1e-3, dm / np.where(np.abs(dp) > 1e-3, dp, 1.0), np.nan)
        fmt = lambda v: " ".join(f"{x:+7.2f}" for x in v)  # noqa: E731
        print(f"{k:6d}  {fmt(err[k] * SCALE)}   {fmt(dp)}   {fmt(dm)}   {fmt(ratio)}")


if __name__ == "__main__":
    main()
