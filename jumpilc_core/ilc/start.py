"""What a learning run starts from and aims at: :class:`Target`, :class:`Start` (a TO reference or a skill), skills.

A skill (:func:`export_skill`) is a learned jump: the force profile and joint reference of a run's
reached trial (a run that did not reach: its best, :func:`skill_trial`), with the body trajectories, for
simple-to-hard transfer (Stage III only).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import control
from ..io import files, trial_log
from ..model import robot
from .config import ILCError
from .schedule import Schedule
from .runfolder import load_command, trial_path


@dataclass(frozen=True)
class Target:
    """A jump target in the paper's (x, z) notation: forward distance x (m), landing height z (m), pitch (rad)."""

    x: float
    z: float = 0.0
    pitch: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready dict (SI units)."""
        return dataclasses.asdict(self)


def recorded_robot(recorded: dict | None, path, robot_name: str | None = None,
                   allow_other_robot: bool = False) -> robot.RobotParams:
    """The robot a file (``path``) was made for, from its recorded ``RobotParams.to_dict()`` (None: an A1 file
    from before robots were recorded by name).

    ``robot_name`` (e.g. ``--robot``) must be that robot, and the recorded figures must be that robot's
    current ones (:func:`robot_differences`); either mismatch is an error naming both, unless
    ``allow_other_robot`` (then ``robot_name``'s robot, or the recorded one's, is used).
    """
    name = (recorded or {}).get("name", "a1")
    if robot_name is not None and robot_name != name and not allow_other_robot:
        raise ValueError(f"{path}: made for the robot {name!r}, not for {robot_name!r} (--robot {robot_name}); "
                         f"use a reference or skill of {robot_name!r}, or pass --allow-other-robot")
    params = robot.RobotParams.load(robot_name or name)
    diff = robot_differences(recorded, params)
    if diff and not allow_other_robot:
        raise ValueError(f"{path}: made for another robot than the one in use ({params.name}): "
                         + "; ".join(f"{k} {a!r} (ours {b!r})" for k, (a, b) in diff.items())
                         + "; pass --allow-other-robot to learn from it anyway")
    return params


def robot_differences(recorded: dict | None, params: robot.RobotParams | None = None) -> dict:
    """Fields where a file's recorded robot (``RobotParams.to_dict()``) differs from ``params``: name -> (file, ours)."""
    if recorded is None:
        return {}
    ours = json.loads(files.to_json((params or robot.RobotParams.default()).to_dict()))
    theirs = json.loads(files.to_json(recorded))
    return {k: (theirs.get(k), ours.get(k)) for k in sorted(set(ours) | set(theirs)) if theirs.get(k) != ours.get(k)}


