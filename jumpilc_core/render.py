"""Offscreen rendering of simulated trials (MuJoCo; set ``MUJOCO_GL=osmesa`` on a headless machine)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from . import trial

if TYPE_CHECKING:
    from .sim import Plant


def render_strobe(plant: Plant, log: trial.TrialLog, times, width: int = 720, height: int = 300,
                  lookat=None, distance: float = 2.1) -> np.ndarray:
    """A strobe snapshot of a (3D) trial: the robot at ``times`` (s) over one side view, RGB uint8 (H, W, 3).

    Each pose is rendered offscreen (MuJoCo; set ``MUJOCO_GL=osmesa`` on a headless machine) and
    pasted over the empty scene where it differs from it, earlier poses fainter.
    """
    if plant.config.mode != "3d":
        raise ValueError("render_strobe needs the 3D plant")
    m, d = plant.model, plant.data
    jq = plant._iidx[0:12]
    x_mid = float(np.mean([np.interp(t, log.t, log.base_pos[:, 0]) for t in times]))
    cam = mujoco.MjvCamera()
    cam.lookat[:] = lookat if lookat is not None else (x_mid, 0.0, 0.35)
    cam.distance, cam.azimuth, cam.elevation = distance, 90.0, -8.0
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)
    with mujoco.Renderer(m, height, width) as r:
        def frame(pos, quat, q):
            d.qpos[:3], d.qpos[3:7], d.qpos[jq] = pos, quat, q
            mujoco.mj_forward(m, d)
            r.update_scene(d, cam)
            return r.render().astype(np.float32)

        background = frame((100.0, 0.0, 0.3), (1.0, 0.0, 0.0, 0.0), np.zeros(12))
        out = background.copy()
        for i, t in enumerate(times):
            k = int(np.clip(np.searchsorted(log.t, t), 0, len(log.t) - 1))
            img = frame(log.base_pos[k], log.base_quat[k], log.q[k])
            mask = np.abs(img - background).sum(axis=2, keepdims=True) > 12.0
            alpha = 0.35 + 0.65 * (i + 1) / len(times)
            out = np.where(mask, alpha * img + (1 - alpha) * out, out)
    return np.clip(out, 0, 255).astype(np.uint8)
