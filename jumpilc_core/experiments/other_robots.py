"""The same learner on the quadrupeds labs own today: Unitree Go1 and Go2 next to the A1 (issue 17; simulation).

Design
------
Each robot is data (:mod:`jumpilc_core.model.robot`: its URDF from ``example-robot-data`` and
``resources/<robot>.json``); nothing below knows a robot's figures. For each robot:

1. :func:`references`: TO references of :data:`TASKS` (forward 40, 50, 60 cm, box (50, 20) cm) within that
   robot's torque, speed and voltage limits, cached in ``data/references/<robot>/`` (the A1's are the
   paper's, ``data/references/``). A target the TO cannot reach says so (IPOPT's status), and
   :func:`binding_limits` says how close each limit is (peak over limit, per joint kind).
2. :func:`learning_runs`: the paper's protocol on the nominal plant (hard ground): forward 40 cm from
   scratch (its TO reference, all three stages, :data:`SCRATCH_CAP` trials), exported as that robot's
   40 cm jump; then forward 50 cm and box (50, 20) cm from it (Stage III only, :data:`SKILL_CAP` trials).
   The learner, its settings and the controller gains are the A1's (nothing was tuned per robot).
3. :func:`table_md`: trials to target per robot and task, bad landings and crash trials, the A1's
   row first (the same protocol run here, not copied from Table II).

Everything here is simulation (MuJoCo plant, the controller on the nominal model).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import results, runner
from .. import ilc, sim, to
from ..ilc import transfer
from ..model import robot


TASKS = (("fwd40", 0.40, 0.0), ("fwd50", 0.50, 0.0), ("fwd60", 0.60, 0.0), ("box50x20", 0.50, 0.20))
"""(reference name, forward distance m, landing-surface height m): the issue's references per robot."""
LEARNED = (("fwd40", "scratch"), ("fwd50", "40 cm jump"), ("box50x20", "40 cm jump"))
"""The learning runs per robot: task and start (its TO reference, or the robot's learned 40 cm jump)."""
LOWER_BOXES = (0.15, 0.10)
"""Box heights (m, at 50 cm) tried from the 40 cm jump, highest first, when box (50, 20) cm is not reached in
:data:`SKILL_CAP`: the issue's "or the highest box the robot can reach, stated"."""
SCRATCH_CAP, SKILL_CAP = 20, 10
"""Trial caps of the issue's goals: from scratch within 20, from the 40 cm jump within 10."""


reference_dir = transfer.reference_dir
"""Where robot ``name``'s references live: the A1's are the paper's (``data/references``), others' in a subfolder."""


def references(name: str, tasks=TASKS, verbose: bool = False) -> dict:
    """Robot ``name``'s TO reference per task (solved, or reused when its inputs are unchanged): task -> Reference."""
    params = robot.RobotParams.load(name)
    folder = reference_dir(name)
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for task, x, z in tasks:
        out[task] = to.reference(x, z, out=folder / f"{task}.npz", params=params, verbose=verbose)
    return out


def binding_limits(ref) -> dict:
    """Peak over limit per motor of a reference, on the robot it records: torque and speed per joint kind
    (thigh, calf; the 2D joints), voltage over the battery's, and the stance forces' |f_x| / (mu f_z) over
    the TO's friction cone (1.0: on the limit; the plant's floor holds more, :class:`jumpilc_core.model.world.Ground`)."""
    p = robot.RobotParams.from_dict(ref.meta["robot"])
    f, mu = np.asarray(ref.f, float), float(ref.meta["config"]["mu"])
    fx, fz = f[:, [0, 2]], f[:, [1, 3]]
    on = fz > 1e-6  # stance samples (the swing leg's force is zero)
    cone = float((np.abs(fx[on]) / (mu * fz[on])).max()) if on.any() else 0.0
    tau, volt = ref.motor_torque_voltage(p)
    tau_lim, speed_lim = p.per_sagittal(p.torque_limit), p.per_sagittal(p.joint_speed_limit)
    t = np.abs(tau).max(axis=0) / tau_lim
    s = np.abs(ref.joint_speeds).max(axis=0) / speed_lim
    return {"torque_thigh": float(t[[0, 2]].max()), "torque_calf": float(t[[1, 3]].max()),
            "speed_thigh": float(s[[0, 2]].max()), "speed_calf": float(s[[1, 3]].max()),
            "voltage": float(np.abs(volt).max() / p.battery_voltage), "friction_cone": cone}


def reference_rows(refs_by_robot: dict) -> list[dict]:
    """One row per robot and reference: IPOPT's status, take-off velocity, and the limit ratios."""
    rows = []
    for name, refs in refs_by_robot.items():
        for task, ref in refs.items():
            n_c = ref.n_dc + ref.n_sc
            rows.append({"robot": name, "task": task, "status": ref.meta.get("status"),
                         "takeoff_vx_mps": float(ref.body[n_c, 3]), "takeoff_vz_mps": float(ref.body[n_c, 4]),
                         **binding_limits(ref)})
    return rows


def _learn(start: ilc.Start, target: ilc.Target, folder: Path, cfg: ilc.ILCConfig, cap: int) -> dict:
    plant = sim.plant_for(target, params=start.robot_params)
    s = sim.learn(start, target, folder, plant, cfg=cfg, max_trials=cap, on_trial=runner._trial_line(folder.name))
    return {**results._row_of(s), "folder": str(folder)}


def learning_runs(out: str | Path, name: str, scratch_cap: int = SCRATCH_CAP, skill_cap: int = SKILL_CAP,
                  learned=LEARNED) -> list[dict]:
    """The issue's learning runs of robot ``name`` into ``out/<robot>/`` (resumed when rerun): result rows."""
    out = Path(out) / name
    references(name, tuple(t for t in TASKS if t[0] == "fwd40"))  # solved or reused
    targets = {task: ilc.Target(x, z) for task, x, z in TASKS}
    rows = []
    scratch = out / "scratch_fwd40"
    start = ilc.Start.from_reference(reference_dir(name) / "fwd40.npz", robot_name=name)
    row = _learn(start, targets["fwd40"], scratch, ilc.ILCConfig(), scratch_cap)
    rows.append({"robot": name, "task": "fwd40", "start": "scratch", "cap": scratch_cap, **row})
    skill = ilc.export_skill(scratch, out / "skill_fwd40.npz")
    start = ilc.Start.from_skill(skill, robot_name=name)
    for task, kind in learned:
        if kind == "scratch":
            continue
        row = _learn(start, targets[task], out / f"skill_{task}", ilc.ILCConfig(stages="goal"), skill_cap)
        rows.append({"robot": name, "task": task, "start": kind, "cap": skill_cap, **row})
        if task == "box50x20" and row["reached_at"] is None:
            rows += _lower_boxes(out, name, start, skill_cap)
    return rows


def _lower_boxes(out: Path, name: str, start: ilc.Start, cap: int) -> list[dict]:
    """Box (50, h) cm from the 40 cm jump for h in :data:`LOWER_BOXES`, until one is reached: result rows."""
    rows = []
    for h in LOWER_BOXES:
        task = f"box50x{round(100 * h)}"
        row = _learn(start, ilc.Target(0.5, h), out / f"skill_{task}", ilc.ILCConfig(stages="goal"), cap)
        rows.append({"robot": name, "task": task, "start": "40 cm jump", "cap": cap, **row})
        if row["reached_at"] is not None:
            break
    return rows


