"""The regimes the tables are judged in: where a run starts and the population of plants it runs on (issue 41).

A regime is a distribution, not one plant. Each of its sources (a physical property the learner does not know) has
a declared range and a reason; copy 0 is the centre of every range (the story the figures tell), copy i > 0 draws
every source uniformly within its range, seeded by the regime and i, so a copy is the same plant in every run, on
every machine. A table row is reported over its copies (:func:`population`): how many reached the target, the
median and interquartile range of the trials to it, the share of trials that landed badly.

Regimes here
------------
* ``sim``, the paper's simulation regime (Table I; issue 41, item 2): the paper's references on a plant they were
  not planned on. The run starts from the paper's lab's own reference where the lab's files have the task (forward
  40 and 60 cm, box (60, 20) cm: ``data/references/lab_*.npz``, ``make lab-references``), planned by the lab on the
  lab's model; the plant is the URDF's A1 in MuJoCo with the case's ground and payload. No robot-side gap is added:
  the lab's model and ours already differ (``jumpilc reference import`` reports the lab's forward 40 cm file's
  largest velocity error per step under our model, ``checks.dynamics``, as 0.22). :data:`SIM_SOURCES`.
* ``hardware``, the paper's hardware regime (issue 41, item 1): the ``paper`` surrogate level, calibrated on the
  paper's first hardware trial (:mod:`.calibration`, ``data/surrogate/hardware.json``). Its sources are the
  calibrated ones, each drawn within the range of values that still meet the calibration's observations (the file's
  ``ranges``); copy 0 is the calibrated value itself (the fit nearest 19 cm), not the range's centre.
  :func:`hardware_copy`.
* The nominal plant from our own TO (``to``; the regime the tables ran in until issue 41) and the old robot-side gap
  stay as single plants beside them (:mod:`.table1`).

The tuning set never runs in a table's regime: its tasks and plants are declared apart (:mod:`.tuning_set`), and its
perturbed copies (:func:`.tuning_set.perturbed`) are drawn from another generator.
"""

from __future__ import annotations

import dataclasses

import numpy as np

SIM_SOURCES: dict[str, tuple[float, float, str]] = {
    "trunk_mass_scale": (0.97, 1.03, "the URDF's trunk mass against an A1 as built: battery, covers, cables and "
                                     "screws differ by a few per cent"),
    "ground_stiffness_scale": (0.8, 1.2, "the paper gives one (Kp^G, Kd^G) per ground; a floor or a mat is known "
                                          "to about 20 % (its contact model is itself a fit)"),
    "ground_damping_scale": (0.8, 1.2, "as the stiffness, drawn on its own"),
    "payload_offset_x_m": (-0.03, 0.03, "where on the trunk the unknown payload sits: the paper does not say "
                                        "(only a plant with a payload)"),
}
"""The ``sim`` regime's sources: (low, high, why); the centre of each range is the plant the tables ran before."""

TABLE_LAB_REFERENCES = ("lab_fwd40", "lab_fwd60", "lab_box60x20")
"""The lab's files that are table inputs (issue 41): Table I's start (forward 60 cm), the simulation skill of the
sim-to-hardware runs and of the hardware regime's calibration (forward 40 cm), and the lab's box. The tuning set uses
the lab's other files (:data:`.tuning_set.LAB_TUNING_REFERENCES`)."""
TABLE_SURROGATE_LEVELS = ("mild", "paper")
"""The surrogate levels the tables run on (``paper``: the hardware regime)."""

REGIMES = {"sim": SIM_SOURCES}
"""Regime name -> its sources."""
SEEDS = {"sim": 41, "hardware": 4101}
"""Regime name -> the first entropy word of its copies' generator (the copy number is the second)."""
DEFAULT_COPIES = 10
"""Copies per row unless the caller says (``make figures POP=2`` for a quick look)."""


