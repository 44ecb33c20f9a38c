"""Beyond the paper: where does learning from one simple jump reach the target? A trials-to-target map.

Design:

* A :class:`Grid` (from YAML or a dict) spans targets and conditions: forward distance ``x_cm``,
  box height ``z_cm`` (0 = flat ground), ``ground`` (hard, soft or [K, D] in N/m and N*s/m, unknown
  to the learner) and ``payload_kg`` (unknown); every combination is a :class:`Cell`.
* Each cell is one learning run from the same skill (Stage III only; what the skill transfers is
  ``ILCConfig.transfer``'s, :mod:`jumpilc_core.ilc.transfer`), capped at ``max_trials``, in its own run folder
  ``<out>/cells/<cell id>``. :func:`run_cell` is a pure function of its arguments: it resumes a
  folder (a finished cell is read back, not rerun), so a rerun of the sweep skips what is done.
* :func:`sweep` maps the cells over :func:`jumpilc_core.experiments.run_tasks` (Dask: a local
  cluster by default, an existing cluster given its scheduler address). A worker that dies loses
  only its cell's current trial, which Dask retries; a cell whose QP fails is a row with an
  ``error``, not a failed sweep.
* Outputs: ``sweep.json`` / ``generalisation_map.csv`` (one row per cell) and
  :func:`envelope`, the largest distance and box height reached within a trial budget.

The learner sees trial logs only (as everywhere); all results are simulation (MuJoCo A1).
"""

from __future__ import annotations

import csv
import io
import itertools
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import results, runner
from .. import ilc, sim
from ..ilc import transfer
from ..io import files
from ..model import world


def _axis(spec, name: str) -> tuple[float, ...]:
    """A grid axis: a number, a list, or {start, stop, step} (stop included)."""
    if isinstance(spec, (int, float)):
        return (float(spec),)
    if isinstance(spec, dict):
        try:
            a, b, s = float(spec["start"]), float(spec["stop"]), float(spec["step"])
        except KeyError as e:
            raise ValueError(f"grid axis {name}: a range needs start, stop and step ({e} missing)") from None
        if s <= 0 or b < a:
            raise ValueError(f"grid axis {name}: need step > 0 and stop >= start")
        return tuple(float(v) for v in np.round(np.arange(a, b + s / 2, s), 6))
    if isinstance(spec, (list, tuple)) and spec:
        return tuple(float(v) for v in spec)
    raise ValueError(f"grid axis {name}: expected a number, a non-empty list or {{start, stop, step}}, got {spec!r}")


def _ground(spec) -> tuple[str, world.Ground]:
    if spec in ("hard", "soft"):
        return spec, world.Ground.named(spec)
    if isinstance(spec, (list, tuple)) and len(spec) == 2:
        k, d = float(spec[0]), float(spec[1])
        if k <= 0 or d < 0:
            raise ValueError(f"ground {spec!r}: stiffness must be > 0 and damping >= 0")
        return f"K{k:g}_D{d:g}", world.Ground(k, d)
    raise ValueError(f"ground must be 'hard', 'soft' or [K, D] (N/m, N*s/m), got {spec!r}")


@dataclass(frozen=True)
class Cell:
    """One target and condition: x (m forward), z (m, landing surface height), ground, payload (kg)."""

    x: float
    z: float
    ground_name: str
    ground: world.Ground = field(compare=False)
    payload_kg: float = 0.0

    @property
    def id(self) -> str:
        """Folder name, e.g. ``x060_z020_hard_p0.0``."""
        return f"x{round(100 * self.x):03d}_z{round(100 * self.z):03d}_{self.ground_name}_p{self.payload_kg:g}"


@dataclass(frozen=True)
class Grid:
    """Axes of a sweep (cm, kg as in the YAML) and the trial cap of each cell."""

    x_cm: tuple[float, ...]
    z_cm: tuple[float, ...] = (0.0,)
    ground: tuple = ("hard",)
    payload_kg: tuple[float, ...] = (0.0,)
    max_trials: int = 15

    @classmethod
    def from_dict(cls, d: dict) -> "Grid":
        """From ``{x_cm, z_cm, ground, payload_kg, max_trials}``; axes as numbers, lists or {start, stop, step}."""
        unknown = set(d) - {"x_cm", "z_cm", "ground", "payload_kg", "max_trials"}
        if unknown:
            raise ValueError(f"grid: unknown keys {sorted(unknown)} (known: x_cm, z_cm, ground, payload_kg, max_trials)")
        if "x_cm" not in d:
            raise ValueError("grid: x_cm is required")
        ground = d.get("ground", ["hard"])
        ground = [ground] if isinstance(ground, str) else list(ground)
        for g in ground:
            _ground(g)  # validate
        g = cls(_axis(d["x_cm"], "x_cm"), _axis(d.get("z_cm", 0.0), "z_cm"), tuple(
            tuple(v) if isinstance(v, list) else v for v in ground), _axis(d.get("payload_kg", 0.0), "payload_kg"),
            int(d.get("max_trials", 15)))
        if min(g.x_cm) <= 0 or min(g.z_cm) < 0 or min(g.payload_kg) < 0 or g.max_trials < 1:
            raise ValueError("grid: need x_cm > 0, z_cm >= 0, payload_kg >= 0 and max_trials >= 1")
        return g


    def cells(self) -> list[Cell]:
        """Every combination, payload and ground outermost, then z, then x."""
        return [Cell(x / 100, z / 100, *_ground(g), p) for p, g, z, x in
                itertools.product(self.payload_kg, self.ground, self.z_cm, self.x_cm)]

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"x_cm": list(self.x_cm), "z_cm": list(self.z_cm), "ground": [list(g) if isinstance(g, tuple) else g
                                                                               for g in self.ground],
                "payload_kg": list(self.payload_kg), "max_trials": self.max_trials}


