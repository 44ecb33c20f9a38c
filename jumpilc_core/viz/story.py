"""Stand-ins for the paper's story figures (Fig. 1, 8, 9, 10 and 11), in the project's style (:data:`jumpilc_core.viz.style.STYLE`).

- :func:`plot_story`: a learning run told by a few of its trials (the first, a middle one and the one
  that reached, else the last): trunk x, z and pitch against time with the target marked, and a
  strobe snapshot of each of those trials under them (Fig. 8, 9, 10 of the paper; Fig. 1 is the
  snapshots of three such runs, :func:`plot_snapshots`).
- :func:`plot_rear_forces`: the rear-leg ground force over trials, commanded (the learner's force
  profile) and measured (the plant's contact force), with the friction cone (Fig. 11).

:func:`run_story`, :func:`run_snapshots` and :func:`run_rear_forces` make them from run folders
(``summary.json``, ``config.json``, ``trials/``), the snapshots by :func:`jumpilc_core.viz.run_strobe`.

Every title says where the data came from ("simulation" or "surrogate (simulation)"); nothing here
computes a result, the figures only read trial logs (SI units; cm, degrees in the plots).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.lines
import numpy as np
from matplotlib.figure import Figure

from ..io import files
from .style import STYLE, figure_legend, save_figure, style
from ..io.trial_log import TrialLog


def story_trials(n: int, reached_at: int | None) -> list[int]:
    """The trials a story shows out of ``n``: the first, a middle one and the reached one (else the last)."""
    last = reached_at if reached_at else n
    return sorted({1, (1 + last) // 2, last} & set(range(1, n + 1)))


def _target_marks(axes, te: float | None, target: tuple[float, float, float], tolerances) -> None:
    """The target at the evaluation instant ``te`` (s): a green star with its tolerance bar, a dashed level line."""
    if te is None:
        return
    for ax, value, tol in zip(axes, target, tolerances):
        ax.axhline(value, color=STYLE.target, ls="--", lw=0.8, zorder=1)
        ax.errorbar([te], [value], yerr=[tol], fmt="*", ms=11, color=STYLE.target, mec="k", mew=0.5,
                    capsize=3, zorder=6)
        ax.axvline(te, color=STYLE.target, ls=":", lw=0.8, zorder=1)


def _trial_label(k: int, row: dict | None, reached_at: int | None, last: int) -> str:
    """Legend text of trial ``k``: its errors (cm, cm, deg) and whether it reached, landed badly or crashed."""
    text = f"trial {k}"
    if k == reached_at:
        text += " (reached)"
    elif k == last and not reached_at:
        text += " (last; not reached)"
    if row:
        text += f": e = ({row['e_x_cm']:+.1f} cm, {row['e_z_cm']:+.1f} cm, {row['e_theta_deg']:+.1f}°)"
        if row.get("bad_landing"):
            text += ", BAD LANDING"
        if row.get("crashed"):
            text += ", crash"
    return text


def plot_story(logs: dict[int, TrialLog], path_png: str | Path, title: str, target: tuple[float, float, float],
               rows: dict[int, dict] | None = None, reached_at: int | None = None,
               snapshots: dict[int, np.ndarray] | None = None, tolerances=(1.0, 2.0, 2.0), t_eval: float | None = None,
               pdf: bool = True) -> Path:
    """A run told by a few trials: trunk x (from the start), z (cm) and pitch (deg) against time, one line per
    trial (light to dark), the target (x, z in m, pitch in rad) starred at the evaluation instant with its
    tolerance (cm, cm, deg); under them the strobe snapshot of each trial (``snapshots`` k -> RGB image).

    ``logs``: trial k -> its log (2 or 3 of them, :func:`story_trials`); ``rows``: trial k -> its summary row
    (e_x_cm, e_z_cm, e_theta_deg, bad_landing, crashed) for the legend; ``reached_at``: the run's reached trial;
    ``t_eval``: the evaluation instant t = N (s; default: the last log's ``n_eval``, which hardware logs lack).
    """
    ks = sorted(logs)
    shades = dict(zip(ks, STYLE.trial_shades(len(ks))))
    goal = (100 * target[0], 100 * target[1], np.rad2deg(target[2]))
    with style():
        fig = Figure(figsize=(11.0, 3.6 + (1.9 if snapshots else 0.0)), layout="constrained")
        top, bottom = fig.subfigures(2, 1, height_ratios=(3.6, 1.9)) if snapshots else (fig, None)
        axes = top.subplots(1, 3, sharex=True)
        for k in ks:
            log = logs[k]
            kw = {"color": shades[k], "lw": 1.5}
            axes[0].plot(log.t, 100 * (log.x - log.x[0]), label=_trial_label(k, (rows or {}).get(k), reached_at, ks[-1]), **kw)
            axes[1].plot(log.t, 100 * log.z, **kw)
            axes[2].plot(log.t, np.rad2deg(log.pitch), **kw)
            for ax in axes:
                if log.takeoff_t is not None:
                    ax.axvline(log.takeoff_t, color=shades[k], ls="--", lw=0.6, zorder=0)
        last = logs[ks[-1]]
        if t_eval is None and last.meta.get("n_eval") is not None and last.meta["n_eval"] < len(last.t):
            t_eval = float(last.t[last.meta["n_eval"]])
        _target_marks(axes, t_eval, goal, tolerances)
        for ax, lab in zip(axes, ("trunk x from the start (cm)", "trunk z (cm)", "pitch (deg, nose-down +)")):
            ax.set_xlabel("time (s)")
            ax.set_ylabel(lab)
        handles, names = axes[0].get_legend_handles_labels()
        handles.append(matplotlib.lines.Line2D([], [], marker="*", ms=10, color=STYLE.target, mec="k", mew=0.5, ls="--", lw=0.8))
        names.append("target at the evaluation instant (bar: tolerance); dashed thin: take-off")
        top.legend(handles, names, loc="outside lower center", ncol=2, fontsize=7)
        top.suptitle(title)
        if snapshots:
            ims = bottom.subplots(1, len(ks))
            for ax, k in zip(np.atleast_1d(ims), ks):
                ax.imshow(snapshots[k])
                ax.set_axis_off()
                ax.set_title(f"trial {k}", fontsize=8, color=shades[k])
        return save_figure(fig, path_png, pdf=pdf)


def plot_snapshots(images: dict[str, np.ndarray], path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """Strobe snapshots side by side (name -> RGB image), e.g. the paper's Fig. 1: three tasks reached."""
    with style():
        h, w = next(iter(images.values())).shape[:2]
        fig = Figure(figsize=(5.0 * len(images), 5.0 * h / w + 0.8), layout="constrained")
        axes = np.atleast_1d(fig.subplots(1, len(images)))
        for ax, (name, image) in zip(axes, images.items()):
            ax.imshow(image)
            ax.set_axis_off()
            ax.set_title(name, fontsize=9)
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_rear_forces(logs: dict[int, TrialLog], path_png: str | Path, title: str, mu: float = 0.6,
                     pdf: bool = True) -> Path:
    """Rear-leg ground force (both rear feet, N) over trials: (a) horizontal, (b) vertical; commanded (the
    learner's profile, dashed) and measured (the plant's contact force, solid) per trial, light to dark;
    the friction cone +-mu f_z of the last trial's command on (a). Time up to the latest take-off + 50 ms."""
    ks = sorted(logs)
    shades = dict(zip(ks, STYLE.trial_shades(len(ks))))
    t_end = max((log.takeoff_t or log.t[-1]) for log in logs.values()) + 0.05
    with style():
        fig = Figure(figsize=(10.0, 3.6), layout="constrained")
        axes = fig.subplots(1, 2, sharex=True)
        for k in ks:
            log = logs[k]
            m = log.t <= t_end
            measured = log.foot_force[:, 2] + log.foot_force[:, 3]  # RR + RL, world frame
            for ax, j in zip(axes, (0, 1)):
                ax.plot(log.t[m], log.u[m, 2 + j], color=shades[k], ls="--", lw=1.2)
                if np.isfinite(measured[m, 2 * j]).all():
                    ax.plot(log.t[m], measured[m, 2 * j], color=shades[k], lw=1.0, label=f"trial {k}" if j == 0 else None)
        last = logs[ks[-1]]
        m = last.t <= t_end
        for sgn in (1, -1):
            axes[0].plot(last.t[m], sgn * mu * last.u[m, 3], color="k", ls=":", lw=0.9,
                         label=rf"friction cone $\pm\mu f_z$ (μ = {mu:g}, trial {ks[-1]}'s command)" if sgn > 0 else None)
        axes[0].set_title("(a) rear legs: horizontal force $f_x$")
        axes[1].set_title("(b) rear legs: vertical force $f_z$")
        for ax in axes:
            ax.set_xlabel("time (s)")
            ax.set_ylabel("force (N)")
            ax.set_xlim(0.0, t_end)
        handles, names = axes[0].get_legend_handles_labels()
        handles += [matplotlib.lines.Line2D([], [], color="0.3", ls="--"), matplotlib.lines.Line2D([], [], color="0.3")]
        names += ["commanded (the learner's force profile)", "measured (contact force)"]
        figure_legend(fig, handles, names, ncol=4, fontsize=7)
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def _summary(folder: str | Path) -> tuple[dict[int, dict], int | None]:
    """A run folder's summary rows by trial and its reached trial (None: not reached)."""
    from . import render

    summary, rows = render.run_summary(folder)
    return rows, summary.get("reached_at_trial")


def run_story(folder: str | Path, path_png: str | Path, title: str, color: str | None = None, poses: int = 6,
              snapshots: bool = True) -> Path:
    """:func:`plot_story` of a run folder: its first, a middle and its reached (else last) trial, with strobes
    of those trials (the robot in ``color``, ``poses`` poses each; needs MuJoCo offscreen rendering)."""
    from . import render
    from .. import experiments, ilc

    folder = Path(folder)
    rows, reached = _summary(folder)
    sched = ilc.Schedule.of(ilc.Start.from_run(folder).command)
    ks = story_trials(len(rows), reached)
    logs = {k: render.run_log(folder, k) for k in ks}
    x, z = experiments.target_point(folder)
    pitch = float(files.read_json(folder / "config.json")["target"].get("pitch", 0.0))
    snaps = {k: render.run_strobe(folder, k, poses=poses, width=600, height=260, color=color) for k in ks} if snapshots else None
    return plot_story(logs, path_png, title, (x, z, pitch), rows, reached, snaps, t_eval=sched.n * sched.dt)


def run_snapshots(folders: dict[str, str | Path], path_png: str | Path, title: str, color: str | None = None,
                  poses: int = 7) -> Path:
    """:func:`plot_snapshots` of the reached (else last) trial of each run folder (name -> folder); the panel
    titles say which trial and whether it reached."""
    from . import render

    images = {}
    for name, folder in folders.items():
        rows, reached = _summary(folder)
        k = reached or max(rows)
        images[f"{name}: trial {k}" + (" (reached)" if reached else " (not reached)")] = render.run_strobe(
            folder, k, poses=poses, color=color)
    return plot_snapshots(images, path_png, title)


def run_rear_forces(folder: str | Path, path_png: str | Path, title: str) -> Path:
    """:func:`plot_rear_forces` of every trial of a run folder, with the learner's friction coefficient."""
    from . import render

    cfg = files.read_json(Path(folder) / "config.json")
    logs = {k: render.run_log(folder, k) for k in render.run_trials(folder)}
    return plot_rear_forces(logs, path_png, title, mu=float(cfg["ilc"]["mu"]))
