"""``figures/reproduce.md``: the README's "Reproduce a claim" table, claim -> command -> output -> minutes.

Each row is one claim of the paper (in the paper's order; two of ours at the end), the make command that reruns the
notebooks it rests on, the files it writes and how long those notebooks took in the last ``make figures``: the
minutes are read from ``figures/timings.md`` (:func:`jumpilc_core.report.progress.last_durations`), never typed.
A notebook the last run did not time (the tuning study, outside ``make figures``) says so.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .progress import last_durations


@dataclass(frozen=True)
class Claim:
    """One row: the paper's claim (its figure or table), the notebooks it rests on, what they write."""

    claim: str
    notebooks: tuple[str, ...]
    outputs: tuple[str, ...]
    command: str = ""  # default: make the executed notebooks (build/notebooks/NN.ipynb)


CLAIMS = (
    Claim("TO references within the A1's torque, speed and voltage limits (Sec. III-B); ours next to the paper's "
          "lab's; Fig. 2 and 3 (the framework diagrams) drawn by code", ("01_references",),
          ("figures/01_reference_*.png", "figures/01_lab_vs_ours.png", "figures/lab_references.md",
           "figures/01_*_diagram.png")),
    Claim("Table I, Fig. 4-6: forward 60 cm on soft and hard ground; only the proposed ILC reaches the target, "
          "PD-type ILC stops short", ("02_ground_uncertainty",), ("figures/table1.md", "figures/02_*.png")),
    Claim("Table I, Fig. 6: the same with an unknown 2 kg payload", ("03_unknown_payload",),
          ("figures/table1.md", "figures/03_*.png")),
    Claim("Fig. 7: SRB-MPC falls short of box (50, 20) cm where the ILC lands on it", ("04_mpc_vs_ilc",),
          ("figures/04_*.png", "figures/videos/04_*.mp4")),
    Claim("Table II [Sim], Fig. 8, 11, 12: from a learned simple jump, fewer trials than from scratch",
          ("05_simple_to_hard",), ("figures/table2.md", "figures/05_*.png")),
    Claim("Table II [Exp], Fig. 1, 9, 10: the same on hardware (here the hardware surrogate, simulation); the "
          "sim-learned 40 cm jump first lands at 19 cm, then 9 more trials", ("06_hardware_logs",),
          ("figures/table2.md", "figures/06_*.png", "figures/videos/06_*.mp4")),
    Claim("Ours: trials to target over a grid of targets, grounds and payloads (beyond the paper)",
          ("07_generalisation_map",), ("figures/generalisation_map.png", "figures/generalisation_map.csv")),
    Claim("Ours: the same learner on the Go1 and Go2 (beyond the paper)", ("08_other_robots",),
          ("figures/08_*.png", "figures/other_robots.md")),
    Claim("Ours: every tuned value, chosen on a tuning set apart from the paper's tasks", ("00_tuning",),
          ("figures/tuning.md", "figures/00_tuning_ilc.png"), "make tuning"),
)
"""The rows of :func:`markdown`, in the paper's order."""

_WHOLE = re.compile(r"\*\*`make figures`, start to this report\*\* \| \*\*([0-9.]+)\*\*")


def _command(c: Claim) -> str:
    return c.command or "make " + " ".join(f"build/notebooks/{n}.ipynb" for n in c.notebooks)


def markdown(timings: str | Path = "figures/timings.md") -> str:
    """The table, minutes from ``timings`` (the last ``make figures``' ``figures/timings.md``)."""
    from .smoke import BUDGET_MIN

    took = last_durations(timings)
    text = Path(timings).read_text() if Path(timings).is_file() else ""
    whole = _WHOLE.search(text)
    L = ["Each claim, the command that reruns the notebooks it rests on (`make` rebuilds what they need first: the "
         "environment, references, learned simple jumps), the files they write and the notebooks' minutes "
         "in the last `make figures` on our 2-core machine (`figures/timings.md`; what `make` builds first is not counted). The tables (`table1.md`, `table2.md`) are "
         "assembled from every notebook's results by `make figures`, which reruns only the notebooks whose inputs "
         "changed. All results are simulation.", "",
         "| claim | command | output | minutes |", "|---|---|---|---|"]
    for c in CLAIMS:
        mins = [took.get(n) for n in c.notebooks]
        m = f"{sum(mins):.1f}" if all(x is not None for x in mins) else "not timed in the last `make figures`"
        outs = ", ".join(f"`{o}`" for o in c.outputs)
        L.append(f"| {c.claim} | `{_command(c)}` | {outs} | {m} |")
    L.append(f"| every table and figure above | `make figures` | `figures/` | {whole[1] if whole else 'not timed'} |")
    L.append(f"| kick the tires: one notebook per experiment in quick mode (2-3 trials a run; not the paper's numbers) "
             f"| `make smoke` | `build/smoke/` (`smoke.md`: its minutes) | budget {BUDGET_MIN:.0f} |")
    return "\n".join(L) + "\n"
