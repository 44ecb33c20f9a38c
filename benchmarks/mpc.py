"""Benchmark: the SRB-MPC baseline's solve time per call on one box (50, 20) cm jump (simulation, 3D plant, hard ground).

Prints the median, 95th percentile and maximum solve time per call (build of the condensed QP +
OSQP solve, warm-started) and the landing error, then the JSON line of :func:`benchmarks.record.record`
(also appended to ``build/benchmarks.jsonl``): ``median_ms``, ``p95_ms``, ``max_ms``, ``calls``,
``goal_ms`` (the median aimed at, :data:`GOAL_MS`: the MPC's 500 Hz) and ``box50x20_error``
(e_x cm, e_z cm, e_theta deg at landing). The MPC's weights are chosen on the tuning set
(``jumpilc_core.experiments.tuning.mpc_study``, notebook ``00_tuning``), not here.

    .venv/bin/python benchmarks/mpc.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import ROOT, record  # noqa: E402
from jumpilc_core import ilc  # noqa: E402
from jumpilc_core.baselines import srb_mpc  # noqa: E402

REFERENCES = ROOT / "data" / "references"
TASKS = {"box50x20": ("box50x20.npz", 0.5, 0.2)}
GOAL_MS = 2.0
"""The median solve time aimed at, ms (recorded as ``goal_ms``)."""


def jump(task: str, cfg: srb_mpc.MPCConfig, folder: Path) -> dict:
    """One MPC jump of ``task``; its summary row."""
    ref, x, z = TASKS[task]
    return srb_mpc.run(ilc.Start.from_reference(REFERENCES / ref), ilc.Target(x, z), folder, cfg=cfg)["trials"][0]


def measure() -> dict:
    """Run the timing; return the figures."""
    base = srb_mpc.MPCConfig()
    with tempfile.TemporaryDirectory() as tmp:
        row = jump("box50x20", base, Path(tmp) / "timing")
    ms = row["mpc_solve_ms"]
    print(f"box (50, 20) cm, MPC in the loop: solve median {ms['median']:.2f} ms, p95 {ms['p95']:.2f} ms, "
          f"max {ms['max']:.2f} ms over {ms['calls']} calls; landing e = ({row['e_x_cm']:+.1f} cm, "
          f"{row['e_z_cm']:+.1f} cm, {row['e_theta_deg']:+.1f} deg)")
    return {"median_ms": round(ms["median"], 3), "p95_ms": round(ms["p95"], 3), "max_ms": round(ms["max"], 3),
            "calls": ms["calls"], "goal_ms": GOAL_MS,
            "box50x20_error": [round(row[k], 2) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")]}


def main() -> dict:
    return record("mpc", measure())


if __name__ == "__main__":
    main()
