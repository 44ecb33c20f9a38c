"""The hardware regime, calibrated on the paper's own observations of a first hardware trial (issue 41, item 1).

Simulation, all of it: the "hardware" here is the surrogate (:mod:`jumpilc_core.sim.surrogate`).

Observations (calibration data, declared): the paper's Results, Task I (``data/paper/paper.json``, ``sim_to_hardware``):
the forward 40 cm jump learned in simulation, played once on the robot, lands at 19 cm (accepted:
:data:`FIRST_JUMP_BAND_M` either side, 15-23 cm) with a landing angle (pitch at touch-down) under 10 deg. Nothing
else: the "9 more trials", "under 10 deg for all jumps", "15 trials from scratch on hardware" and every [Exp] row of
Table II are held out and judged (notebook 06, ``figures/claims.md``).

The skill (:func:`skill`): the lab's forward 40 cm reference (``data/references/lab_fwd40.npz``) learned with the
code's learner and controller on the centre plant of the simulation regime (copy 0 of :mod:`.regimes` ``sim``: the
URDF's A1, hard ground), the paper's "learned in simulation" in the paper's simulation regime.

Sources (:data:`CANDIDATES`): the surrogate's plant fields, each a grid over a declared range with the reason it is
plausible for an A1; every other field stays at the model's
value (the ``ideal`` level's plant; the MoCap is the ``mild`` level's).

Procedure (:func:`calibrate`), fewest sources first:

1. each source alone over its grid: the skill's first trial (simulation state);
2. a grid point *fits* when both observations hold; if a single source fits, the calibration is one source, else
   pairs of the sources that shortened the jump alone by at least :data:`SCREEN_M` are gridded together;
3. the chosen fit is the one nearest 19 cm (ties: the earlier candidate); its source is refined on a grid
   :data:`REFINE` times finer between the fitting neighbours, and the interval of refined values that still fit
   (contiguous with the chosen one) is the regime's range: copies of the hardware regime draw the source within it.

:func:`write_spec` writes the result to ``data/surrogate/hardware.json`` (``make calibrate``); the ``paper`` surrogate
level is read from that file; the report writes ``figures/calibration.md`` from it.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np

from .. import ilc, sim
from ..io import files
from ..sim import surrogate as surrogates
from . import paper, surrogate_runs
from .cache import REFERENCES, ROOT, code_key, run_root

SPEC = surrogates.HARDWARE_SPEC
"""The calibrated hardware regime (written by :func:`write_spec`, read by :mod:`jumpilc_core.sim.surrogate`)."""
FIRST_JUMP_BAND_M = 0.04
"""Accepted distance either side of the paper's first hardware jump (19 cm): 15-23 cm (issue 41)."""
SCREEN_M = 0.02
"""A source enters the pairs (step 2) if alone it shortens the first jump by at least this, m."""
REFINE = 5
"""Refinement of the chosen source's grid (step 3)."""
CANDIDATES: dict[str, tuple[tuple[float, ...], str]] = {
    "gear_efficiency": ((0.95, 0.9, 0.85, 0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5),
                        "joint torque out / commanded while driving: planetary stage, bearings, the calf's linkage "
                        "rod, and the drivers' torque constant falling at high current; 0.5-0.95"),
    "joint_friction_nm": ((0.25, 0.5, 1.0, 1.5, 2.0), "dry gearbox friction at the joint, N*m: 0.25-2"),
    "joint_damping_nms": ((0.1, 0.3, 0.6), "viscous gearbox and bearing loss, N*m*s/rad: 0.1-0.6"),
    "latency_s": ((0.002, 0.004, 0.006), "the SDK's UDP round trip and the drivers' bus, s: 2-6 ms"),
    "motor_torque_scale": ((0.9, 0.8, 0.7, 0.6), "the drivers' current limit and a warm motor: 60-90 % of the peak"),
    "battery_voltage_v": ((20.5, 19.5, 18.5, 17.5), "the pack sagging under the take-off current, V: 17.5-20.5"),
    "trunk_mass_scale": ((1.05, 1.1, 1.2), "MoCap markers, plate and cables on the trunk: +5 to +20 %"),
    "calf_length_delta_m": ((-0.003, -0.006, -0.01), "the rubber foot compressing under load, m: 3-10 mm"),
    "ground_k_npm": ((12000.0, 8000.0), "a lab floor softer than the model's hard ground, N/m"),
}
"""Source -> (grid, reason): the calibration's candidates (fields of :class:`jumpilc_core.sim.surrogate.Surrogate`)."""


