"""Where the motors clip in a learning run (:mod:`jumpilc_core.analysis.saturation`), for any run folders, trial 1 and the last.

Notebook 06 records the same census for every surrogate run of Table II (``figures/06_saturation_*.png``,
``findings.md``); this script prints it for any run folder, e.g. a tuning run or a nominal one.

What it showed (2026-12-20, the learner of stop 31; mean |commanded - given| torque of the rear calves over the
rear-only push, first -> last trial, and the share the learner's 0.5 N*m test flags): on the ``paper`` surrogate
the boxes wind up, box (60, 10) cm from scratch 16 -> 64 N*m (64 % -> 100 %), box (50, 20) cm 19 -> 73 N*m: the
learner keeps asking the rear calves for torque that does not arrive; the forward jumps that reach settle at
5-6 N*m (forward 50 cm from the 40 cm jump 9 -> 6). On ``mild`` 2-3 N*m in every run, though the test flags
64-92 % of the push: differences of that size are no limit (:mod:`jumpilc_core.analysis.saturation`). On the nominal
plant's box (50, 40) cm 0.1-0.9 N*m (7-38 %). With the learner of stop 30, the mean over the flagged instants only:
14 N*m at trial 1 of forward 50 cm from the 40 cm jump, 24 -> 65 N*m over box (60, 10) cm from scratch.

    .venv/bin/python bench/plant_saturation.py RUN_FOLDER [RUN_FOLDER ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jumpilc_core.analysis import saturation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    for run in map(Path, args.runs):
        rows = saturation.run_census(run)
        print(run)
        for row in {r["k"]: r for r in (rows[0], rows[-1])}.values():
            print(f"  trial {row['k']:2d}: " + "; ".join(f"{name} {100 * c['clipped']:.0f} % ({c['excess_nm']:.1f} N*m)"
                                                       for name, c in row.items() if name not in ("k", "qp_at_bound")))
            if row.get("qp_at_bound"):
                print("    the update after it: QP torque rows at their bound " +
                      ", ".join(f"{kind} {n}" for kind, n in row["qp_at_bound"].items()))


if __name__ == "__main__":
    main()