def load_grids(spec: str | Path | dict) -> list[Grid]:
    """Grids from a YAML file (or its dict): one grid mapping, or ``{grids: [...]}`` (their union of cells).

    Top-level ``max_trials`` applies to every grid that does not set its own. Errors name the file.
    """
    import yaml

    where = "grid"
    try:
        if isinstance(spec, dict):
            d = spec
        else:
            where = str(spec)
            d = yaml.safe_load(Path(spec).read_text())
        if not isinstance(d, dict):
            raise ValueError("expected a mapping (x_cm, z_cm, ground, payload_kg, max_trials) or grids: [...]")
        if "grids" in d:
            extra = set(d) - {"grids", "max_trials"}
            if extra:
                raise ValueError(f"unknown keys {sorted(extra)} beside grids")
            return [Grid.from_dict({"max_trials": d.get("max_trials", 15), **g}) for g in d["grids"]]
        return [Grid.from_dict(d)]
    except (ValueError, TypeError, yaml.YAMLError) as e:
        raise ValueError(f"{where}: {e}") from None


def cells_of(grids: list[Grid]) -> list[tuple[Cell, int]]:
    """Every grid's cells with their trial caps, each cell once (the first grid naming it sets its cap)."""
    seen, out = set(), []
    for g in grids:
        for c in g.cells():
            if c.id not in seen:
                seen.add(c.id)
                out.append((c, g.max_trials))
    return out


def run_cell(args: tuple) -> dict:
    """One cell's learning run (created, resumed, or read back when finished): its result row."""
    out, skill, cell, max_trials, formulation = args
    runner._job_logging()
    folder = Path(out) / "cells" / cell.id
    row = {"cell": cell.id, "x_cm": round(100 * cell.x, 3), "z_cm": round(100 * cell.z, 3), "ground": cell.ground_name,
           "payload_kg": cell.payload_kg, "max_trials": max_trials, "folder": str(folder)}
    target = ilc.Target(cell.x, cell.z)
    summary_path = folder / "summary.json"
    if summary_path.exists():  # finished earlier: reached, or ran to the cap
        s = files.read_json(summary_path)
        if s["reached_at_trial"] is not None or len(s["trials"]) >= max_trials:
            return {**row, **_result(s)}
    try:
        start = ilc.Start.from_skill(skill)
        plant = sim.plant_for(target, ground=cell.ground, payload_kg=cell.payload_kg, params=start.robot_params)
        s = sim.learn(start, target, folder, plant, cfg=ilc.ILCConfig(stages="goal", formulation=formulation),
                      max_trials=max_trials, on_trial=runner._trial_line(cell.id))
    except (ilc.ILCError, ValueError, RuntimeError) as exc:  # reported in the map; the folder keeps its trials
        return {**row, "reached_at": None, "trials": None, "bad_landings": None, "bad_landing_angles": None,
                "error": str(exc)}
    return {**row, **_result(s)}


def cell_reference(args: tuple) -> dict:
    """One target's TO reference solved (or reused) into the committed cache (:func:`solve_references`)."""
    skill, x, z, root = args
    runner._job_logging()
    start = ilc.Start.from_skill(skill)
    cfg = transfer.planned_with(transfer.skill_reference(start))
    t0 = time.perf_counter()
    try:
        path = transfer.cache_reference(ilc.Target(x, z), start.robot_params, cfg, Path(root))
    except RuntimeError as exc:
        return {"x_cm": round(100 * x, 3), "z_cm": round(100 * z, 3), "file": None, "error": str(exc),
                "seconds": round(time.perf_counter() - t0, 1)}
    return {"x_cm": round(100 * x, 3), "z_cm": round(100 * z, 3), "file": str(path), "error": None,
            "seconds": round(time.perf_counter() - t0, 1)}


def solve_references(skill: str | Path, grids, root: str | Path = transfer.CACHE, workers: int = 2,
                     scheduler: str | None = None, on_done=None) -> list[dict]:
    """Every target reference the cells of ``grids`` need when learning from ``skill``, solved into ``root`` (the
    committed cache, :data:`jumpilc_core.ilc.transfer.CACHE`; ``make map-references``): each target once, a failed
    solve recorded there too. Targets ``data/references`` already holds are skipped. Returns one row per target."""
    grids = [grids] if isinstance(grids, Grid) else (load_grids(grids) if isinstance(grids, (str, Path, dict))
                                                     else list(grids))
    targets = sorted({(c.x, c.z) for c, _ in cells_of(grids)})
    jobs = [(Path(skill), x, z, Path(root)) for x, z in targets]
    return runner.run_tasks(cell_reference, jobs, workers, scheduler, on_done=on_done)


