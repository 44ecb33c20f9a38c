"""Benchmark: build + solve time of one ILC update (1 ms resolution), per stage, sparse vs dense.

Measured on the first simulated trial of the forward 60 cm reference (3D plant, hard ground):
* sparse: :func:`jumpilc_core.ilc.ilc_update` as the learner runs it (reduced lifted form,
  qpsolvers + the configured solver, with the leg-reach rows and stance trust region), median of
  ``repeats`` calls per stage; also the same sparse form of the paper's QP alone (no reach rows, no
  trust region), which is what the dense form builds;
* dense: the paper's compact QP with the condensed Hessian W = 2(G^T Q^e G + Q^u) and
  h = -2 G^T Q^e e built from the lifted G (same input constraints, Clarabel), one call per stage.
The ratio is dense / sparse on the same (paper's) QP.
Prints a line per measurement and, last, one JSON line with medians (s) and the dense/sparse ratio.
Run from the repo root: ``.venv/bin/python bench/ilc_qp.py``.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
import warnings
from pathlib import Path

try:
    from jumpilc_core import ilc, sim, srb
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import ilc, sim, srb

warnings.filterwarnings("ignore", category=UserWarning)


def dense_update(log, u, body, sched, stage, cfg, model) -> float:
    """Build and solve the condensed (dense-Hessian) QP; return the wall time, s."""
    t0 = time.perf_counter()
    ilc.condensed_update(log, u, body, sched, stage, cfg, model)
    return time.perf_counter() - t0


def main(repeats: int = 5) -> dict:
    """Run the benchmark; return the summary (seconds)."""
    # the committed reference (tests check it is current); a bench never writes tracked files
    start = ilc.Start.from_reference(Path(__file__).resolve().parents[1] / "data" / "references" / "fwd60.npz")
    plant = sim.Plant(ilc.plant_for(ilc.Target(0.6)))
    log = sim.run_trial(plant, start.command, 1.5)
    sched = ilc.Schedule.of(start.command)
    body = start.target_state(ilc.Target(0.6))
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = start.command.u[: sched.n_c]
    cfg = ilc.ILCConfig()
    paper = ilc.ILCConfig().paper_literal()  # the paper's QP as written (same sparse form)

    def median_time(c, stage):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            _, rep = ilc.ilc_update(log, u, body, sched, stage, c, model)
            times.append(time.perf_counter() - t0)
        return statistics.median(times), rep

    out = {}
    for stage in (1, 2, 3):
        sparse, rep = median_time(cfg, stage)
        sparse_paper, rep_p = median_time(paper, stage)
        dense = dense_update(log, u, body, sched, stage, paper, model)
        print(f"stage {stage}: sparse build+solve median {sparse * 1e3:7.1f} ms ({rep['n_variables']} variables, "
              f"{cfg.solver}); paper's QP sparse {sparse_paper * 1e3:7.1f} ms ({rep_p['n_variables']} variables), "
              f"dense condensed {dense * 1e3:8.1f} ms; ratio {dense / sparse_paper:5.1f}")
        out[f"stage{stage}_sparse_s"] = round(sparse, 4)
        out[f"stage{stage}_paper_qp_sparse_s"] = round(sparse_paper, 4)
        out[f"stage{stage}_dense_s"] = round(dense, 4)
        out[f"stage{stage}_ratio"] = round(dense / sparse_paper, 2)
    out.update({"solver": cfg.solver, "input_variables": int(rep["n_input_variables"]), "repeats": repeats,
                "goal_s": 0.02})
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
