"""What a learned simple jump carries to a new target: the skill itself (the paper's), or its learned correction.

Two transfers (``ILCConfig.transfer``), for a run that starts from a skill (:func:`start_for`):

* ``"skill"`` (the paper's Sec. IV-E): the new target's first command is the skill's own: its
  learned force profile u_s and joint reference q_s, one reference for every goal.
* ``"correction"``: what the skill learned about the robot, on the new target's own TO reference.
  The skill's correction is its learned command minus the TO reference it was learned from, the
  force du = u_s - u_ref,s over the contact phases and the joint offset dq = q_s - q_ref,s (the
  following joint reference's, :mod:`.update`). Command 1 is the target's TO reference plus that
  correction: u_ref,T + du, q_ref,T + dq; the body reference is the target's TO body trajectory.
  That force profile is brought into the learner's force set (:func:`jumpilc_core.ilc.constraints.
  within_force_limits`: f_min <= f_z <= f_max, then |f_x| <= mu f_z), as every later command is: the sum of a correction and another
  jump's reference can leave the friction cone (the ``paper`` surrogate's forward 60 cm from its 40 cm jump, issue
  15, thirteenth session: 133 friction rows and 5 force bounds broken by up to 21 N at command 1, and the update
  after trial 1 infeasible). Stage III then learns from there as from any skill.

Why (issue 15): a skill's joint reference and timing belong to its own jump. A box 30-40 cm higher
than the skill's landing needs about 1 m/s more take-off speed and another pitch rate (the forward
60 cm TO takes off at 1.5 m/s up and +0.9 rad/s, box (50, 40) cm's at 2.5 m/s and -3.5 rad/s). With
the skill's joint reference, the rear calves reach their back-EMF band before the push ends, and
Stage III's extra force arrives at a few per cent (``studies/power_limit.py``); the target's own TO
reference plans that push within the motor model. The correction keeps what the robot taught the
skill (its mis-modelling, e.g. on the hardware surrogate).

The target's reference is ``data/references/<name>.npz`` (``<robot>/`` for robots other than the A1)
where its content digest is current, else the committed cache's (``data/references/solved/``, :data:`CACHE`: the
generalisation map's targets, ``make map-references``) where its digest is current, else it is solved once into
``build/references/`` (a few s to half a minute; :func:`target_reference`). A solve that fails is recorded beside it
(``<name>.failed.json``, with the digest), so that later runs with the same digest fall back at once instead of
solving it again (a failed solve costs the TO's 1000 IPOPT iterations, about 20 s; the map has 23 such targets). The
skill's own reference is the file its run recorded (digest checked). The target's reference is planned with the
TO settings the skill's reference records (:func:`planned_with`, e.g. its ``torque_margin``), so the correction moves
between references of one kind. A skill learned from a reference on another grid than the TO's (a lab file imported
at 1 ms, :mod:`jumpilc_core.to.mat_import`: the lab's forward 40 cm has phases of 0.494, 0.302 and 0.403 s, which
no 10 ms grid holds) starts from the skill itself, and says why: the TO on that 1 ms grid (1199 knots) did not
converge for forward 45 cm in 1000 IPOPT iterations (330 s, issue 15, fifteenth session).
When the target's reference is the skill's own (e.g. the payload jump from the forward 60 cm jump),
the transfer is the skill itself, with its last trial for the skill prior. A run that learns from a
skill's own command (either transfer) weighs the force change with ``ILCConfig.skill_qu``, the Q^u the
tuning set chose for the paper's transfer, not with ``qu``, chosen for runs from a reference or a
correction (:func:`start_for`). The transferred start
is written once into the run folder (``transfer.npz``, in the skill format, :func:`export_skill`'s);
a rerun reuses it when its content digest is the same and refuses a different one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

from .. import to
from ..io import files
from .config import ILCConfig, TRANSFERS
from .schedule import Schedule
from .constraints import within_force_limits
from .start import Start, Target
ROOT = Path(__file__).resolve().parents[2]
REFERENCES = ROOT / "data" / "references"
"""The references of the paper's and the tuning set's tasks (``make references``)."""
SOLVED = ROOT / "build" / "references"
"""Where a target's reference is solved when neither ``data/references`` nor :data:`CACHE` has a current one."""
CACHE = REFERENCES / "solved"
"""Committed references (and failure records) of other targets than the tasks' (the generalisation map's,
``make map-references``), each used only where its digest is current: a clean clone need not solve them."""


