"""Benchmark: the file-driven hardware loop on the surrogate, per trial, as notebook 06 runs it.

One run of the hardware regime's copy 0 (:func:`jumpilc_core.experiments.surrogate_runs._hardware_job`: the lab's
forward 40 cm reference learned from scratch with our stages, ``scratch``; and the 40 cm jump learned in simulation
moved to the copy, ``sim_skill``), ``--trials`` trials each, in one process, into a temporary folder, after a 2-trial
warm-up run (numba's kernels loaded): each trial the surrogate's simulation and its two files (Motive CSV, robot log),
the ingest (reading, plausibility and clock checks, the log), the update and the next command's files. Median of
``--repeats``; ``--profile`` adds where one run's time goes (cumulative seconds of the loop's main calls).

Last line: the JSON line of :func:`benchmarks.record.record` (also appended to ``build/benchmarks.jsonl``):
``trials``, ``repeats``, per kind ``{kind}_s`` (the run) and ``{kind}_ms_per_trial``, [``parts_s``].

    .venv/bin/python benchmarks/hardware_loop.py [--trials 20] [--repeats 3] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import ROOT, record  # noqa: E402

warnings.filterwarnings("ignore", category=UserWarning)

KINDS = ("scratch", "sim_skill")
PARTS = {"surrogate trial (simulation, files)": "_run_trial", "simulation": "run_trial", "ingest and update": "_advance",
         "update": "next_command", "reading the files": "read_inputs", "robot log written": "write_robot_log",
         "command CSV": "command_csv", "clock search": "clock_offset"}
"""Name -> the function whose cumulative time ``--profile`` reports (the first of that name)."""


def one_run(kind: str, trials: int, folder: Path) -> tuple[float, int]:
    """(wall s, trials run) of one hardware-regime run of copy 0 into ``folder``."""
    from jumpilc_core.experiments import surrogate_runs

    t0 = time.perf_counter()
    r = surrogate_runs._hardware_job((str(folder), str(ROOT / "data" / "skills" / "lab_fwd40.npz"), 0, kind, trials))
    return time.perf_counter() - t0, r["trials"]


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--profile", action="store_true")
    args = ap.parse_args()
    out = {"trials": args.trials, "repeats": args.repeats}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        one_run("scratch", 2, tmp / "warm-up")
        for kind in KINDS:
            runs = [one_run(kind, args.trials, tmp / f"{kind}_{i}") for i in range(args.repeats)]
            wall, n = statistics.median(w for w, _ in runs), runs[0][1]
            out[f"{kind}_s"], out[f"{kind}_ms_per_trial"] = round(wall, 3), round(1e3 * wall / n, 1)
            print(f"{kind}: {wall:.2f} s for {n} trials, {1e3 * wall / n:.0f} ms a trial", flush=True)
        if args.profile:
            prof = cProfile.Profile()
            prof.enable()
            one_run("sim_skill", args.trials, tmp / "profiled")
            prof.disable()
            stats = pstats.Stats(prof).stats
            out["parts_s"] = {}
            for label, fn in PARTS.items():
                cum = [v[3] for (f, _, name), v in stats.items() if name == fn and "jumpilc_core" in f]
                out["parts_s"][label] = round(max(cum), 3) if cum else None
            print("where the time goes (profiled sim_skill run): " + ", ".join(
                f"{k} {v:.2f} s" for k, v in out["parts_s"].items() if v is not None))
    return record("hardware_loop", out)


if __name__ == "__main__":
    main()
