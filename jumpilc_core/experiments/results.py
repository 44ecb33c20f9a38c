"""Result rows of learning runs (trials to target, bad landings, errors per trial), the notebooks' result files,
and helpers that read run folders.
"""

from __future__ import annotations

from pathlib import Path

from .. import ilc
from ..io import files
from .cache import code_key


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_").replace("__", "_")


def _row_of(summary: dict) -> dict:
    """A learning run's result row: trials to target, bad landings, errors per trial, QP times and statuses."""
    rows = summary["trials"]
    last = rows[-1] if rows else {}
    return {"reached_at": summary["reached_at_trial"], "trials": len(rows),
            "bad_landings": int(sum(r["bad_landing"] for r in rows)),
            "bad_landing_trials": [r["k"] for r in rows if r["bad_landing"]],
            "bad_landing_angle_trials": [r["k"] for r in rows if r.get("bad_landing_angle")],
            "crash_trials": [r["k"] for r in rows if r.get("crashed")],
            "end_z_m": [r.get("end_z_m") for r in rows],
            "final_cm_cm_deg": [round(last.get(k, float("nan")), 2) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")],
            "errors": [[r["e_x_cm"], r["e_z_cm"], r["e_theta_deg"]] for r in rows],
            "qp_solve_s": [r.get("qp_solve_s") for r in rows], "qp_status": [r.get("qp_status") for r in rows],
            "qp_status_counts": summary.get("qp_status_counts", {}), "stopped": summary.get("stopped"),
            "last": last}


def jump_limits(log) -> dict:
    """Peaks over the take-off contact phases of a trial log: |tau| (N*m), |V| (V) and |f_t|/f_z per foot."""
    import numpy as np

    from ..io import trial_log

    m = log.t <= (log.takeoff_t or log.t[-1])
    return {"max_abs_torque_nm": float(np.abs(log.tau_applied[m]).max()),
            "max_abs_voltage_v": float(np.abs(log.voltage[m]).max()),
            "max_friction_ratio": trial_log.max_friction_ratio(log.foot_force[m], min_normal=5.0),
            "takeoff_s": None if log.takeoff_t is None else float(log.takeoff_t)}


def trial_logs(folder: str | Path, trials=None) -> dict:
    """A run folder's trial logs, ``{"trial k": TrialLog}`` in trial order (``trials``: which k; default all)."""
    from ..io import trial_log

    paths = sorted((Path(folder) / "trials").glob("trial_*.npz"))
    out = {}
    for p in paths:
        k = int(p.stem.split("_")[1])
        if trials is None or k in trials:
            out[f"trial {k}"] = trial_log.TrialLog.load(p)
    return out


def save_results(results: str | Path, notebook: str, obj: dict) -> Path:
    """Write a notebook's result rows to ``results/<notebook>.json`` (read by :mod:`jumpilc_core.report`)."""
    return files.atomic_write_json(Path(results) / f"{notebook}.json",
                                   {**obj, "notebook": notebook, "code_version": files.code_version(),
                                    "code_key": code_key()}, overwrite=True)


def target_point(folder: str | Path) -> tuple[float, float]:
    """A learning run's trunk CoM target at the evaluation instant: (x from the start, z), m."""
    cfg = files.read_json(Path(folder) / "config.json")
    start = ilc.Start.from_run(folder)
    body = start.target_state(ilc.Target(**cfg["target"]))
    n = ilc.Schedule.of(start.command).n
    return float(body[n, 0]), float(body[n, 1])


def skill_info(path: str | Path) -> dict:
    """A skill's provenance (its ``.json``): source run, trial, ``reached_at`` (None if never reached), target."""
    meta = files.read_json(Path(path).with_suffix(".json"))
    return {**meta, "reached_at": meta["trial"] if meta.get("reached") else None}
