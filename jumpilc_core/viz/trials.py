"""Figures of one trial (trunk, pitch, torques, forces against the limits) and of motion-capture takes."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.lines
import numpy as np

from .. import control
from ..model import robot
from ..io.mocap import pitch_from_quat
from ..io.trial_log import BAD_LANDING_PITCH, TrialLog
from .style import STYLE, _runs, figure, figure_legend, save_figure, style


def _torque_limit(log: TrialLog) -> float:
    """The largest motor torque limit (N*m) recorded in the log's plant config, else the A1's."""
    lim = log.meta.get("plant_config", {}).get("robot", {}).get("torque_limit")
    return float(max(np.atleast_1d(lim))) if lim is not None else robot.RobotParams.default().max_torque_limit


def _decorate_time(ax, log: TrialLog, legend_handles: dict | None = None) -> None:
    """Shade the controller phases and mark take-off / touch-down on a time axis."""
    t = log.t
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    for ph, a, b in _runs(log.phase):
        if 0 <= ph < len(control.PHASES):
            h = ax.axvspan(t[a], t[b - 1] + dt, color=STYLE.phase[ph], alpha=0.16, lw=0, zorder=0)
            if legend_handles is not None:
                legend_handles.setdefault(f"phase: {control.PHASES[ph]}", h)
    for name, value, ls in (("take-off", log.takeoff_t, "--"), ("touch-down", log.touchdown_t, ":")):
        if value is not None:
            h = ax.axvline(value, color="k", ls=ls, lw=1.0, zorder=1)
            if legend_handles is not None:
                legend_handles.setdefault(f"{name} ({value:.3f} s)", h)
    if len(t):
        ax.set_xlim(t[0], t[-1] + dt)


def plot_trial(log: TrialLog, path_png: Path, title: str | None = None, pdf: bool = True) -> Path:
    """Plot one trial (CoM cm, pitch deg, torques N*m, foot forces N vs time s) to ``path_png`` (+ ``.pdf``)."""
    head = _trial_heading(log, title)
    with style():
        fig, ax = figure(2, 2, size=(11.0, 7.2), sharex=True)
        handles: dict = {}
        for a in ax.ravel():
            _decorate_time(a, log, handles)
        _trial_com_panel(ax[0, 0], log)
        _trial_pitch_panel(ax[0, 1], log)
        _trial_torque_panel(ax[1, 0], log)
        _trial_force_panel(ax[1, 1], log)
        summary = _trial_summary(log)
        fig.suptitle(head + ("\n" + ", ".join(summary) if summary else ""), fontsize=11)
        fig.legend(list(handles.values()), list(handles.keys()), loc="outside lower center",
                   ncol=min(len(handles), 6), fontsize=8, frameon=False)
        return save_figure(fig, path_png, pdf)


def _trial_heading(log: TrialLog, title: str | None) -> str:
    """Figure title of a trial, tagged with its source (simulation, hardware, ...) unless the title says it."""
    source = log.meta.get("source")
    head = title or f"Trial '{log.meta.get('command', 'jump')}'"
    if source == "simulation" and "simulation" not in head.lower():
        head += " (simulation)"
    elif source and source != "simulation" and str(source).lower() not in head.lower():
        head += f" ({source})"
    return head


def _trial_com_panel(a, log: TrialLog) -> None:
    """(a) trunk CoM position, cm."""
    t = log.t
    a.plot(t, log.x * 100, color="#2a6f97", label="x (forward)")
    a.plot(t, log.z * 100, color="#c1121f", label="z (up)")
    a.set_ylabel("trunk CoM position [cm]")
    a.set_title("(a) trunk centre of mass")
    a.legend(loc="upper left")


def _trial_pitch_panel(a, log: TrialLog) -> None:
    """(b) trunk pitch, deg, with the bad-landing bounds."""
    t = log.t
    a.plot(t, np.rad2deg(log.pitch), color="#5a189a", label="pitch")
    lim = np.rad2deg(BAD_LANDING_PITCH)
    for s in (1, -1):
        a.axhline(s * lim, color=STYLE.limit, ls="--", lw=1.0,
                  label=f"bad landing |pitch| > {lim:.0f}°" if s > 0 else None)
    span = max(float(np.abs(np.rad2deg(log.pitch)).max(initial=0.0)) * 1.25, lim * 1.15)
    a.set_ylim(-span, span)
    a.set_ylabel("trunk pitch [deg] (+ nose down)")
    a.set_title("(b) pitch")
    a.legend(loc="lower left")


def _trial_torque_panel(a, log: TrialLog) -> None:
    """(c) applied torques of the thigh and calf of FR and RR, N*m, with the motor limit."""
    t = log.t
    for leg in ("FR", "RR"):
        for kind, ls in (("thigh", "-"), ("calf", "-.")):
            j = robot.JOINT_NAMES.index(f"{leg}_{kind}_joint")
            a.plot(t, log.tau_applied[:, j], color=STYLE.leg[leg], ls=ls, label=f"{leg} {kind}")
    tl = _torque_limit(log)
    for s in (1, -1):
        a.axhline(s * tl, color=STYLE.limit, ls="--", lw=1.0, label=f"±{tl:g} N·m limit" if s > 0 else None)
    a.set_ylim(-1.65 * tl, 1.3 * tl)  # room for a one-row legend under the lower limit
    a.set_ylabel("applied joint torque [N·m]")
    a.set_xlabel("time [s]")
    a.set_title("(c) applied torques (after motor limits), thigh and calf of FR and RR")
    a.legend(loc="lower center", ncol=5, columnspacing=1.0, handlelength=1.8)


def _trial_force_panel(a, log: TrialLog) -> None:
    """(d) foot normal forces and the commanded profile, per foot, N."""
    t = log.t
    fz = log.foot_force[:, :, 2]
    for i, leg in enumerate(robot.LEGS):
        a.plot(t, fz[:, i], color=STYLE.leg[leg], lw=1.0, label=f"{leg} measured")
    a.plot(t, log.u[:, 1] / 2, color=STYLE.leg["FR"], ls="--", lw=1.4, label="front cmd u_z/2")
    a.plot(t, log.u[:, 3] / 2, color=STYLE.leg["RR"], ls="--", lw=1.4, label="rear cmd u_z/2")
    # scale to the push-off forces; a short landing impact far above them is clipped and annotated
    cmd_peak = float((log.u[:, [1, 3]] / 2).max(initial=0.0))
    ref = max(cmd_peak, float(np.quantile(fz, 0.95)) if fz.size else 0.0, 1.0)
    peak = float(fz.max(initial=0.0))
    top = max(peak * 1.05 if peak <= 3.0 * ref else 3.0 * ref, ref)  # ref >= 1 N: a log without forces has a range
    if log.meta.get("foot_forces_available") is False:
        a.text(0.5, 0.5, "no foot forces in the robot log", transform=a.transAxes, ha="center", va="center",
               fontsize=9, color="0.4")
    a.set_ylim(min(0.0, float(fz.min(initial=0.0))) - 0.02 * top, top * 1.1)
    if peak > top:
        k, leg = np.unravel_index(int(np.argmax(fz)), fz.shape)
        a.annotate(f"peak {peak:.0f} N ({robot.LEGS[leg]}, {t[k]:.3f} s), clipped",
                   xy=(t[k], top * 1.1), xytext=(-10, -12), textcoords="offset points", ha="right", fontsize=7.5,
                   bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85},
                   arrowprops={"arrowstyle": "-|>", "lw": 0.8, "color": "0.3"})
    a.set_ylabel("foot normal force [N]")
    a.set_xlabel("time [s]")
    a.set_title("(d) ground normal force per foot")
    a.legend(loc="center right", ncol=2)


def _trial_summary(log: TrialLog) -> list[str]:
    """Second title line of a trial: flight time, distance, landing pitch, bad landing or crash."""
    summary = []
    if log.takeoff_t is not None and log.touchdown_t is not None:
        summary.append(f"flight {1000 * (log.touchdown_t - log.takeoff_t):.0f} ms")
    if len(log.t):
        summary.append(f"Δx {100 * (log.x[-1] - log.x[0]):.1f} cm")
    lp = log.meta.get("landing_pitch")
    if lp is not None:
        summary.append(f"landing pitch {np.rad2deg(lp):.1f}°")
    if log.bad_landing:
        summary.append("BAD LANDING")
    if log.crashed:
        summary.append("CRASH")
    return summary


def plot_takes(takes: dict, path_png: str | Path, pdf: bool = True) -> Path:
    """Motive takes (name -> :class:`jumpilc_core.io.mocap.MocapTake`): position (cm) and pitch (deg) over time.

    Positions are in our frame (x forward, z up) relative to the first valid frame; dropped frames
    (occlusions) are marked with red ticks. One legend for all panels, under them (it no longer covers data).
    """
    with style():
        fig, axes = figure(len(takes), 2, size=(8.0, 2.4 * max(len(takes), 1)))
        for row, (name, tk) in enumerate(takes.items()):
            t = tk.t - tk.t[0]
            first = int(np.flatnonzero(~tk.dropped)[0])
            ax_p, ax_r = axes[row]
            for i, (lab, col) in enumerate((("x", "#4c72b0"), ("y", "#55a868"), ("z", "#dd8452"))):
                ax_p.plot(t, 100 * (tk.pos[:, i] - tk.pos[first, i]), color=col, label=lab)
            ax_r.plot(t, np.rad2deg(pitch_from_quat(tk.quat)), color="#8172b2")
            for ax in (ax_p, ax_r):
                for td in t[tk.dropped]:
                    ax.axvline(td, color=STYLE.limit, lw=0.8, alpha=0.7)
                ax.set_xlabel("time (s)")
            ax_p.set_ylabel("position (cm)")
            ax_r.set_ylabel("pitch (deg)")
            ax_p.set_title(f"{name}: {len(tk)} frames, {int(tk.dropped.sum())} dropped", fontsize=8)
        if takes:
            handles, names = axes[0, 0].get_legend_handles_labels()
            handles.append(matplotlib.lines.Line2D([], [], color=STYLE.limit, lw=0.8))
            names.append("dropped frame")
            figure_legend(fig, handles, names, ncol=4, fontsize=7)
        return save_figure(fig, path_png, pdf=pdf)