def paper_transfer(cfg):
    """``cfg`` (an :class:`ILCConfig`) with the paper's transfer (Table II's second from-the-simple-jump column)."""
    return dataclasses.replace(cfg, transfer="skill")


def reference_dir(robot_name: str, root: Path = REFERENCES) -> Path:
    """Where robot ``robot_name``'s references live: the A1's in ``root``, others' in ``root/<robot>``."""
    return root if robot_name == "a1" else root / robot_name


def target_reference(target: Target, params, config: "to.TOConfig | None" = None) -> Path:
    """The TO reference file of ``target`` for the robot ``params``, planned with ``config`` (None: the code's
    :class:`jumpilc_core.to.TOConfig`): a current one of ``data/references``, else of :data:`CACHE`, else one solved (or
    reused) in ``build/references``, under a name with its digest when ``config`` is not the code's (module docstring).
    A TO that fails raises RuntimeError."""
    return _reference(target, params, config, read=(CACHE,), solve=SOLVED)


def cache_reference(target: Target, params, config: "to.TOConfig | None" = None, root: Path = CACHE) -> Path:
    """Solve (or reuse) ``target``'s reference into the committed cache ``root`` (``make map-references``), named as
    :func:`target_reference` looks it up there; ``data/references``' own where current. RuntimeError (recorded
    there) when the TO fails."""
    return _reference(target, params, config, read=(), solve=root)


def _reference(target: Target, params, config, read: tuple[Path, ...], solve: Path) -> Path:
    """``target``'s reference: the task's file of ``data/references`` (flat targets), then each folder of ``read``,
    where current (:func:`_current`); else solved (or reused) in ``solve`` (:func:`solve_into`)."""
    task = to.JumpTask(x=target.x, z=target.z, pitch=target.pitch)
    cfg = (config or to.TOConfig()).for_robot(params)
    digest = to.reference_digest(task, cfg, params)
    name = task.name if target.pitch == 0.0 else f"{task.name}_pitch{target.pitch:.4f}"
    name = name if cfg == to.TOConfig().for_robot(params) else f"{name}_{digest[:8]}"
    known = [reference_dir(params.name) / f"{task.name}.npz"] if target.pitch == 0.0 else []
    for path in known + [reference_dir(params.name, root) / f"{name}.npz" for root in read]:
        found = _current(path, digest)
        if found is not None:
            return found
    out = reference_dir(params.name, solve) / f"{name}.npz"
    out.parent.mkdir(parents=True, exist_ok=True)
    return solve_into(out, target, cfg, params, digest)


def _current(path: Path, digest: str) -> Path | None:
    """``path`` if it holds the reference of ``digest``; raises the recorded error if ``path``'s failure record
    (``<name>.failed.json``) is of ``digest``; else None (absent, another digest, or unreadable)."""
    failed = path.with_suffix(".failed.json")
    if failed.exists():
        record = files.read_json(failed)
        if record.get("digest") == digest:
            raise RuntimeError(f"{record['error']} (recorded in {failed})")
    if path.exists():
        try:
            if to.Reference.load(path).meta.get("digest") == digest:
                return path
        except files.NPZ_ERRORS:
            pass
    return None