@dataclass(frozen=True, eq=False)
class Start:
    """What a learning run starts from: a command (joint reference, u_1), the body reference, its own target."""

    command: control.JumpCommand
    body_ref: np.ndarray  # (N+1, 6) at 1 ms, x from the start
    source_target: Target
    kind: str  # 'reference' or 'skill'
    source: str  # file it came from
    digest: str
    robot_params: robot.RobotParams = field(default_factory=robot.RobotParams.default)  # the robot it is for
    prior_log: trial_log.TrialLog | None = None  # a skill's own last trial (the measured log of its command)

    @classmethod
    def from_reference(cls, path: str | Path, allow_other_robot: bool = False,
                       robot_name: str | None = None) -> "Start":
        """From a trajectory-optimised reference file (``to.Reference``), for the robot it records.

        A reference made for another robot than ``robot_name`` (or whose recorded figures differ from
        that robot's, :func:`recorded_robot`) is an error naming both, unless ``allow_other_robot``.
        """
        from .. import to

        try:
            ref = to.Reference.load(path)
        except FileNotFoundError:
            raise
        except files.NPZ_ERRORS as e:  # a damaged file says which it is
            raise files.damaged_npz(path, e) from None
        params = recorded_robot(ref.meta.get("robot"), path, robot_name, allow_other_robot)
        body = ref.body_1ms()
        body[:, 0] -= body[0, 0]
        task = ref.meta["task"]
        surface = task["z"] if task.get("box_height") is None else task["box_height"]
        return cls(ref.to_command(), body, Target(task["x"], surface, task.get("pitch", 0.0)), "reference",
                   str(path), ref.meta.get("digest", ""), params)

    @classmethod
    def from_skill(cls, path: str | Path, robot_name: str | None = None) -> "Start":
        """From a skill exported by :func:`export_skill`, for the robot it records (checked as in
        :meth:`from_reference`; no ``--allow-other-robot``: a learned jump belongs to its robot)."""
        z = files.read_npz(path)
        meta = json.loads(str(z["meta_json"]))
        params = recorded_robot(meta.get("robot"), path, robot_name)
        cmd = control.JumpCommand.from_arrays(z, name=meta.get("name", "skill"), meta={"source": "skill"})
        body = np.array(z["body_ref"])
        t = meta["target"]
        prior = None
        if "prior_meta_json" in z:  # skills exported since issue 15's skill prior carry their last trial's log
            prior = trial_log.TrialLog.from_arrays(z, "prior_", path)
        return cls(cmd, body, Target(t["x"], t["z"], t["pitch"]), "skill", str(path), meta["digest"], params, prior)

    @classmethod
    def from_config(cls, start: dict) -> "Start":
        """From a run's ``config.json`` 'start' entry ({'kind': 'reference'|'skill', 'path': ...})."""
        return cls.from_reference(start["path"]) if start["kind"] == "reference" else cls.from_skill(start["path"])

    @classmethod
    def from_run(cls, run: str | Path) -> "Start":
        """The start of a run folder: its own copy (``start.npz``, content digest checked).

        The copy's path (``start.file`` of ``config.json``) must lie inside the run folder (:func:`files.inside`:
        a run reads only its own files; ``start.path``, where the start came from, is a record and never read).
        The start's digest must be the one ``config.json`` records; a mismatch is an error naming the file and
        both digests (a run never learns from another reference than its own).
        """
        run = Path(run)
        where = f"{run / 'config.json'} start.file"
        entry = files.read_json(run / "config.json")["start"]
        if not entry.get("file"):
            raise files.FileContentError(f"{where}: missing; the run has no copy of its start (a run reads only "
                                         "its own files): make the run again")
        path = files.inside(run, entry["file"], where)
        got = files.content_digest(path)
        if got != entry["file_digest"]:
            raise files.FileContentError(f"{path}: content digest {got}, but {run / 'config.json'} records "
                                         f"{entry['file_digest']}; the run's copy of its start was changed")
        start = cls.from_reference(path) if entry["kind"] == "reference" else cls.from_skill(path)
        if start.digest != entry["digest"]:
            raise files.FileContentError(f"{path}: a {entry['kind']} with digest {start.digest!r}, but this run "
                                         f"started from {entry['path']} with digest {entry['digest']!r}")
        return dataclasses.replace(start, source=entry["path"])

    def copy_into(self, run: str | Path) -> dict:
        """Copy the start's file into ``run/start.npz`` (refusing a different existing copy); its config entry."""
        run = Path(run)
        data = Path(self.source).read_bytes()
        dest = run / "start.npz"
        if dest.exists() and dest.read_bytes() != data:
            raise FileExistsError(f"{dest} holds another start than {self.source}")
        if not dest.exists():
            files.atomic_write_bytes(dest, data, overwrite=False)
        return {"kind": self.kind, "path": str(self.source), "digest": self.digest, "file": dest.name,
                "file_digest": files.bytes_digest(data)}

    def target_state(self, target: Target, velocity_shift: bool = True) -> np.ndarray:
        """The body reference with its final state moved to ``target``: (N+1, 6), SI units.

        x and z are shifted by the difference between the targets and the pitch is set to the target's.
        With ``velocity_shift`` (``ILCConfig.target_velocity_shift``, off in the paper's method as written)
        the final velocities change by the same differences divided by the scheduled flight time
        (from the end of contact to N). A ballistic flight of that length ends displaced by
        Delta p when it starts with Delta v = Delta p / T_flight; the flight keeps that velocity
        change, and it holds for pitch too (constant pitch rate). Without it, the goal stage weighs a
        final velocity that belongs to the source jump. The learner then settles where the velocity
        and position errors balance, e.g. about 0.8 cm short on forward 60 cm from a 40 cm skill.
        """
        sched = Schedule.of(self.command)
        t_flight = (sched.n - sched.n_c) * sched.dt
        body = self.body_ref.copy()
        d = np.array([target.x - self.source_target.x, target.z - self.source_target.z,
                      target.pitch - body[-1, 2]])
        body[-1, :3] += d
        if t_flight > 0 and velocity_shift:
            body[-1, 3:] += d / t_flight
        return body


