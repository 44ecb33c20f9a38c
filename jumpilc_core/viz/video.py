"""Videos of a run's trials: the robot replayed from its trial logs, MP4 (H.264), MuJoCo offscreen rendering.

Set ``MUJOCO_GL=osmesa`` (or ``egl``) on a headless machine. Every frame is a render of the 3D
plant posed from a trial log (trunk position and orientation, the 12 joint angles), seen from the
robot's right side by a camera that follows the trunk, lit and with a light sky as the strobes of
:mod:`jumpilc_core.viz`: the target's x is a green post, each box's front edge an orange one.
Drawn on each frame: the label (trial, method, source), the time in the trial; after the trial
a short hold of its last pose with its landing error, when the run's ``summary.json`` holds it.

Nothing here is hardware footage: a simulation run is labelled "simulation", a hardware run
played by the surrogate "surrogate (simulation)" (its level when it is a built-in one), and a
hardware run with robot data (no ``surrogate.json``) is refused.
"""

from __future__ import annotations

import importlib.util
import math
import os
import re
import tempfile
from collections.abc import Iterator, Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from .. import offscreen

from . import render
from ..io import files, trial_log

if TYPE_CHECKING:
    from ..sim import Plant

MAX_BYTES = 2_000_000
"""The size budget of one video (bytes): the encoder's bit rate is capped to stay under it."""
CRF = 23
"""x264 constant rate factor (lower: better and larger); the bit-rate cap of :data:`MAX_BYTES` still holds."""
HOLD_S = 0.5
"""How long each trial's last pose is held (with its landing error) before the next trial, s."""
METHOD_NAMES = {"proposed": "proposed ILC", "ilc-mpc": "ILC-MPC", "pd-ilc": "PD-type ILC", "srb-mpc": "SRB-MPC"}
"""Display names of the ``method`` a run's ``config.json`` records (as in the figures)."""
LITERAL = " (paper's method as written)"
SEP = " \N{EM DASH} "
"""Between the parts of a label."""
TEXT_RGB = (20, 20, 20)
BOX_RGBA = (255, 255, 255, 190)


# ------------------------------------------------------------------ frames
@lru_cache(maxsize=8)
def _font(size: int):
    """DejaVu Sans (shipped with matplotlib: found without importing it), else Pillow's default font."""
    from PIL import ImageFont

    spec = importlib.util.find_spec("matplotlib")
    for root in (spec.submodule_search_locations or []) if spec else []:
        path = Path(root) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if path.is_file():
            return ImageFont.truetype(str(path), size)
    return ImageFont.load_default(size)


def _wrap(draw, text: str, font, width: float, sep: str) -> str:
    """``text`` broken at its ``sep`` into lines no wider than ``width`` where it can be (a broken line ends in
    the separator, its trailing blank dropped)."""
    lines: list[str] = []
    for part in text.split(sep) if text else []:
        if lines and draw.textlength(lines[-1] + sep + part, font=font) <= width:
            lines[-1] += sep + part
        else:
            if lines:
                lines[-1] += sep.rstrip()
            lines.append(part)
    return "\n".join(lines)


def _draw_text(img: np.ndarray, top: str = "", bottom_left: str = "", bottom_right: str = "") -> np.ndarray:
    """``img`` (RGB uint8) with text at the top left and the bottom corners, each on a light box.

    The font is as large as a twentieth of the height allows while the lines still fit the width,
    down to 8 px; below that the top text breaks at its " — " separators and the bottom left one at
    its commas, and the bottom right text goes above the bottom left one if they do not fit side by side.
    """
    from PIL import Image, ImageDraw

    h, w = img.shape[:2]
    pad = max(3, round(h / 70))
    room = w - 4 * pad
    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im, "RGBA")
    size = max(8, round(h / 20))
    while size > 8 and (draw.textlength(top, font=_font(size)) > room
                        or draw.textlength(bottom_left + bottom_right, font=_font(size)) > room - 4 * pad):
        size -= 1
    font = _font(size)
    top, left = _wrap(draw, top, font, room, SEP), _wrap(draw, bottom_left, font, room, ", ")
    widest = max((draw.textlength(line, font=font) for line in left.splitlines()), default=0.0)
    side_by_side = widest + draw.textlength(bottom_right, font=font) <= room - 4 * pad

    def put(text, x, y, anchor):
        if not text:
            return None
        box = draw.multiline_textbbox((x, y), text, font=font, anchor=anchor)
        draw.rectangle((box[0] - pad, box[1] - pad, box[2] + pad, box[3] + pad), fill=BOX_RGBA)
        draw.multiline_text((x, y), text, font=font, fill=TEXT_RGB, anchor=anchor)
        return box

    put(top, 2 * pad, 2 * pad, "la")
    box = put(left, 2 * pad, h - 2 * pad, "ld")
    y = h - 2 * pad if box is None or side_by_side else box[1] - 3 * pad
    put(bottom_right, w - 2 * pad, y, "rd")
    return np.asarray(im)