def draw(regime: str, copy: int) -> dict[str, float]:
    """The sources' values of ``copy`` of ``regime``: the ranges' centres for copy 0, else uniform draws."""
    if regime not in (*REGIMES, "hardware"):
        raise ValueError(f"unknown regime {regime!r}: one of {', '.join(REGIMES)}, hardware")
    if copy < 0:
        raise ValueError(f"a copy number is >= 0, got {copy}")
    if regime == "hardware":
        return _hardware_draw(copy)
    sources = REGIMES[regime]
    if copy == 0:
        return {k: 0.5 * (lo + hi) for k, (lo, hi, _) in sources.items()}
    u = np.random.default_rng([SEEDS[regime], copy]).uniform(0.0, 1.0, len(sources))
    return {k: lo + float(x) * (hi - lo) for (k, (lo, hi, _)), x in zip(sources.items(), u)}


def sim_copy(plant, copy: int):
    """Copy ``copy`` of a ``sim``-regime plant config (:data:`SIM_SOURCES` applied to the case's plant); copy 0, the
    ranges' centres (scales 1, offset 0), is the plant itself."""
    if copy == 0:
        return plant
    v = draw("sim", copy)
    scale = dict(plant.robot.mass_scale)
    scale["trunk"] = scale.get("trunk", 1.0) * v["trunk_mass_scale"]
    g = plant.ground
    ground = dataclasses.replace(g, stiffness=g.stiffness * v["ground_stiffness_scale"],
                                 damping=g.damping * v["ground_damping_scale"])
    payload = plant.payload
    if payload is not None:
        off = payload.offset
        payload = dataclasses.replace(payload, offset=(off[0] + v["payload_offset_x_m"], off[1], off[2]))
    return dataclasses.replace(plant, robot=plant.robot.replace(mass_scale=tuple(scale.items())), ground=ground,
                               payload=payload)


def population(rows: list[dict], max_trials: int, tol: tuple[float, float, float] | None = None) -> dict:
    """A row's population figures from its copies' runs (each with ``reached_at``, ``trials_run``, ``bad_landings``,
    ``all_errors``; a failed run counts as not reached): copies, reached, median and IQR of the trials to target over
    the copies that reached it, how many copies end (their last trial) within the tolerances ``tol`` (cm, cm, deg;
    default the learner's, :class:`jumpilc_core.ilc.ILCConfig`), the share of all trials run that landed badly, and
    the copies' numbers."""
    if tol is None:
        from ..ilc import ILCConfig

        c = ILCConfig()
        tol = (100 * c.tol_x, 100 * c.tol_z, float(np.rad2deg(c.tol_pitch)))
    done = [r for r in rows if "error" not in r]
    ends = sum(1 for r in done if r.get("all_errors") and len(r["all_errors"]) == max_trials
               and all(abs(e) <= t for e, t in zip(r["all_errors"][-1], tol)))
    reached = sorted(r["reached_at"] for r in done if r.get("reached_at"))
    trials = sum(r.get("trials_run", 0) for r in done)
    q = np.percentile(reached, [25, 50, 75]).tolist() if reached else [None] * 3
    return {"copies": len(rows), "reached": len(reached), "median": q[1], "iqr": [q[0], q[2]], "ends_within": ends,
            "bad_landing_share": (sum(r.get("bad_landings", 0) for r in done) / trials) if trials else None,
            "failed": len(rows) - len(done), "max_trials": max_trials,
            "reached_at": [r.get("reached_at") for r in rows]}


def _hardware_draw(copy: int) -> dict[str, float]:
    """The ``hardware`` regime's sources for ``copy``: the calibrated values (copy 0), else uniform within the ranges."""
    from ..sim import surrogate

    cal = surrogate.hardware_calibration()
    if copy == 0:
        return {k: float(v) for k, v in cal["sources"].items()}
    ranges = cal["ranges"]
    u = np.random.default_rng([SEEDS["hardware"], copy]).uniform(0.0, 1.0, len(ranges))
    return {k: float(lo + x * (hi - lo)) for (k, (lo, hi)), x in zip(sorted(ranges.items()), u)}


def hardware_copy(copy: int):
    """Copy ``copy`` of the ``hardware`` regime: the ``paper`` surrogate level with :func:`draw`'s values."""
    from ..sim import surrogate

    return dataclasses.replace(surrogate.level("paper"), **draw("hardware", copy))