def _result(s: dict) -> dict:
    r = results._row_of(s)
    last = r["last"]
    return {"reached_at": r["reached_at"], "trials": r["trials"], "bad_landings": r["bad_landings"],
            "bad_landing_angles": len(r["bad_landing_angle_trials"]),
            "crash_trials": int(sum(t["crashed"] for t in s["trials"])),
            "final_e_x_cm": last.get("e_x_cm"), "final_e_z_cm": last.get("e_z_cm"),
            "final_e_theta_deg": last.get("e_theta_deg"), "error": None}


CSV_FIELDS = ("cell", "x_cm", "z_cm", "ground", "payload_kg", "max_trials", "reached_at", "trials", "bad_landings",
              "bad_landing_angles", "crash_trials", "final_e_x_cm", "final_e_z_cm", "final_e_theta_deg", "error")


def to_csv(rows: list[dict]) -> str:
    """The map as CSV text, one row per cell (SI would be m; the map is in cm as in the paper's tasks)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, CSV_FIELDS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else (round(r[k], 3) if isinstance(r.get(k), float) else r[k]))
                    for k in CSV_FIELDS})
    return buf.getvalue()


def sweep(skill: str | Path, grids, out: str | Path, workers: int = 2, scheduler: str | None = None,
          on_done=None, formulation: str | None = None) -> list[dict]:
    """Run every cell of ``grids`` (a Grid, a list, a YAML path or dict) from ``skill`` into ``out``.

    Resumable: finished cells are read back, unfinished ones continue. Writes ``sweep.json`` and
    ``generalisation_map.csv`` into ``out`` and returns the rows (one per cell). ``on_done(done,
    total, row)`` is called after each finished cell (:func:`jumpilc_core.experiments.run_tasks`). ``formulation``:
    the update's QP (default ``ILCConfig.formulation``'s); a folder holds one.
    """
    formulation = formulation or ilc.ILCConfig().formulation
    out = Path(out)
    grids = [grids] if isinstance(grids, Grid) else (load_grids(grids) if isinstance(grids, (str, Path, dict))
                                                     else list(grids))
    out.mkdir(parents=True, exist_ok=True)
    cfg = {"skill": str(skill), "skill_digest": ilc.Start.from_skill(skill).digest, "grids": [g.to_dict() for g in grids]}
    if formulation != "1ms":  # (the configs of sweeps made before the knot QP have no such field)
        cfg["formulation"] = formulation
    cfg_path = out / "sweep_config.json"
    if cfg_path.exists():
        old = files.read_json(cfg_path)
        if old.get("skill_digest") != cfg["skill_digest"]:
            raise ValueError(f"{out} holds a sweep from another skill; use another --out")
        if old.get("formulation", "1ms") != formulation:
            raise ValueError(f"{out} holds a sweep made with the {old.get('formulation', '1ms')!r} QP, not "
                             f"{formulation!r}; use another --out")
    files.atomic_write_json(cfg_path, cfg, overwrite=True)  # the grid may grow; cells keep their folders
    jobs = [(out, Path(skill), c, cap, formulation) for c, cap in cells_of(grids)]
    rows = runner.run_tasks(run_cell, jobs, workers, scheduler, on_done=on_done)
    files.atomic_write_json(out / "sweep.json", {"config": cfg, "cells": rows}, overwrite=True)
    files.atomic_write_bytes(out / "generalisation_map.csv", to_csv(rows).encode(), overwrite=True)
    return rows


def envelope(rows: list[dict], within: int = 10) -> dict:
    """The reachable envelope per condition: largest x and largest z (cm) reached within ``within`` trials."""
    out = {}
    for key in sorted({(r["ground"], r["payload_kg"]) for r in rows}, key=str):
        sel = [r for r in rows if (r["ground"], r["payload_kg"]) == key]
        ok = [r for r in sel if r.get("reached_at") and r["reached_at"] <= within]
        flat = [r for r in ok if r["z_cm"] == 0]
        out[f"{key[0]}, payload {key[1]:g} kg"] = {
            "cells": len(sel), "reached_within": len(ok), "within_trials": within,
            "largest_x_cm_flat": max((r["x_cm"] for r in flat), default=None),
            "largest_x_cm_any_height": max((r["x_cm"] for r in ok), default=None),
            "largest_z_cm": max((r["z_cm"] for r in ok), default=None),
            "bad_landing_cells": sum(1 for r in sel if r.get("bad_landings")),
            "bad_landing_angle_cells": sum(1 for r in sel if r.get("bad_landing_angles"))}
    return out


def write_csv(rows: list[dict], path: str | Path) -> Path:
    """Write :func:`to_csv` of ``rows`` to ``path`` atomically."""
    return files.atomic_write_bytes(path, to_csv(rows).encode(), overwrite=True)
