"""The cached entry point: :func:`reference` reuses ``<out>.npz`` when :func:`reference_digest` matches."""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path

from ..io import files
from ..model import robot
from .check import check_reference
from .result import Reference
from .solver import solve
from .task import JumpTask, TOConfig


def _sources() -> list[Path]:
    """Every module of this package, sorted by file name."""
    return sorted(Path(__file__).parent.glob("*.py"), key=lambda p: p.name)


def reference_digest(task: JumpTask, cfg: TOConfig, params: robot.RobotParams) -> str:
    """Content hash of everything a reference depends on: task, config, robot, the sources of every module
    of this package (sorted by name) and of :mod:`jumpilc_core.model.robot`."""
    h = hashlib.sha256()
    h.update(files.to_json({"task": dataclasses.asdict(task), "config": cfg.to_dict(),
                            "robot": params.to_dict()}).encode())
    for path in _sources():
        h.update(path.name.encode())
        h.update(path.read_bytes())
    h.update(Path(robot.__file__).read_bytes())
    return h.hexdigest()[:16]


def reference(x: float, z: float = 0.0, box_height: float | None = None, pitch: float = 0.0,
              out: str | Path | None = None, config: TOConfig | None = None,
              params: robot.RobotParams | None = None, verbose: bool = False) -> Reference:
    """Solve (or reuse from ``out``) the reference for a jump of ``x`` m onto a surface ``z`` m high."""
    task = JumpTask(x=x, z=z, pitch=pitch, box_height=box_height)
    params = params or robot.RobotParams.default()
    cfg = (config or TOConfig()).for_robot(params)
    digest = reference_digest(task, cfg, params)
    if out is not None and Path(out).exists():
        try:
            ref = Reference.load(out)
            if ref.meta.get("digest") == digest:
                return ref
        except (OSError, ValueError, KeyError):
            pass
    ref = solve(task, cfg, params, verbose=verbose)
    ref.meta["digest"] = digest
    ref.meta["checks"] = check_reference(ref, params)
    if out is not None:
        ref.save(out)
    return ref