def error_text(row: dict | None) -> str:
    """The landing-error line of a summary row (``e_x_cm``, ``e_z_cm``, ``e_theta_deg``), or "" without them."""
    if not row or any(not isinstance(row.get(k), (int, float)) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")):
        return ""
    text = (f"landing error: x {row['e_x_cm']:+.1f} cm, z {row['e_z_cm']:+.1f} cm, "
            f"pitch {row['e_theta_deg']:+.1f}\N{DEGREE SIGN}")
    return text + (" (bad landing)" if row.get("bad_landing") else "") + (" (crash)" if row.get("crashed") else "")


def frame_times(log: trial_log.TrialLog, fps: float) -> np.ndarray:
    """The log times (s) of a trial's frames at ``fps``: from its first sample, every 1/fps, to its last."""
    n = int(math.floor((log.t[-1] - log.t[0]) * fps + 1e-9)) + 1
    return log.t[0] + np.arange(n) / fps


def trial_frames(plant: Plant, log: trial_log.TrialLog, fps: float = 30, width: int = 480, height: int = 270,
                 target_x: float | None = None, label: str = "", color=None, *, error: str = "",
                 hold: float = HOLD_S, distance: float = 1.8) -> Iterator[np.ndarray]:
    """A trial's video frames, RGB uint8 (height, width, 3): the robot posed from ``log`` at ``fps`` (real time).

    ``plant`` must be 3D (its model is posed, not simulated). The camera looks from the robot's
    right side (azimuth 90 deg, as the strobes) at the trunk, following its x. ``target_x`` (m,
    world) gets a green post, every box's front edge an orange one; ``color`` (hex or RGBA) paints
    the robot. Drawn: ``label`` (top left) and the time in the trial (bottom right); then the last
    pose is held for ``hold`` s with ``error`` (e.g. :func:`error_text`) at the bottom left.
    """
    if plant.config.mode != "3d":
        raise ValueError("trial_frames needs the 3D plant")
    offscreen.require()  # offscreen.MESSAGE where no GL backend can load
    m, d = plant.model, plant.data
    times = frame_times(log, fps)
    render._offscreen_size(m, width, height)
    with render._lit(m, render._hex_rgba(color)), mujoco.Renderer(m, height, width) as r:
        img = None
        for t in times:
            k = int(np.clip(np.searchsorted(log.t, t - 1e-9), 0, len(log.t) - 1))
            render._pose(plant, log.base_pos[k], log.base_quat[k], log.q[k])
            r.update_scene(d, render._side_camera((float(log.base_pos[k, 0]), 0.0, 0.35), distance))
            render._add_marks(r.scene, target_x, plant.config.boxes)
            img = r.render()
            img = np.where(render._sky(img), np.uint8(render.SKY), img)
            yield _draw_text(img, label, "", f"t = {t - log.t[0]:.2f} s")
        last = _draw_text(img, label, error, f"t = {times[-1] - log.t[0]:.2f} s")
        for _ in range(int(round(hold * fps))):
            yield last


# ------------------------------------------------------------------ run folders
def resolve_trials(trials: Sequence[int | str], available: Sequence[int],
                   folder: str | Path = "the run") -> list[int]:
    """Trial numbers for ints / digit strings / "first" / "last" against a run's ``available`` ones (each once)."""
    if not available:
        raise ValueError(f"{folder}: no trials (no trials/trial_NNN.npz)")
    out: list[int] = []
    for item in trials:
        key = str(item).strip().lower()
        if key in ("first", "last"):
            k = available[0] if key == "first" else available[-1]
        elif re.fullmatch(r"\d+", key):
            k = int(key)
        else:
            raise ValueError(f"trial {item!r}: not a trial number, 'first' or 'last'")
        if k not in available:
            raise ValueError(f"trial {k} is not in {folder} (its trials: {_ranges(available)})")
        if k not in out:
            out.append(k)
    if not out:
        raise ValueError("no trials asked for")
    return out


def _ranges(ks: Sequence[int]) -> str:
    """1, 2, 3, 5 -> '1-3, 5'."""
    parts, start = [], ks[0]
    for a, b in zip(ks, [*ks[1:], None]):
        if b != a + 1:
            parts.append(str(a) if a == start else f"{start}-{a}")
            start = b
    return ", ".join(parts)


def method_name(cfg: dict, summary: dict | None = None) -> str:
    """The display name of a run's method (``config.json["method"]``), "" if it records none."""
    method = cfg.get("method") or ""
    name = METHOD_NAMES.get(method, method)
    literal = (summary or {}).get("paper_literal") or (cfg.get("ilc") or {}).get("paper_literal")
    return name + (LITERAL if name and literal else "")


def trial_label(k: int, n: int, name: str, source: str) -> str:
    """The label of trial ``k`` of ``n``, e.g. "trial 3 of 8 — proposed ILC — simulation" (empty parts left out)."""
    return SEP.join(part for part in (f"trial {k} of {n}", name, source) if part)


def _check_video_args(folder: Path, out: Path, fps: float, width: int, height: int, overwrite: bool) -> None:
    """The arguments of :func:`write_run_video`, refused with a message that names the file or the value."""
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such run folder")
    if not (folder / "config.json").is_file():
        raise FileNotFoundError(f"{folder / 'config.json'}: not found ({folder} is not a run folder)")
    if out.suffix.lower() != ".mp4":
        raise ValueError(f"{out}: the video is an MP4 file; name it *.mp4")
    if not overwrite and out.exists():
        raise FileExistsError(f"{out} exists; pass overwrite=True (jumpilc video --overwrite) to replace it")
    for name, v in (("width", width), ("height", height)):
        if int(v) != v or v < 16 or v % 2:
            raise ValueError(f"{name} {v}: must be an even number of pixels, at least 16")
    if not fps > 0:
        raise ValueError(f"fps {fps}: must be > 0")


def write_run_video(folder: str | Path, trials: Sequence[int | str], out: str | Path, fps: float = 30,
                    width: int = 480, height: int = 270, *, label: str | None = None, color=None,
                    hold: float = HOLD_S, overwrite: bool = False, crf: int = CRF,
                    max_bytes: int = MAX_BYTES) -> Path:
    """Render trials of a run folder into one MP4 (H.264, yuv420p) at ``out``; return its path.

    ``trials``: trial numbers and/or "first" / "last" (resolved against ``folder/trials``; each
    once). Each trial is played in real time at ``fps``, then its last pose is held ``hold`` s
    with its landing error (from ``summary.json``, if it holds it). Each frame reads "trial k of
    N — ``label`` — source" (``label`` default: the run's method; the source, "simulation" or
    "surrogate (simulation)", is always there). ``width`` and ``height`` must be even (yuv420p).
    The bit rate is capped so that the file stays under ``max_bytes``. The file is written to a
    temporary file in the same folder and then moved into place; an existing ``out`` is an error
    unless ``overwrite``.
    """
    import imageio_ffmpeg

    from .. import sim

    folder, out = Path(folder), Path(out)
    _check_video_args(folder, out, fps, width, height, overwrite)
    available = render.run_trials(folder)
    ks = resolve_trials(trials, available, folder)
    cfg = files.read_json(folder / "config.json")
    pc, source = render.run_plant(folder, cfg)
    summary, rows = render.run_summary(folder)
    name = method_name(cfg, summary) if label is None else label
    logs = {k: render.run_log(folder, k) for k in ks}
    n_frames = sum(len(frame_times(log, fps)) + int(round(hold * fps)) for log in logs.values())
    duration = n_frames / fps
    rate = int(0.9 * 8 * max_bytes / (duration + 1.0))  # VBV: size <= rate * (duration + buffer of 1 s)

    offscreen.require()  # before a writer is opened: offscreen.MESSAGE where no GL backend can load
    plant = sim.Plant(pc)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".mp4")
    os.close(fd)
    try:
        writer = imageio_ffmpeg.write_frames(
            tmp, (int(width), int(height)), fps=fps, codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
            macro_block_size=2, ffmpeg_log_level="error",
            output_params=["-crf", str(int(crf)), "-maxrate", str(rate), "-bufsize", str(rate),
                           "-preset", "medium", "-movflags", "+faststart"])
        writer.send(None)
        try:
            for k, log in logs.items():
                text = trial_label(k, len(available), name, source)
                for frame in trial_frames(plant, log, fps, width, height, render.target_x(log, cfg), text, color,
                                          error=error_text(rows.get(k)), hold=hold):
                    writer.send(np.ascontiguousarray(frame))
        finally:
            writer.close()
        files.atomic_write_bytes(out, Path(tmp).read_bytes(), overwrite=overwrite)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return out