def skill_trial(summary: dict) -> int:
    """The trial a run's skill is made of: the first within the tolerances; in a run that reached none, the trial
    closest to the target (the least of its largest error in tolerance units, |e_x| / tol_x, |e_z| / tol_z,
    |e_theta| / tol_theta), among those that landed well if any did (the earliest of equals). The paper's skills
    were reached; where a run does not reach, its last trial may be a fall, and the best one is the jump it learned
    (ours; the skill's meta says ``reached``)."""
    rows = summary["trials"]
    if summary.get("reached_at_trial"):
        return int(summary["reached_at_trial"])
    tol = summary["tolerances"]
    good = [r for r in rows if not (r.get("bad_landing") or r.get("crashed"))] or rows
    score = lambda r: max(abs(r["e_x_cm"]) / tol["x_cm"], abs(r["e_z_cm"]) / tol["z_cm"],  # noqa: E731
                          abs(r["e_theta_deg"]) / tol["theta_deg"])
    return int(min(good, key=lambda r: (score(r), r["k"]))["k"])


def export_skill(run: str | Path, out: str | Path) -> Path:
    """Save a run's learned jump (the force profile, joint reference and body trajectories of its
    :func:`skill_trial`) as a skill."""
    run = Path(run)
    cfg = files.read_json(run / "config.json")
    summary = files.read_json(run / "summary.json")
    rows = summary["trials"]
    if not rows:
        raise ILCError(f"{run}: no trials to export")
    k = skill_trial(summary)
    start = Start.from_run(run)
    cmd = load_command(run, k)
    log = trial_log.TrialLog.load(trial_path(run, k))
    target = Target(**cfg["target"])
    body_ref = start.target_state(target, cfg["ilc"].get("target_velocity_shift", True))
    meta = {"name": Path(out).stem, "target": target.to_dict(), "from_run": str(run), "trial": k,
            "reached": summary.get("reached_at_trial") is not None, "source": cfg["start"],
            "robot": start.robot_params.to_dict(), "code_version": files.code_version()}
    arrays = {**cmd.to_arrays(), "body_ref": body_ref, "body_actual": log.body_state(), **log.to_arrays("prior_")}
    h = hashlib.sha256(cmd.digest().encode())  # the learned profile and joint reference
    h.update(files.to_json({k: v for k, v in meta.items() if k != "code_version"}).encode())
    meta["digest"] = h.hexdigest()[:16]  # content hash of the learned profile and its provenance
    if Path(out).exists() and _same_skill(out, meta["digest"]):
        return Path(out)  # exported before from the same run: kept, so that runs' copies of it stay valid
    arrays["meta_json"] = np.array(files.to_json(meta))
    files.atomic_write_npz(out, arrays)
    files.atomic_write_json(Path(out).with_suffix(".json"), meta)
    return Path(out)


def _same_skill(path: str | Path, digest: str) -> bool:
    """Whether the skill file at ``path`` has content digest ``digest`` (a damaged or other file: False)."""
    try:
        return json.loads(str(files.read_npz(path)["meta_json"])).get("digest") == digest
    except files.NPZ_ERRORS:
        return False
