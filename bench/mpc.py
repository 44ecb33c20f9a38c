"""SRB-MPC baseline: solve time per call, and (``--sweep``) the weight sweep its defaults come from.

Default: one box (50, 20) cm jump with the MPC in the loop (3D plant, hard ground). Prints the
median, 95th percentile and maximum solve time per call (build of the condensed QP + OSQP solve,
warm-started), and the landing error. Last line: one JSON object. Goal: median <= 2 ms (500 Hz).

``--sweep``: the state-position weight (x, z and pitch scaled together) and the force weight R,
on forward 60 cm and box (50, 20) cm. Each setting is scored by the worse of the two jumps'
max(|e_x| / 1 cm, |e_z| / 2 cm, |e_theta| / 2 deg), the learner's tolerances. The best setting is
``mpc.MPCConfig``'s default. Run from the repo root: ``.venv/bin/python bench/mpc.py [--sweep]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import tempfile
from pathlib import Path

try:
    from jumpilc_core import ilc, mpc
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import ilc, mpc

REFERENCES = Path(__file__).resolve().parents[1] / "data" / "references"
TASKS = {"fwd60": ("fwd60.npz", 0.6, 0.0), "box50x20": ("box50x20.npz", 0.5, 0.2)}


def jump(task: str, cfg: mpc.MPCConfig, folder: Path) -> dict:
    """One MPC jump of ``task``; its summary row."""
    ref, x, z = TASKS[task]
    return mpc.run(ilc.Start.from_reference(REFERENCES / ref), ilc.Target(x, z), folder, cfg=cfg)["trials"][0]


def score(row: dict) -> float:
    """Worst error relative to the learner's tolerances (1 cm, 2 cm, 2 deg)."""
    return max(abs(row["e_x_cm"]) / 1.0, abs(row["e_z_cm"]) / 2.0, abs(row["e_theta_deg"]) / 2.0)


def main(sweep: bool = False) -> dict:
    """Run the timing (and the sweep); return the final JSON object."""
    base = mpc.MPCConfig()
    with tempfile.TemporaryDirectory() as tmp:
        out = {}
        if sweep:
            results = []
            for wp, r in itertools.product((50.0, 200.0, 1000.0), (1e-5, 1e-4, 1e-3)):
                cfg = dataclasses.replace(base, q=(wp, wp, wp / 2, *base.q[3:]), r=r)
                rows = {t: jump(t, cfg, Path(tmp) / f"{t}_{wp:g}_{r:g}") for t in TASKS}
                s = max(score(v) for v in rows.values())
                results.append({"position_weight": wp, "r": r, "score": round(s, 3),
                                **{t: [round(v[k], 2) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")]
                                   for t, v in rows.items()}})
                print(json.dumps(results[-1]), flush=True)
            out["sweep_best"] = min(results, key=lambda d: d["score"])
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
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sweep", action="store_true", help="also run the weight sweep")
    print(json.dumps(main(p.parse_args().sweep)))
