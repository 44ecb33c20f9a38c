"""Diagnosis: what changed between trials 1 and 2 of a learning run, against what the learner predicted.

Every 20 ms of the contact phase (and just after): the rear-joint reference change and the joints'
actual change (mrad), the measured and the commanded change of the rear ground force (N), and the
SRB-predicted against the actual change of the trunk's x, z (cm) and pitch (deg). Shows where the
plant leaves the SRB model on the first step of a transfer (e.g. the rear-leg phase pitch). RUN is a
learning run's folder (``config.json``, ``trials/``, ``commands/``, ``forces/``); trials K and K+1 (default 1).
Seconds. Results: ``studies/results/ilc_first_step.md`` (the table and the per-phase means, for the last folder and
K it was run on).

    .venv/bin/python studies/ilc_first_step.py RUN [K]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import ilc  # noqa: E402
from jumpilc_core.io import trial_log  # noqa: E402
from jumpilc_core.model import srb  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""


def compare(run: str, k: int = 1) -> tuple[list[dict], dict]:
    """Print the comparison of trials k and k+1 of run folder ``run``; return its rows and the per-phase means."""
    run = Path(run)
    l1 = trial_log.TrialLog.load(run / "trials" / f"trial_{k:03d}.npz")
    l2 = trial_log.TrialLog.load(run / "trials" / f"trial_{k + 1:03d}.npz")
    c1, c2 = ilc.load_command(run, k), ilc.load_command(run, k + 1)
    u1, u2 = np.load(run / "forces" / f"u_{k:03d}.npy"), np.load(run / "forces" / f"u_{k + 1:03d}.npy")
    start = ilc.Start.from_config(json.loads((run / "config.json").read_text())["start"])
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    dx = srb.predict_state_change(srb.input_matrices(l1, sched.n_c, model), u2 - u1, sched.n_c)
    t = l1.t
    ref = [np.stack([np.interp(t, c.t_ref, c.q_ref[:, j]) for j in range(4)], 1) for c in (c1, c2)]
    q1, q2 = l1.sagittal_q(), l2.sagittal_q()
    X1, X2 = l1.body_state(), l2.body_state()
    f1, f2 = l1.foot_force[:, 2:, :].sum(1), l2.foot_force[:, 2:, :].sum(1)
    print("   t | d q_ref hip knee | d q hip knee | dF meas x z | dF cmd x z | dx pred/act cm | dz pred/act cm"
          " | dpitch pred/act deg")
    rows = []
    for i in range(200, sched.n_c + 21, 20):
        j = min(i, sched.n_c)
        du = (u2[i] - u1[i])[2:] if i < sched.n_c else np.zeros(2)
        dr, dq = 1e3 * (ref[1][i] - ref[0][i])[2:], 1e3 * (q2[i] - q1[i])[2:]
        print(f"{i:4d} | {dr[0]:+7.1f} {dr[1]:+7.1f} | {dq[0]:+6.1f} {dq[1]:+6.1f} | {f2[i, 0] - f1[i, 0]:+6.1f} "
              f"{f2[i, 2] - f1[i, 2]:+6.1f} | {du[0]:+5.1f} {du[1]:+5.1f} | {100 * dx[j, 0]:+5.2f}/{100 * (X2[i, 0] - X1[i, 0]):+5.2f}"
              f" | {100 * dx[j, 1]:+5.2f}/{100 * (X2[i, 1] - X1[i, 1]):+5.2f} | {np.rad2deg(dx[j, 2]):+5.2f}/"
              f"{np.rad2deg(X2[i, 2] - X1[i, 2]):+5.2f}")
        rows.append({"t (ms)": i, "d q_ref rear hip, knee (mrad)": f"{dr[0]:+.1f}, {dr[1]:+.1f}",
                     "d q rear hip, knee (mrad)": f"{dq[0]:+.1f}, {dq[1]:+.1f}",
                     "dF rear measured x, z (N)": f"{f2[i, 0] - f1[i, 0]:+.1f}, {f2[i, 2] - f1[i, 2]:+.1f}",
                     "dF rear commanded x, z (N)": f"{du[0]:+.1f}, {du[1]:+.1f}",
                     "dx predicted / actual (cm)": f"{100 * dx[j, 0]:+.2f} / {100 * (X2[i, 0] - X1[i, 0]):+.2f}",
                     "dz predicted / actual (cm)": f"{100 * dx[j, 1]:+.2f} / {100 * (X2[i, 1] - X1[i, 1]):+.2f}",
                     "dpitch predicted / actual (deg)": f"{np.rad2deg(dx[j, 2]):+.2f} / {np.rad2deg(X2[i, 2] - X1[i, 2]):+.2f}"})
    out = {}
    for name, (a, b) in {"all_leg": (0, sched.n_dc), "rear_leg": (sched.n_dc, sched.n_c)}.items():
        out[name] = {"rear_force_change_measured_n": [round(float((f2 - f1)[a:b, 0].mean()), 2),
                                                       round(float((f2 - f1)[a:b, 2].mean()), 2)],
                     "rear_force_change_commanded_n": [round(float((u2 - u1)[a:b, 2].mean()), 2),
                                                        round(float((u2 - u1)[a:b, 3].mean()), 2)]}
    out["pitch_change_at_contact_end_deg"] = {"predicted": round(float(np.rad2deg(dx[sched.n_c, 2])), 2),
                                              "actual": round(float(np.rad2deg(X2[sched.n_c, 2] - X1[sched.n_c, 2])), 2)}
    return rows, out


def main(argv: list[str] | None = None) -> dict:
    """The command line: RUN [K]; writes the results file and returns the per-phase means."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        sys.exit(__doc__)
    run, k = argv[0], int(argv[1]) if len(argv) > 1 else 1
    rows, out = compare(run, k)
    print(json.dumps(out))
    target = json.loads((Path(run) / "config.json").read_text())["target"]
    results_file.write(__file__, __doc__, f"Run folder `{run}` (target {target}), trial {k + 1} against trial {k}, "
                       "rear legs, every 20 ms of the contact phase and just after; predicted: the SRB model from "
                       f"trial {k}'s log and the force change.\n\n" + results_file.table(rows)
                       + "\n\nPer-phase means (N) and the pitch change at the end of contact (deg):\n\n"
                       + results_file.json_block(out), source=results_file.run_source(run), argv=argv)
    return out


if __name__ == "__main__":
    main()
