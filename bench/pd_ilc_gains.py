"""PD-type ILC baseline: the learning-gain sweep its defaults come from (simulation, 3D, hard ground).

For each (L_p, L_d) the PD-type ILC learns forward 60 cm from the TO reference for 20 trials
(``ilc.learn(..., method="pd-ilc")``). Printed: the tracking criterion epsilon (mean |q - q_ref|
per sagittal joint, rad) at trial 1 and trial 20, its reduction, and the final landing error.
The law's own objective is joint tracking, so the default is the setting with the lowest mean
epsilon at trial 20 among those without a bad landing: what its authors would tune for.
Last line: one JSON object with every setting and the best.
Run from the repo root: ``.venv/bin/python bench/pd_ilc_gains.py`` (about 1 min on 2 cores).
"""

from __future__ import annotations

import itertools
import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

try:
    from jumpilc_core import baselines, ilc
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import baselines, ilc

REF = Path(__file__).resolve().parents[1] / "data" / "references" / "fwd60.npz"
LP = (5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0)
LD = (0.0, 0.05, 0.1, 0.5)


def _run(args) -> dict:
    lp, ld, tmp = args
    s = ilc.learn(ilc.Start.from_reference(REF), ilc.Target(0.6), Path(tmp) / f"lp{lp:g}_ld{ld:g}",
                  method="pd-ilc", pd_config=baselines.PDILCConfig(lp=lp, ld=ld), max_trials=20,
                  stop_when_reached=False)
    r = s["trials"]
    e1, en = r[0]["joint_err_rad"], r[-1]["joint_err_rad"]
    return {"lp": lp, "ld": ld, "eps_1": [round(v, 5) for v in e1], "eps_20": [round(v, 5) for v in en],
            "mean_eps_20": round(sum(en) / 4, 5), "reduction": [round(1 - b / a, 3) for a, b in zip(e1, en)],
            "bad_landings": int(sum(x["bad_landing"] for x in r)),
            "final": [round(r[-1][k], 2) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")]}


def main() -> dict:
    """Run the sweep; return every setting and the best."""
    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(2) as ex:
        rows = list(ex.map(_run, [(lp, ld, tmp) for lp, ld in itertools.product(LP, LD)]))
    for row in rows:
        print(json.dumps(row))
    ok = [r for r in rows if r["bad_landings"] == 0]
    return {"best": min(ok, key=lambda r: r["mean_eps_20"]) if ok else None, "settings": len(rows)}


if __name__ == "__main__":
    print(json.dumps(main()))