def observations() -> dict:
    """The calibration's observations from the paper's numbers file (SI units)."""
    s = paper.numbers()["sim_to_hardware"]
    return {"first_jump_m": s["first_jump_cm"] / 100.0, "band_m": FIRST_JUMP_BAND_M,
            "landing_angle_below_rad": float(np.deg2rad(s["landing_angle_below_deg"]))}


def base_spec() -> surrogates.Surrogate:
    """The regime before any source: the model's plant (``ideal``) observed by the ``mild`` level's MoCap."""
    ideal, mild = surrogates.level("ideal"), surrogates.level("mild")
    mocap = {f.name: getattr(mild, f.name) for f in dataclasses.fields(mild) if f.name not in surrogates.PLANT_SOURCES}
    return dataclasses.replace(ideal, **mocap)


def skill(out: str | Path, max_trials: int = 20) -> Path:
    """The forward 40 cm jump learned in simulation from the lab's reference (module docstring): its skill file."""
    out = Path(out)
    run, path = out / "sim_lab_fwd40", out / "skill_sim_lab_fwd40.npz"
    if path.exists():  # learned before by this code (``out`` is a code-keyed folder)
        return path
    target = ilc.Target(0.4)
    sim.learn(ilc.Start.from_reference(REFERENCES / "lab_fwd40.npz"), target, run, max_trials=max_trials)
    return ilc.export_skill(run, path)


def first_trial(start: ilc.Start, spec: surrogates.Surrogate) -> dict:
    """The skill's first trial on ``spec``'s plant (:func:`.surrogate_runs.first_trial`: simulation state, the code's
    controller), in SI units: landing x, landing angle, e_z, bad landing, crash."""
    target = ilc.Target(0.4)
    r = surrogate_runs.first_trial(start, target, spec.plant_config(target))
    pitch = r["landing_pitch_deg"]
    return {"landing_x_m": target.x + r["e_x_cm"] / 100.0,
            "landing_pitch_rad": None if pitch is None else float(np.deg2rad(pitch)),
            "e_z_m": r["e_z_cm"] / 100.0, "bad_landing": bool(r["bad_landing"]), "crashed": bool(r["crashed"])}


def fits(row: dict, obs: dict) -> bool:
    """Both observations hold for a first trial."""
    return (abs(row["landing_x_m"] - obs["first_jump_m"]) <= obs["band_m"] + 1e-12 and row["landing_pitch_rad"] is not None
            and abs(row["landing_pitch_rad"]) < obs["landing_angle_below_rad"] and not row["crashed"])


def _residual(row: dict, obs: dict) -> float:
    return abs(row["landing_x_m"] - obs["first_jump_m"])


