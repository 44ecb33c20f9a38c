"""Where the motors clip in a learning run (:mod:`jumpilc_core.saturation`), for any run folders, trial 1 and the last.

Notebook 06 records the same census for every surrogate run of Table II (``figures/06_saturation_*.png``,
``findings.md``); this script prints it for any run folder, e.g. a tuning run or a nominal one.

What it showed (2026-12-20, the learner of stop 30): on the ``paper`` surrogate the rear calves clip in
93-100 % of the rear-only push, 14 N*m short of the command at trial 1 of forward 50 cm from the
surrogate-learned 40 cm jump and 24 -> 65 N*m from trial 1 to trial 20 of box (60, 10) cm from scratch (the
learner keeps asking for torque that does not arrive); on the ``tuning`` gap plant 87-100 % at 7-18 N*m; on
the nominal plant's box (50, 40) cm 2-38 % at 1-2 N*m. The 0.5-2.5 N*m seen on nearly every surrogate motor,
in every phase, is the command-to-estimate latency (2-3 ms), not a limit.

    .venv/bin/python bench/plant_saturation.py RUN_FOLDER [RUN_FOLDER ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jumpilc_core import saturation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    for run in map(Path, args.runs):
        rows = saturation.run_census(run)
        print(run)
        for row in {r["k"]: r for r in (rows[0], rows[-1])}.values():
            print(f"  trial {row['k']:2d}: " + "; ".join(f"{name} {100 * c['clipped']:.0f} % ({c['excess_nm']:.1f} N*m)"
                                                       for name, c in row.items() if name != "k"))


if __name__ == "__main__":
    main()
