"""Benchmark: wall time of one simulated 1.5 s jump trial, as a real-time factor.

What is measured: ``sim.run_trial(plant, control.handset_jump(0.3), 1.5)`` on hard ground — the
whole trial (settle + reset, the compiled 1 kHz loop of sensing, control, motor model, ground model
and two 0.5 ms MuJoCo steps per control step, then building the :class:`TrialLog` with its derived
quantities and events). The plant is built once per mode (model compilation is not timed) and one
warm-up trial pays the numba compilation. Then 5 timed trials (``time.perf_counter``) per mode.
Real-time factor RTF = 1.5 s simulated / wall time; the goal is RTF >= 20.

Output: one human-readable line per mode (median, min, max), then as the final line one JSON object
``{"rtf_3d": ..., "rtf_planar": ..., "trial_s": 1.5, "repeats": 5, "goal": 20}``.

Run from the repository root: ``.venv/bin/python bench/rollout.py``.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

try:
    import jumpilc_core  # noqa: F401
except ImportError:  # not installed: run from the checkout
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from jumpilc_core import control, sim
from jumpilc_core.model import world  # noqa: E402

TRIAL_S = 1.5
REPEATS = 5
GOAL_RTF = 20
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


def main() -> int:
    """Run the benchmark for every mode and print the results; return 0."""
    result = {}
    for mode in MODES:
        rtf = [TRIAL_S / w for w in time_mode(mode)]
        med = statistics.median(rtf)
        print(f"{mode:>6}: real-time factor median {med:7.2f}  (min {min(rtf):.2f}, max {max(rtf):.2f}) "
              f"over {REPEATS} trials of {TRIAL_S} s; wall median {1000 * TRIAL_S / med:.1f} ms; goal {GOAL_RTF}")
        result[f"rtf_{mode}"] = round(med, 2)
    print(json.dumps({"rtf_3d": result["rtf_3d"], "rtf_planar": result["rtf_planar"], "trial_s": TRIAL_S,
                      "repeats": REPEATS, "goal": GOAL_RTF}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