def solve_into(out: Path, target: Target, cfg: "to.TOConfig", params, digest: str) -> Path:
    """The reference of ``target`` in ``out`` (reused where current), else solved there; a failed solve is recorded
    in ``<out>.failed.json`` and raises RuntimeError (at once, from the record, when the digest is the same)."""
    found = _current(out, digest)
    if found is not None:
        return found
    try:
        to.reference(target.x, target.z, pitch=target.pitch, out=out, config=cfg, params=params)
    except RuntimeError as exc:
        files.atomic_write_json(out.with_suffix(".failed.json"), {"digest": digest, "error": str(exc)}, overwrite=True)
        raise
    return out


def skill_reference(skill: Start) -> Start:
    """The TO reference a skill's command was learned on: the reference its run recorded, through the skills it
    was learned from (a surrogate skill learned from a simulation skill) or the target reference of the
    transfer it started from. Each file's digest must be the one recorded."""
    path, seen = Path(skill.source), []
    while True:
        meta = json.loads(str(files.read_npz(path)["meta_json"]))
        src = meta["target_reference"] if meta.get("transfer") == "correction" else (meta.get("source") or {})
        if src.get("kind", "reference") == "reference":
            return _recorded(src, path, skill, lambda p: Start.from_reference(p, robot_name=skill.robot_params.name))
        if str(path) in seen or len(seen) > 20:
            raise ValueError(f"{skill.source}: its chain of skills does not end in a TO reference ({seen})")
        seen.append(str(path))
        path = Path(_recorded(src, path, skill, lambda p: Start.from_skill(p, robot_name=skill.robot_params.name)).source)


def _recorded(src: dict, by: Path, skill: Start, load) -> Start:
    """The start file ``src`` ({"path", "digest"}) that the file ``by`` records, loaded and digest-checked."""
    path = Path(src["path"])
    if not path.exists() and src.get("kind", "reference") == "reference":
        path = reference_dir(skill.robot_params.name) / path.name
    if not path.exists():
        raise ValueError(f"{by}: learned from {src['path']}, which is missing; its correction has nothing to be "
                         f"measured against (restore it, or use transfer='skill')")
    found = load(path)
    if found.digest != src.get("digest"):
        raise ValueError(f"{by}: learned from the file with digest {src.get('digest')!r}, but {path} has digest "
                         f"{found.digest!r}; relearn the skill (make skills) or restore that file")
    return found


def planned_with(reference: Start) -> "to.TOConfig":
    """The TO settings a reference start was planned with (its file's meta "config"): a skill's target reference is
    planned as the skill's own was (e.g. with the same ``torque_margin``), so that the correction moves between
    references of one kind."""
    return to.TOConfig.from_dict(to.Reference.load(reference.source).meta["config"])


def correction(skill: Start, source: Start) -> tuple[np.ndarray, np.ndarray]:
    """The skill's learned correction: du (n_c, 4) over the contact phases and dq on the skill's grid (M, 4)."""
    s, r = skill.command, source.command
    if (s.t_dc, s.t_sc, s.t_fl) != (r.t_dc, r.t_sc, r.t_fl) or s.u_dt != r.u_dt:
        raise ValueError(f"{skill.source}: its contact schedule differs from its reference's {source.source}")
    n_c = int(round(s.t_contact / s.u_dt))
    du = s.u[:n_c] - r.u[:n_c]
    t = np.arange(int(round(s.t_ref[-1] / s.u_dt)) + 1) * s.u_dt
    dq = np.stack([np.interp(t, s.t_ref, s.q_ref[:, j]) - np.interp(t, r.t_ref, r.q_ref[:, j]) for j in range(4)], 1)
    return du, dq


