"""The cached entry point: :func:`reference` reuses ``<out>.npz`` when :func:`reference_digest` matches."""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path

from ..io import files
from ..model import legs, robot, world
from .check import check_reference
from .result import Reference
from .solver import solve
from .task import JumpTask, TOConfig


NOT_SOLVER = ("mat_import.py",)
"""Modules of this package a solved reference does not depend on (the lab's references' import)."""


def _sources() -> list[Path]:
    """The solver's modules (this package's but :data:`NOT_SOLVER`, sorted by file name), then the model's it reads."""
    own = sorted((p for p in Path(__file__).parent.glob("*.py") if p.name not in NOT_SOLVER), key=lambda p: p.name)
    return own + [Path(m.__file__) for m in (robot, legs, world)]


def reference_digest(task: JumpTask, cfg: TOConfig, params: robot.RobotParams) -> str:
    """Content hash of everything a reference depends on: task, config, robot, and the sources of :func:`_sources`."""
    h = hashlib.sha256()
    h.update(files.to_json({"task": dataclasses.asdict(task), "config": cfg.to_dict(),
                            "robot": params.to_dict()}).encode())
    for path in _sources():
        h.update(path.name.encode())
        h.update(path.read_bytes())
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
