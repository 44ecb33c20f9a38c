"""Offscreen rendering of simulated trials (MuJoCo; set ``MUJOCO_GL=osmesa`` on a headless machine)."""

from __future__ import annotations

import dataclasses
import re
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from .. import offscreen

from ..io import files, trial_log
from .style import STYLE

if TYPE_CHECKING:
    from ..sim import Plant, PlantConfig


def _hex_rgba(color: str | tuple | None):
    if color is None or isinstance(color, tuple):
        return color
    c = color.lstrip("#")
    return tuple(int(c[i:i + 2], 16) / 255 for i in (0, 2, 4)) + (1.0,)


TARGET_RGBA = _hex_rgba(STYLE.target)
"""The target marker (a green post at the target's x), :data:`jumpilc_core.viz.style.STYLE`'s target colour."""
EDGE_RGBA = _hex_rgba(STYLE.box_edge)
"""The box's front edge (an orange post on its front face), :data:`jumpilc_core.viz.style.STYLE`'s box-edge colour."""
SKY = 250.0
"""Grey level of the background above the floor."""


@contextmanager
def _lit(m, robot_rgba):
    """Brighter head light, and the robot's geoms in ``robot_rgba`` (if given), for the block; restored after."""
    saved = (m.vis.headlight.ambient.copy(), m.vis.headlight.diffuse.copy(), m.geom_rgba.copy())
    m.vis.headlight.ambient[:] = 0.55
    m.vis.headlight.diffuse[:] = 0.6
    if robot_rgba is not None:
        robot = m.geom_bodyid > 0
        visible = m.geom_rgba[:, 3] > 0
        m.geom_rgba[robot & visible] = robot_rgba
    try:
        yield
    finally:
        m.vis.headlight.ambient[:], m.vis.headlight.diffuse[:], m.geom_rgba[:] = saved


def _add_marks(scene, target_x: float | None, boxes) -> None:
    """A green post at ``target_x`` (m) and one on each box's front face, added to an updated scene."""
    def add(kind, size, pos, rgba, mat=np.eye(3)):
        if scene.ngeom >= scene.maxgeom:
            return
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], kind, np.asarray(size, float), np.asarray(pos, float),
                            np.asarray(mat, float).ravel(), np.asarray(rgba, np.float32))
        scene.ngeom += 1

    if target_x is not None:
        add(mujoco.mjtGeom.mjGEOM_CYLINDER, (0.008, 0.3, 0), (target_x, 0.25, 0.3), TARGET_RGBA)
    for b in boxes:  # an orange post on the box's front face, up to its top
        add(mujoco.mjtGeom.mjGEOM_CYLINDER, (0.01, b.height / 2 + 0.01, 0), (b.front_x - 0.011, 0.0, b.height / 2),
            EDGE_RGBA)


def _side_camera(lookat, distance: float = 2.1, elevation: float = -8.0) -> mujoco.MjvCamera:
    """A free camera looking at ``lookat`` (m, world) from the robot's right side (azimuth 90 deg)."""
    cam = mujoco.MjvCamera()
    cam.lookat[:] = lookat
    cam.distance, cam.azimuth, cam.elevation = distance, 90.0, elevation
    return cam


def _offscreen_size(m, width: int, height: int) -> None:
    """Grow the model's offscreen buffer to at least ``width`` x ``height`` pixels."""
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)


def _pose(plant: Plant, pos, quat, q) -> None:
    """Put the (3D) plant's robot at trunk position ``pos``, orientation ``quat`` (w, x, y, z) and joints ``q``."""
    m, d = plant.model, plant.data
    d.qpos[:3], d.qpos[3:7], d.qpos[plant._iidx[0:12]] = pos, quat, q
    mujoco.mj_forward(m, d)


def _sky(img: np.ndarray) -> np.ndarray:
    """Where nothing was rendered (MuJoCo's black background): a (H, W, 1) mask."""
    return img.sum(axis=2, keepdims=True) < 30.0


def render_strobe(plant: Plant, log: trial_log.TrialLog, times, width: int = 720, height: int = 300,
                  lookat=None, distance: float = 2.1, color=None, target_x: float | None = None) -> np.ndarray:
    """A strobe snapshot of a (3D) trial: the robot at ``times`` (s) over one side view, RGB uint8 (H, W, 3).

    Each pose is rendered offscreen (MuJoCo; set ``MUJOCO_GL=osmesa`` on a headless machine) and
    pasted over the empty scene where it differs from it, earlier poses fainter. The scene is lit
    for contrast and its sky is light; ``color`` (hex or RGBA) paints the robot (e.g. a method's
    colour); ``target_x`` (m, world) gets a green post, and every box's front edge an orange one.
    """
    if plant.config.mode != "3d":
        raise ValueError("render_strobe needs the 3D plant")
    offscreen.require()  # offscreen.MESSAGE where no GL backend can load
    m, d = plant.model, plant.data
    x_mid = float(np.mean([np.interp(t, log.t, log.base_pos[:, 0]) for t in times]))
    cam = _side_camera(lookat if lookat is not None else (x_mid, 0.0, 0.35), distance)
    _offscreen_size(m, width, height)
    with _lit(m, _hex_rgba(color)), mujoco.Renderer(m, height, width) as r:
        def frame(pos, quat, q):
            _pose(plant, pos, quat, q)
            r.update_scene(d, cam)
            _add_marks(r.scene, target_x, plant.config.boxes)
            return r.render().astype(np.float32)

        background = frame((100.0, 0.0, 0.3), (1.0, 0.0, 0.0, 0.0), np.zeros(12))
        sky = _sky(background)  # nothing rendered there: MuJoCo's black
        out = np.where(sky, SKY, background)
        for i, t in enumerate(times):
            k = int(np.clip(np.searchsorted(log.t, t), 0, len(log.t) - 1))
            img = frame(log.base_pos[k], log.base_quat[k], log.q[k])
            mask = np.abs(img - background).sum(axis=2, keepdims=True) > 12.0
            alpha = 0.35 + 0.65 * (i + 1) / len(times)
            out = np.where(mask, alpha * img + (1 - alpha) * out, out)
    return np.clip(out, 0, 255).astype(np.uint8)