def transferred(skill: Start, source: Start, target_ref: Start, out: str | Path, cfg: ILCConfig | None = None) -> Path:
    """Write ``out``: the target's reference ``target_ref`` plus the skill's correction, as a skill file.

    The force profile is brought into ``cfg``'s force set (module docstring; ``cfg`` None: :class:`ILCConfig`'s
    defaults).
    """
    cfg = cfg or ILCConfig()
    du, dq = correction(skill, source)
    cmd = target_ref.command
    if (cmd.t_dc, cmd.t_sc, cmd.t_fl) != (skill.command.t_dc, skill.command.t_sc, skill.command.t_fl):
        raise ValueError(f"{target_ref.source}: its contact schedule differs from the skill's {skill.source}")
    u = within_force_limits(cmd.u[: len(du)] + du, Schedule.of(cmd).stance_mask(), cfg.mu, cfg.f_min, cfg.f_max)
    cmd = cmd.with_u(u, source="transfer").with_joint_offset(dq)
    meta = {"name": Path(out).stem, "target": target_ref.source_target.to_dict(), "transfer": "correction",
            "skill": {"path": str(skill.source), "digest": skill.digest},
            "skill_reference": {"path": str(source.source), "digest": source.digest},
            "target_reference": {"path": str(target_ref.source), "digest": target_ref.digest},
            "robot": skill.robot_params.to_dict(), "code_version": files.code_version()}
    h = hashlib.sha256(cmd.digest().encode())
    h.update(files.to_json({k: v for k, v in meta.items() if k not in ("code_version", "name")}).encode())
    meta["digest"] = h.hexdigest()[:16]
    out = Path(out)
    if out.exists():
        old = json.loads(str(files.read_npz(out)["meta_json"])).get("digest")
        if old == meta["digest"]:
            return out
        raise FileExistsError(f"{out} holds another transfer (digest {old!r}, this one {meta['digest']!r}); "
                              f"it is never overwritten: use a new run folder")
    arrays = {**cmd.to_arrays(), "body_ref": target_ref.body_ref, "meta_json": np.array(files.to_json(meta))}
    files.atomic_write_npz(out, arrays, overwrite=False)
    return out


def start_for(start: Start, target: Target, run: str | Path, cfg) -> tuple[Start, object, dict | None]:
    """The start a run from ``start`` towards ``target`` learns from, the learner's settings for it and what was
    transferred (module docstring; None for a start that is a reference). A run that learns from a skill's own
    command weighs the force change with ``cfg.skill_qu`` (the paper's transfer's Q^u, chosen on the tuning set's
    skill tasks) where it is set. A target whose TO fails learns from the skill itself, and says why."""
    start, info = _start_for(start, target, run, cfg.transfer, cfg)
    if info is not None and info["transfer"] == "skill" and cfg.skill_qu is not None:
        cfg = dataclasses.replace(cfg, qu=cfg.skill_qu)
    return start, cfg, info


def _start_for(start: Start, target: Target, run: str | Path, transfer: str,
               cfg: ILCConfig | None = None) -> tuple[Start, dict | None]:
    if transfer not in TRANSFERS:
        raise ValueError(f"ILCConfig.transfer must be one of {TRANSFERS}, got {transfer!r}")
    if start.kind != "skill":
        return start, None
    if transfer == "skill":
        return start, {"transfer": "skill"}
    source = skill_reference(start)
    planned = planned_with(source)
    if planned.dt != to.TOConfig().dt:
        return start, {"transfer": "skill", "reason": f"the skill's reference {source.source} is on a "
                       f"{planned.dt * 1e3:g} ms grid (phases {source.command.t_dc:g}, {source.command.t_sc:g}, "
                       f"{source.command.t_fl:g} s), on which the TO plans no target (module docstring)"}
    try:
        path = target_reference(target, start.robot_params, planned)
    except RuntimeError as exc:
        return start, {"transfer": "skill", "reason": f"the target's TO reference failed: {exc}"}
    target_ref = Start.from_reference(path, robot_name=start.robot_params.name)
    if target_ref.digest == source.digest:
        return start, {"transfer": "skill", "reason": "the target's TO reference is the skill's own"}
    Path(run).mkdir(parents=True, exist_ok=True)
    out = transferred(start, source, target_ref, Path(run) / "transfer.npz", cfg)
    return (Start.from_skill(out, robot_name=start.robot_params.name),
            {"transfer": "correction", "skill": start.source, "target_reference": str(path)})
