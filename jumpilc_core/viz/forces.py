"""Forces and motors over trials: the friction cone, the rear motors' torque and voltage, the torque-speed plane."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..model import robot
from ..io.trial_log import TrialLog
from .style import STYLE, _legend_title_save, figure, limit_lines, save_figure, style
from .trials import _decorate_time


def plot_grf(log: TrialLog, path_png: str | Path, title: str, mu: float = 0.6, pdf: bool = True) -> Path:
    """Ground reaction force per 2D leg over the contact phases, with the friction cone bound mu f_z."""
    with style():
        fig, axes = figure(1, 2, size=(10.0, 3.2), sharex=True)
        f = log.foot_force
        pair = {"front": f[:, 0] + f[:, 1], "rear": f[:, 2] + f[:, 3]}
        t_end = log.takeoff_t or log.t[-1]
        m = log.t <= t_end + 0.02
        for ax, (name, fp) in zip(axes[0], pair.items()):
            _decorate_time(ax, log)
            ax.plot(log.t[m], fp[m, 2], label="$f_z$")
            ax.plot(log.t[m], fp[m, 0], label="$f_x$")
            ax.plot(log.t[m], mu * fp[m, 2], "k--", lw=0.8, label=r"$\pm\mu f_z$")
            ax.plot(log.t[m], -mu * fp[m, 2], "k--", lw=0.8)
            ax.set_xlim(0, t_end + 0.02)
            ax.set_title(f"{name} legs (measured, simulation)")
            ax.set_xlabel("time (s)")
            ax.set_ylabel("force (N)")
        axes[0, 0].legend()
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_rear_motor_over_trials(logs: dict, path_png: str | Path, title: str,
                                params: robot.RobotParams | None = None, pdf: bool = True) -> Path:
    """Torque (N*m) and voltage (V) of the rear thigh and calf motors (RR) over trials, against their limits."""
    p = params or robot.RobotParams.default()
    with style():
        fig, axes = figure(2, 2, size=(10.0, 5.2), sharex=True)
        shades = STYLE.trial_shades(len(logs))
        for i, (lab, log) in enumerate(logs.items()):
            col = shades[i]
            m = log.t <= (log.takeoff_t or log.t[-1]) + 0.05
            for c, j in enumerate((7, 8)):  # RR thigh, RR calf
                axes[0, c].plot(log.t[m], log.tau_applied[m, j], color=col, label=lab)
                axes[1, c].plot(log.t[m], log.voltage[m, j], color=col)
        for c, name in enumerate(("rear thigh", "rear calf")):
            limit_lines(axes[0, c], p.torque_limit[1 + c])
            limit_lines(axes[1, c], p.battery_voltage)
            axes[0, c].set_title(name)
            axes[0, c].set_ylabel("torque (N m)")
            axes[1, c].set_ylabel("voltage (V)")
            axes[1, c].set_xlabel("time (s)")
        return _legend_title_save(fig, axes[0, 0], title, path_png, pdf)


def plot_torque_speed(logs: dict, path_png: str | Path, title: str, motors=((8, "rear calf"), (7, "rear thigh")),
                      params: robot.RobotParams | None = None, pdf: bool = True) -> Path:
    """Each trial's stance path in the motor's torque-speed plane (applied torque, solid; commanded, dotted) against
    the motor model's envelope: the torque limit and the battery band (+-V - sigma qd) / rho (``robot.RobotParams``).

    Where a late-stance path runs along the band, more commanded torque (the dotted lines above it) cannot
    reach the joint: the joint is faster, so weaker (``studies/power_limit.py``).
    """
    p = params or robot.RobotParams.default()
    with style():
        fig, axes = figure(1, len(motors), size=(5.0 * len(motors), 4.4))
        shades = STYLE.trial_shades(len(logs))
        for ax, (m, name) in zip(axes[0], motors):
            kind = m % 3
            lim, rho, sig = p.torque_limit[kind], p.rho_kind[kind], p.sigma_kind[kind]
            qd = np.linspace(-5.0, 1.05 * p.battery_voltage / sig, 200)
            hi = np.minimum(lim, (p.battery_voltage - sig * qd) / rho)
            lo = np.maximum(-lim, (-p.battery_voltage - sig * qd) / rho)
            ax.fill_between(qd, hi, 1.3 * lim, color="0.85", lw=0)
            ax.fill_between(qd, -1.3 * lim, lo, color="0.85", lw=0)
            ax.plot(qd, hi, color=STYLE.limit, lw=1.0, label="torque limit and battery band")
            ax.plot(qd, lo, color=STYLE.limit, lw=1.0)
            for i, (lab, log) in enumerate(logs.items()):
                stance = log.t <= (log.takeoff_t or log.t[-1])
                ax.plot(log.qd[stance, m], log.tau_applied[stance, m], color=shades[i], lw=1.2, label=lab)
                ax.plot(log.qd[stance, m], log.tau_cmd[stance, m], color=shades[i], lw=0.8, ls=":")
            ax.set_ylim(-1.3 * lim, 1.3 * lim)
            ax.set_xlim(qd[0], qd[-1])
            ax.set_xlabel("joint speed (rad/s)")
            ax.set_ylabel("torque (N m): applied solid, commanded dotted")
            ax.set_title(name)
        return _legend_title_save(fig, axes[0, 0], title, path_png, pdf)


