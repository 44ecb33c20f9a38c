"""Files of a learning run folder: each trial's command, the update reports.

A run folder holds ``config.json``, ``commands/trial_NNN.npz`` (what trial NNN executed: joint
reference and forces; with ``commands/trial_NNN.csv`` at 1 kHz on the hardware path),
``forces/u_NNN.npy`` (the force profile), ``trials/trial_NNN.npz`` (trial logs), ``updates.json``
(one QP report per update) and ``summary.json``. Writes are atomic; the npz of a command is written
last and marks it complete.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import control
from ..io import files
from .schedule import Schedule


def command_path(run: str | Path, k: int) -> Path:
    """``commands/trial_NNN.npz`` of a run folder: what trial k executes."""
    return Path(run) / "commands" / f"trial_{k:03d}.npz"


def trial_path(run: str | Path, k: int) -> Path:
    """``trials/trial_NNN.npz`` of a run folder: trial k's log."""
    return Path(run) / "trials" / f"trial_{k:03d}.npz"


def save_command(run: str | Path, k: int, cmd: control.JumpCommand, sched: Schedule, overwrite: bool = False,
                 csv: bytes | None = None) -> None:
    """Write trial k's command: ``forces/u_NNN.npy``, the optional 1 kHz csv, then the npz (marks it complete).

    A half-written set from a killed call is replaced by the same (deterministic) content.
    """
    run = Path(run)
    files.atomic_write_npy(run / "forces" / f"u_{k:03d}.npy", np.asarray(cmd.u)[: sched.n_c], overwrite=overwrite)
    if csv is not None:
        files.atomic_write_bytes(run / "commands" / f"trial_{k:03d}.csv", csv, overwrite=overwrite)
    files.atomic_write_npz(command_path(run, k), cmd.to_arrays(), overwrite=overwrite)


def load_command(run: str | Path, k: int) -> control.JumpCommand:
    """Trial k's command from a run folder."""
    return control.JumpCommand.from_arrays(files.read_npz(command_path(run, k)), name=f"trial_{k}", meta={"trial": k})


def load_reports(run: str | Path) -> dict:
    """``updates.json`` of a run folder (trial k -> its update's report), empty if absent."""
    p = Path(run) / "updates.json"
    return files.read_json(p) if p.exists() else {}
