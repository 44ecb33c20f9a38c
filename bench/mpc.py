"""SRB-MPC baseline: solve time per call on one box (50, 20) cm jump (simulation, 3D plant, hard ground).

Prints the median, 95th percentile and maximum solve time per call (build of the condensed QP +
OSQP solve, warm-started) and the landing error. Last line: one JSON object. Goal: median <= 2 ms
(500 Hz). The MPC's weights are chosen on the tuning set (``jumpilc_core.experiments.tuning.mpc_study``,
notebook ``00_tuning``), not here. Run from the repo root: ``.venv/bin/python bench/mpc.py``.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

try:
    from jumpilc_core import ilc
    from jumpilc_core.baselines import srb_mpc
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import ilc
    from jumpilc_core.baselines import srb_mpc

REFERENCES = Path(__file__).resolve().parents[1] / "data" / "references"
TASKS = {"box50x20": ("box50x20.npz", 0.5, 0.2)}


def jump(task: str, cfg: srb_mpc.MPCConfig, folder: Path) -> dict:
    """One MPC jump of ``task``; its summary row."""
    ref, x, z = TASKS[task]
    return srb_mpc.run(ilc.Start.from_reference(REFERENCES / ref), ilc.Target(x, z), folder, cfg=cfg)["trials"][0]


def main() -> dict:
    """Run the timing; return the final JSON object."""
    base = srb_mpc.MPCConfig()
    with tempfile.TemporaryDirectory() as tmp:
        out = {}
        row = jump("box50x20", base, Path(tmp) / "timing")
        ms = row["mpc_solve_ms"]
        print(f"box (50, 20) cm, MPC in the loop: solve median {ms['median']:.2f} ms, p95 {ms['p95']:.2f} ms, "
              f"max {ms['max']:.2f} ms over {ms['calls']} calls; landing e = ({row['e_x_cm']:+.1f} cm, "
              f"{row['e_z_cm']:+.1f} cm, {row['e_theta_deg']:+.1f} deg)")
        out.update({"median_ms": round(ms["median"], 3), "p95_ms": round(ms["p95"], 3), "max_ms": round(ms["max"], 3),
                    "calls": ms["calls"], "goal_ms": 2.0, "box50x20_error": [round(row[k], 2) for k in
                                                                            ("e_x_cm", "e_z_cm", "e_theta_deg")]})
    return out


if __name__ == "__main__":
    print(json.dumps(main()))
