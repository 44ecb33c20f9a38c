"""The TO references' figures (phases, peaks against the limits) and our references next to the lab's."""

from __future__ import annotations

from pathlib import Path

from .cache import REFERENCES, ROOT


def reference_summary(name: str) -> dict:
    """A TO reference's task, phase durations (s) and peaks: per-motor torque (N*m), voltage (V), |f_x|/f_z."""
    from .. import to

    ref = to.Reference.load(REFERENCES / f"{name}.npz")
    return {"name": name, **_reference_figures(ref), "ipopt_iterations": ref.meta.get("iterations"),
            "solve_s": ref.meta.get("solve_s")}


def _reference_figures(ref) -> dict:
    """Task (cm), phase durations (s), take-off velocity (m/s) and peaks of a reference, under our motor model."""
    import numpy as np

    from ..model import robot

    tau, volt = ref.motor_torque_voltage(robot.RobotParams.default())
    fz, fx = ref.f[:, [1, 3]], ref.f[:, [0, 2]]
    loaded = fz > 1.0
    task = ref.meta.get("task", {})
    n_c = ref.n_dc + ref.n_sc
    return {"x_cm": 100 * task.get("x", 0.0), "z_cm": 100 * (task.get("box_height") or task.get("z") or 0.0),
            "all_leg_s": ref.n_dc * ref.dt, "rear_leg_s": ref.n_sc * ref.dt, "flight_s": ref.n_fl * ref.dt,
            "takeoff_vx_mps": float(ref.body[n_c, 3]), "takeoff_vz_mps": float(ref.body[n_c, 4]),
            "max_abs_torque_nm": float(np.abs(tau).max()), "max_abs_voltage_v": float(np.abs(volt).max()),
            "max_friction_ratio": float((np.abs(fx[loaded]) / fz[loaded]).max()),
            "peak_rear_fz_n": float(ref.f[:, 3].max())}


LAB_REFERENCES = ROOT.parent / "shared" / "data" / "drcl_a1_references"
"""The paper's lab's MATLAB references (``../shared``, not in the project; :mod:`jumpilc_core.to.mat_import`)."""
LAB_PAIRS = (("forward 40 cm", 0.4, 0.0, "jumpingFull_A1_1ms_h00_d40_interp.mat"),
             ("forward 60 cm", 0.6, 0.0, "jumpingFull_A1_1ms_h00_d60_interp.mat"),
             ("box (60, 20) cm", 0.6, 0.2, "jumpingFull_A1_1ms_h20_d60_interp.mat"))
"""Targets both have: task, x (m), surface z (m), the lab's file."""


def lab_comparison(lab: str | Path = LAB_REFERENCES) -> tuple[list[dict], list[tuple]]:
    """Our TO references next to the lab's at the same targets: rows and (task, ours, lab) Reference pairs.

    Ours: the target's reference as a learning run finds it (:func:`jumpilc_core.ilc.transfer.target_reference`: the
    committed one of ``data/references`` or of the map's cache where current, else solved once into
    ``build/references``); the
    lab's: converted by :func:`jumpilc_core.to.mat_import.from_mat`. Both rows use our motor model
    for voltages. Empty if ``lab`` is absent.
    """
    from .. import to
    from ..ilc import Target, transfer
    from ..model import robot
    from ..to import mat_import

    lab = Path(lab)
    if not lab.is_dir():
        return [], []
    rows, pairs = [], []
    for task, x, z, fname in LAB_PAIRS:
        ours = to.Reference.load(transfer.target_reference(Target(x, z), robot.RobotParams.default()))
        theirs = mat_import.from_mat(lab / fname)
        pairs.append((task, ours, theirs))
        for source, ref in (("ours (TO, CasADi)", ours), ("lab (DRCL-USC TO, MATLAB)", theirs)):
            rows.append({"task": task, "source": source, **_reference_figures(ref)})
    return rows, pairs


