"""Figures of trajectory-optimised references: a reference against its limits (notebook 01), each robot's
reference against its own limits (notebook 08), ours beside the paper's lab's (notebook 01).

Split from :mod:`jumpilc_core.viz`, whose style (:data:`~jumpilc_core.viz.STYLE`) and figure helpers
they use. Units as there: time s, lengths cm, angles deg, forces N, torques N*m, voltages V.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..model import robot
from .style import JOINT_LABELS, STYLE, figure, limit_lines, save_figure, style

PHASE_NAMES = ("all-leg stance", "rear-leg stance", "flight")


def _phase_spans(ax, t_dc: float, t_c: float, t_end: float) -> None:
    for (a, b), col in zip(((0.0, t_dc), (t_dc, t_c), (t_c, t_end)), STYLE.phase[:3]):
        ax.axvspan(a, b, color=col, alpha=0.12, lw=0, zorder=0)


def _phase_legend(fig) -> None:
    """A figure legend for the phase shading of :func:`_phase_spans`."""
    import matplotlib.patches

    fig.legend([matplotlib.patches.Patch(color=c, alpha=0.25) for c in STYLE.phase[:3]], list(PHASE_NAMES),
               loc="outside lower center", ncol=3, fontsize=7, title="shading: scheduled phase", title_fontsize=7)


def plot_reference(ref, path_png: str | Path, params: robot.RobotParams | None = None, pdf: bool = True) -> Path:
    """A TO reference: body (cm, deg), joints (deg), forces (N), torques (N*m) and voltages (V) against limits."""
    p = params or robot.RobotParams.default()
    t, tt = ref.t, ref.t[:-1]
    t_dc, t_c = ref.n_dc * ref.dt, (ref.n_dc + ref.n_sc) * ref.dt
    tau_motor, volt = ref.motor_torque_voltage(p)
    with style():
        fig, ax = figure(2, 3, size=(12.0, 6.0), sharex=True)
        for a in ax.ravel():
            _phase_spans(a, t_dc, t_c, t[-1])
        a = ax[0, 0]
        a.plot(t, 100 * ref.body[:, 0], label="x", color=STYLE.series[0])
        a.plot(t, 100 * ref.body[:, 1], label="z", color=STYLE.series[2])
        a.set_ylabel("trunk CoM (cm)")
        a.legend()
        a = ax[0, 1]
        a.plot(t, np.rad2deg(ref.body[:, 2]), color="#8172b2")
        a.set_ylabel("pitch (deg, nose-down +)")
        a = ax[0, 2]
        for j in range(4):
            a.plot(t, np.rad2deg(ref.joints[:, j]), label=JOINT_LABELS[j], color=STYLE.joint[j])
        a.set_ylabel("joint angle (deg)")
        a.legend(fontsize=6.5)
        a = ax[1, 0]
        for j, lab in enumerate(("front $f_x$", "front $f_z$", "rear $f_x$", "rear $f_z$")):
            a.step(tt, ref.f[:, j], where="post", label=lab, color=STYLE.joint[j])  # front blue, rear orange
        a.set_ylabel("ground force per 2D leg (N)")
        a.legend(fontsize=6.5)
        a = ax[1, 1]
        for j in range(4):
            a.step(tt, tau_motor[:, j], where="post", label=JOINT_LABELS[j], color=STYLE.joint[j])
        for lim in sorted(set(p.torque_limit)):
            limit_lines(a, lim)
        a.set_ylabel("torque per motor (N m)")
        a = ax[1, 2]
        for j in range(4):
            a.step(tt, volt[:, j], where="post", label=JOINT_LABELS[j], color=STYLE.joint[j])
        limit_lines(a, p.battery_voltage)
        a.set_ylabel("motor voltage (V)")
        for a in ax[1]:
            a.set_xlabel("time (s)")
        task = ref.meta.get("task", {})
        fig.suptitle(f"TO reference {ref.meta.get('name', '')}: x = {100 * task.get('x', 0):.0f} cm, "
                     f"z = {100 * (task.get('box_height') or task.get('z') or 0):.0f} cm "
                     "(phases: all-leg, rear-leg, flight)")
        _phase_legend(fig)
        return save_figure(fig, path_png, pdf=pdf)


def plot_robot_references(refs: dict, path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """One TO reference per robot (columns): per-motor torque (N*m) and voltage (V) of the four 2D joints, each
    against that robot's own limits (thigh and calf torque limits, battery voltage; dashed), phases shaded."""
    names = list(refs)
    with style():
        fig, ax = figure(2, len(names), size=(4.2 * len(names), 5.6), sharex=True)
        for c, name in enumerate(names):
            ref = refs[name]
            p = robot.RobotParams.from_dict(ref.meta["robot"])
            tau, volt = ref.motor_torque_voltage(p)
            tt = ref.t[:-1]
            for a in ax[:, c]:
                _phase_spans(a, ref.n_dc * ref.dt, (ref.n_dc + ref.n_sc) * ref.dt, ref.t[-1])
            for j in range(4):
                ax[0, c].step(tt, tau[:, j], where="post", label=JOINT_LABELS[j], color=STYLE.joint[j])
                ax[1, c].step(tt, volt[:, j], where="post", label=JOINT_LABELS[j], color=STYLE.joint[j])
            for kind, ls in (("thigh", "--"), ("calf", ":")):
                lim = p.torque_limit[robot.KIND_INDEX[kind]]
                for sgn in (1, -1):
                    ax[0, c].axhline(sgn * lim, color="k", ls=ls, lw=0.8,
                                     label=f"{kind} limit ±{lim:g} N·m" if sgn > 0 else None)
            limit_lines(ax[1, c], p.battery_voltage)
            ax[0, c].set_title(f"{name}: {robot.load_description(p).total_mass:.1f} kg")
            ax[1, c].set_xlabel("time (s)")
        ax[0, 0].set_ylabel("torque per motor (N m)")
        ax[1, 0].set_ylabel("motor voltage (V); battery dashed")
        ax[0, -1].legend(fontsize=6.5, loc="lower right")
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_reference_pairs(pairs: list[tuple], path_png: str | Path, params: robot.RobotParams | None = None,
                         pdf: bool = True) -> Path:
    """Ours vs the lab's reference per task (columns): trunk CoM height, pitch, rear-leg f_z, and the largest
    per-motor torque and voltage (our motor model) against the limits; time from the start, take-off marked."""
    p = params or robot.RobotParams.default()
    rows = (("trunk CoM z (cm)", lambda r: (r.t, 100 * r.body[:, 1])),
            ("pitch (deg, nose-down +)", lambda r: (r.t, np.rad2deg(r.body[:, 2]))),
            ("rear-leg f_z (N)", lambda r: (r.t[:-1], r.f[:, 3])),
            ("max |torque| per motor (N m)", lambda r: (r.t[:-1], np.abs(r.motor_torque_voltage(p)[0]).max(axis=1))),
            ("max |voltage| per motor (V)", lambda r: (r.t[:-1], np.abs(r.motor_torque_voltage(p)[1]).max(axis=1))))
    with style():
        fig, ax = figure(len(rows), len(pairs), size=(4.0 * len(pairs), 2.0 * len(rows)), sharex="col")
        for c, (task, ours, lab) in enumerate(pairs):
            for r, (label, get) in enumerate(rows):
                a = ax[r, c]
                for name, ref in (("ours", ours), ("lab", lab)):
                    t, y = get(ref)
                    a.plot(t, y, color=STYLE.source[name], lw=1.2,
                           label="ours (TO, CasADi)" if name == "ours" else "lab (DRCL-USC TO, MATLAB)")
                    a.axvline((ref.n_dc + ref.n_sc) * ref.dt, color=STYLE.source[name], ls=":", lw=0.8)
                if r == 3:
                    for lim in sorted(set(p.torque_limit)):
                        a.axhline(lim, color="k", ls="--", lw=0.8)
                if r == 4:
                    a.axhline(p.battery_voltage, color="k", ls="--", lw=0.8)
                if c == 0:
                    a.set_ylabel(label)
                if r == 0:
                    a.set_title(task)
            ax[-1, c].set_xlabel("time from the start (s)")
        ax[0, 0].legend(fontsize=7)
        fig.suptitle("TO references: ours vs the paper's lab's at the same targets (dotted: take-off; dashed: limits)")
        return save_figure(fig, path_png, pdf=pdf)