def calibrate(out: str | Path, candidates: dict = CANDIDATES, on_row=None) -> dict:
    """The calibration (module docstring): every evaluated point, the chosen sources and values, the range, residuals."""
    out = Path(out)
    obs, base = observations(), base_spec()
    sk = skill(out)
    start = ilc.Start.from_skill(sk)
    say = on_row or (lambda r: None)
    model = {**first_trial(start, base), "sources": {}}
    say(model)
    singles = []
    for name, (grid, _) in candidates.items():
        for v in grid:
            r = {**first_trial(start, dataclasses.replace(base, **{name: v})), "sources": {name: v}}
            r["fits"] = fits(r, obs)
            singles.append(r)
            say(r)
    pairs = []
    if not any(r["fits"] for r in singles):
        shorten = [n for n in candidates
                   if min(r["landing_x_m"] for r in singles if n in r["sources"]) <= model["landing_x_m"] - SCREEN_M]
        for a, b in itertools.combinations(shorten, 2):
            for va, vb in itertools.product(candidates[a][0], candidates[b][0]):
                r = {**first_trial(start, dataclasses.replace(base, **{a: va, b: vb})), "sources": {a: va, b: vb}}
                r["fits"] = fits(r, obs)
                pairs.append(r)
                say(r)
    fitting = [r for r in singles + pairs if r["fits"]]
    result = {"observations": obs, "skill": files.read_json(Path(sk).with_suffix(".json")), "model": model,
              "singles": singles, "pairs": pairs, "candidates": {k: list(g) for k, (g, _) in candidates.items()},
              "reasons": {k: why for k, (_, why) in candidates.items()}, "code_key": code_key()}
    if not fitting:
        return {**result, "chosen": None}
    best = min(fitting, key=lambda r: _residual(r, obs))
    chosen = dict(best["sources"])
    # refine the source that fits alone (or the pair's first source, the second held), and find its fitting interval
    name = next(iter(chosen))
    grid = list(candidates[name][0])
    i = grid.index(chosen[name])
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    fine = np.round(np.linspace(min(lo, hi), max(lo, hi), 2 * REFINE + 1), 9)
    refined = []
    for v in fine:
        r = {**first_trial(start, dataclasses.replace(base, **{**chosen, name: float(v)})),
             "sources": {**chosen, name: float(v)}}
        r["fits"] = fits(r, obs)
        refined.append(r)
        say(r)
    ok = [r for r in refined if r["fits"]]
    centre = min(ok, key=lambda r: _residual(r, obs)) if ok else best
    j = refined.index(centre) if ok else None
    interval = [centre["sources"][name]] * 2
    if j is not None:
        a = j
        while a - 1 >= 0 and refined[a - 1]["fits"]:
            a -= 1
        b = j
        while b + 1 < len(refined) and refined[b + 1]["fits"]:
            b += 1
        interval = sorted([refined[a]["sources"][name], refined[b]["sources"][name]])
    return {**result, "refined": refined, "chosen": centre["sources"], "centre": centre,
            "range": {name: interval}, "residual": {"landing_x_m": centre["landing_x_m"] - obs["first_jump_m"],
                                                     "landing_pitch_rad": centre["landing_pitch_rad"]}}


def write_spec(result: dict, path: str | Path = SPEC) -> Path:
    """The calibrated spec file (``make calibrate``): the chosen sources on :func:`base_spec`, their ranges, reasons."""
    if not result.get("chosen"):
        raise ValueError("the calibration found no fit: no spec written (see its singles and pairs)")
    spec = dataclasses.replace(base_spec(), **result["chosen"])
    doc = {"spec": spec.to_dict(), "sources": result["chosen"], "ranges": result["range"],
           "reasons": {k: result["reasons"][k] for k in result["chosen"]}, "calibration": result}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return files.atomic_write_json(path, doc, overwrite=True)


def main(argv=None) -> int:
    """``python -m jumpilc_core.experiments.calibration [--out DIR]``: calibrate and write :data:`SPEC`."""
    import argparse

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(ROOT / "build" / "calibration"), help="run folders (resumed)")
    a = p.parse_args(argv)

    def line(r):
        pitch = r["landing_pitch_rad"]
        print(f"{r['sources'] or 'the model'}: lands at {100 * r['landing_x_m']:.1f} cm, landing angle "
              f"{'-' if pitch is None else f'{np.rad2deg(pitch):+.1f} deg'}{'  fits' if r.get('fits') else ''}",
              flush=True)

    result = calibrate(run_root(a.out), on_row=line)
    print(f"wrote {write_spec(result)}: {result['chosen']} (range {result['range']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