def run_plant(folder: str | Path, cfg: dict | None = None) -> tuple[PlantConfig, str]:
    """The 3D plant configuration a run's trials are rendered on, and their source label.

    A simulation run: its recorded plant (``config.json["plant"]``; a planar one is rendered on the
    same configuration in 3D), "simulation". A hardware run played by the surrogate: the
    surrogate's plant (``surrogate.json``) for the run's target and robot, "<level> surrogate
    (simulation)". A hardware run with robot data is refused: the renders show simulated trials only.
    """
    from .. import ilc, sim
    from ..sim import surrogate

    folder = Path(folder)
    cfg = files.read_json(folder / "config.json") if cfg is None else cfg
    plant = cfg.get("plant")
    if isinstance(plant, dict):
        pc, source = sim.PlantConfig.from_dict(plant), "simulation"
    elif (folder / "surrogate.json").is_file():
        sur = surrogate.load(folder / "surrogate.json")
        pc = sur.plant_config(ilc.Target(**cfg["target"]), ilc.Start.from_run(folder).robot_params)
        level = next((name for name in surrogate.LEVEL_NAMES if surrogate.level(name) == sur), None)
        source = f"{level + ' ' if level else ''}surrogate (simulation)"
    elif plant == "hardware":
        raise ValueError(f"{folder}: a hardware run with robot data (no surrogate.json); the renders show "
                         "simulated trials only")
    else:
        raise ValueError(f"{folder / 'config.json'}: no plant configuration (\"plant\": {plant!r})")
    return (pc if pc.mode == "3d" else dataclasses.replace(pc, mode="3d")), source


_TRIAL = re.compile(r"trial_(\d+)\.npz")


def run_trials(folder: str | Path) -> list[int]:
    """The trial numbers of a run folder (``trials/trial_NNN.npz``), ascending."""
    found = (_TRIAL.fullmatch(p.name) for p in (Path(folder) / "trials").glob("trial_*.npz"))
    return sorted(int(mt.group(1)) for mt in found if mt)


def run_log(folder: str | Path, k: int) -> trial_log.TrialLog:
    """Trial ``k``'s log of a run folder."""
    from ..ilc import trial_path

    return trial_log.TrialLog.load(trial_path(folder, k))


def run_summary(folder: str | Path) -> tuple[dict, dict[int, dict]]:
    """A run folder's ``summary.json`` (``{}`` without one) and its per-trial rows by trial number."""
    path = Path(folder) / "summary.json"
    summary = files.read_json(path) if path.is_file() else {}
    rows = summary.get("trials") if isinstance(summary, dict) else None
    by_k = {r["k"]: r for r in rows if isinstance(r, dict) and isinstance(r.get("k"), int)} \
        if isinstance(rows, list) else {}
    return (summary if isinstance(summary, dict) else {}), by_k


def target_x(log: trial_log.TrialLog, cfg: dict) -> float:
    """The trunk CoM's target x (m, world) of a trial of a run with ``config.json`` ``cfg``."""
    return float(log.x[0] + cfg["target"]["x"])


def run_strobe(folder: str | Path, k: int | None = None, poses: int = 7, width: int = 720, height: int = 300,
               color=None) -> np.ndarray:
    """A strobe snapshot (RGB uint8) of trial ``k`` (default: the last) of a run folder, on its plant
    (:func:`run_plant`: a simulation run's, or the surrogate's for a hardware run it played).

    Poses evenly spaced from the start of the rear-leg phase to 0.15 s after touch-down; the robot in
    ``color`` (hex, e.g. a method's), the target's x marked by a green post and each box's front edge
    by an orange one.
    """
    from .. import sim

    cfg = files.read_json(Path(folder) / "config.json")
    log = run_log(folder, run_trials(folder)[-1] if k is None else k)
    plant = sim.Plant(run_plant(folder, cfg)[0])
    t0 = max(0.0, (log.takeoff_t or 0.6) - 0.35)
    t1 = min(log.t[-1], (log.touchdown_t or (log.takeoff_t or 0.6) + 0.4) + 0.15)
    return render_strobe(plant, log, np.linspace(t0, t1, poses), width, height, color=color,
                         target_x=target_x(log, cfg))
