"""Which of the harder tuning set's values cost the table rows it lost (issue 15, fifteenth session; simulation).

``bench/patches/issue15_harder_tuning_set.diff`` (the tuning set with box (70, 35) cm from the 40 cm jump and box
(45, 15) cm from scratch on the tuning gap, and the nine values ``make tuning`` chose on it) was not adopted. It lost
the ``paper`` surrogate's forward 50 cm from its jump (2 -> 11) and the sim-learned 40 cm jump on it (7 -> 11 more),
and moved the nominal box (50, 40) cm from the 60 cm jump from 9 to 18. This script reruns one of those rows in one
process with the patch's values and one of them set back to stop 33's, so each value's share can be seen. It runs
in a clone with the patch applied:

    git clone -q . /tmp/harder && (cd /tmp/harder && git apply bench/patches/issue15_harder_tuning_set.diff)
    PYTHONPATH=/tmp/harder .venv/bin/python bench/harder_set_trace.py chain FIELD   # or: box FIELD; FIELD none: none

``chain``: forward 40 cm learned in simulation, moved to the ``paper`` surrogate (MoCap files, seed 0), then
forward 50 cm from the surrogate-learned jump (Table II's [Exp] chain). ``box``: the forward 60 cm jump learned in
simulation, then box (50, 40) cm from it. The value is set back by replacing the dataclass's ``__init__`` defaults,
a device of this script only: the runs read the code's defaults, as the tables' do.

What it showed (2026-12-21, about 1 min a run):

* ``chain``, forward 50 cm from the surrogate-learned jump (sim fwd40 reached at 3 throughout):

  | set back | surrogate fwd40 reached at | forward 50 cm reached at |
  |---|---|---|
  | none (the patch's values) | 12 | 11 (9-11 over MoCap seeds 0-5; stop 33's values: 2 at every one) |
  | skill_qu 1e-8 -> 1e-7 | 6 | 1 |
  | swing_lead 0.04 -> 0.02 | 8 | 7 |
  | history_trials 5 -> 3 | 7 | 11 |
  | Q^u 3e-7 -> 1e-6 | 12 | 19 |
  | kd_land, stage2_trials, reach_margin, knee_margin, history_ridge | 12 | 11-12 |

* ``box``, box (50, 40) cm from the 60 cm jump: 18 at the patch's values (9 at stop 33's, both as in the tables);
  swing_lead set back: 3; history_trials: 12; history_ridge: 17; every other value: 18.

So the losses come from two values the study chose by small margins on its seventeen tasks: the swing lead of 40 ms
(cost 102 against 103 at 20 ms) and the paper's transfer's Q^u of 1e-8 (76 against 81 at 1e-7). These are table
tasks, so this measurement chose nothing.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from jumpilc_core import control, experiments, ilc
from jumpilc_core.experiments import results
from jumpilc_core.sim import surrogate

STOP33 = {"swing_lead": 0.02, "kd_land": 5.0, "stage2_trials": 2, "qu": 1e-6, "reach_margin": 0.001,
          "knee_margin": 0.01, "history_trials": 3, "history_ridge": 20.0, "skill_qu": 1e-7}
"""Stop 33's value of each field the patch moves (the code's defaults at this script's commit)."""
OUT = Path("build/bench/harder_set_trace")


def set_default(cls, name: str, value) -> None:
    """``cls()``'s ``name`` becomes ``value`` (its ``__init__`` defaults replaced; every field has a default)."""
    fields = [f for f in dataclasses.fields(cls) if f.init]
    defaults = list(cls.__init__.__defaults__)
    defaults[[f.name for f in fields].index(name) - (len(fields) - len(defaults))] = value
    cls.__init__.__defaults__ = tuple(defaults)
    assert getattr(cls(), name) == value


def chain(out: Path) -> str:
    """Forward 40 cm in simulation, on the paper surrogate, then forward 50 cm from that jump."""
    r = experiments.sim_to_surrogate(out, surrogate=surrogate.level("paper"))
    s = experiments.surrogate_run(out / "fwd50", ilc.Start.from_skill(out / "skill_surrogate_fwd40.npz"),
                                  ilc.Target(0.5), 20, surrogate.level("paper"))
    return (f"sim fwd40 {r['simulation']['reached_at']}, surrogate fwd40 {r['surrogate']['reached_at']}, "
            f"forward 50 cm from it {results._row_of(s)['reached_at']}")


def box(out: Path) -> str:
    """The forward 60 cm jump in simulation, then box (50, 40) cm from it."""
    experiments.simple_skill(out, "fwd60")
    task = next(t for t in experiments.TABLE2_TASKS if (t.x, t.z) == (0.5, 0.4))
    return f"box (50, 40) cm from the 60 cm jump {experiments.task_run(out, task, 'skill')['reached_at']}"


def main() -> None:
    what, field = sys.argv[1], sys.argv[2]
    if field != "none":
        cls = control.ControllerConfig if field in ("swing_lead", "kd_land") else ilc.ILCConfig
        set_default(cls, field, STOP33[field])
    print(f"{field} set back: {({'chain': chain, 'box': box}[what])(OUT / what / field)}", flush=True)


if __name__ == "__main__":
    main()
