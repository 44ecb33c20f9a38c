"""Benchmark: wall time of one simulated 1.5 s jump trial, as a real-time factor, 3D and planar plants.

What is measured: ``sim.run_trial(plant, control.handset_jump(0.3), 1.5)`` on hard ground -- the
whole trial (settle + reset, the compiled 1 kHz loop of sensing, control, motor model, ground model
and two 0.5 ms MuJoCo steps per control step, then building the :class:`TrialLog` with its derived
quantities and events). The plant is built once per mode (model compilation is not timed) and one
warm-up trial pays the numba compilation. Then ``REPEATS`` timed trials (``time.perf_counter``) per mode.
Real-time factor RTF = simulated time / wall time; ``goal`` is the RTF aimed at (:data:`GOAL_RTF`).

Output: one human-readable line per mode (median, min, max), then the JSON line of
:func:`benchmarks.record.record` (also appended to ``build/benchmarks.jsonl``): ``rtf_3d``, ``rtf_planar``
(medians), ``trial_s``, ``repeats``, ``goal``. A few seconds.

    .venv/bin/python benchmarks/rollout.py
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import record  # noqa: E402
from jumpilc_core import control, sim  # noqa: E402
from jumpilc_core.model import world  # noqa: E402

TRIAL_S = 1.5
REPEATS = 5
GOAL_RTF = 20
"""The real-time factor aimed at (recorded as ``goal``)."""
MODES = ("3d", "planar")


def time_mode(mode: str, repeats: int = REPEATS, duration: float = TRIAL_S) -> list[float]:
    """Wall times (s) of ``repeats`` trials of ``duration`` s on the ``mode`` plant, after one warm-up."""
    plant = sim.Plant(sim.PlantConfig(mode=mode, ground=world.Ground.hard()))
    cmd = control.handset_jump(0.3)
    sim.run_trial(plant, cmd, duration)  # warm-up: numba compilation, caches
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.run_trial(plant, cmd, duration)
        walls.append(time.perf_counter() - t0)
    return walls


def main() -> dict:
    """Run the benchmark for every mode, print the results and record them; return the record."""
    result = {}
    for mode in MODES:
        rtf = [TRIAL_S / w for w in time_mode(mode)]
        med = statistics.median(rtf)
        print(f"{mode:>6}: real-time factor median {med:7.2f}  (min {min(rtf):.2f}, max {max(rtf):.2f}) "
              f"over {REPEATS} trials of {TRIAL_S} s; wall median {1000 * TRIAL_S / med:.1f} ms; goal {GOAL_RTF}")
        result[f"rtf_{mode}"] = round(med, 2)
    return record("rollout", {"rtf_3d": result["rtf_3d"], "rtf_planar": result["rtf_planar"], "trial_s": TRIAL_S,
                              "repeats": REPEATS, "goal": GOAL_RTF})


if __name__ == "__main__":
    main()
