"""``jumpilc video``: trials of a run folder as an MP4 (MuJoCo offscreen rendering, H.264)."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from .args import COUNT
from .output import print_json, rnd


def trial_list(text: str) -> list[int | str]:
    """argparse type: a comma list of trial numbers (>= 1), 'first' and 'last', e.g. '1,last'."""
    items = [s.strip().lower() for s in text.split(",")]
    out: list[int | str] = []
    for item in items:
        if item in ("first", "last"):
            out.append(item)
        elif re.fullmatch(r"\d+", item) and int(item) >= 1:
            out.append(int(item))
        else:
            raise argparse.ArgumentTypeError(f"{item!r} in {text!r}: trials are numbers >= 1, 'first' or 'last', "
                                             "separated by commas (e.g. 1,last)")
    return out


def even_pixels(text: str) -> int:
    """argparse type: an even number of pixels, 16 to 3840 (H.264 in yuv420p needs even sizes)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not (16 <= value <= 3840 and value % 2 == 0):
        raise argparse.ArgumentTypeError(f"must be an even number of pixels from 16 to 3840, got {text!r}")
    return value


def build_video(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc video``."""
    p.add_argument("run", type=Path, metavar="RUN",
                   help="a run folder (jumpilc learn / mpc / the experiments, or a hardware run played by the "
                        "surrogate): config.json and trials/trial_NNN.npz")
    p.add_argument("--trials", type=trial_list, default=trial_list("1,last"), metavar="LIST",
                   help="the trials to show, in order: numbers, first and last, comma separated (default: 1,last)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.mp4", help="the video file to write (MP4)")
    p.add_argument("--fps", type=COUNT, default=30, help="frames per second, real time (default: %(default)s)")
    p.add_argument("--width", type=even_pixels, default=480, help="frame width, pixels (default: %(default)s)")
    p.add_argument("--height", type=even_pixels, default=270, help="frame height, pixels (default: %(default)s)")
    p.add_argument("--overwrite", action="store_true", help="replace FILE.mp4 if it exists (default: an error)")


def run_video(args: argparse.Namespace) -> int:
    """Render the trials (the robot replayed from its logs, side view) and print the video's facts as JSON."""
    if not args.run.is_dir():
        raise FileNotFoundError(f"{args.run}: no such run folder")
    if args.out.exists() and not args.overwrite:
        raise FileExistsError(f"{args.out} exists (pass --overwrite to replace it)")
    from .. import offscreen

    offscreen.use_osmesa_if_headless()  # headless: offscreen rendering without a display
    # (without a GL backend the rendering stops with offscreen.MESSAGE, after the arguments are checked)
    import imageio_ffmpeg

    from ..viz import render, video

    path = video.write_run_video(args.run, args.trials, args.out, args.fps, args.width, args.height,
                                 overwrite=args.overwrite)
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    print_json({"path": str(path), "bytes": path.stat().st_size, "frames": frames, "duration_s": rnd(seconds),
                "fps": args.fps, "width": args.width, "height": args.height,
                "trials": video.resolve_trials(args.trials, render.run_trials(args.run), args.run),
                "source": render.run_plant(args.run)[1]})
    return 0
