"""The paper's two framework diagrams drawn by code: Fig. 2 (practising a simple task: the learning loop) and Fig. 3
(from a simple task to harder ones), as this repository implements them (the modules named in each box).

Boxes and arrows only; the text is measured by the legibility check like every saved figure.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from .style import STYLE, figure, save_figure, style


def _box(ax, xy: tuple[float, float], text: str, color: str, w: float = 0.22, h: float = 0.16) -> tuple:
    """A rounded box centred at ``xy`` (axes fraction) with ``text``; its (x, y, w, h)."""
    x, y = xy[0] - w / 2, xy[1] - h / 2
    ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.01,rounding_size=0.02", fc=color, ec="0.3",
                                lw=1.0, alpha=0.9, transform=ax.transAxes))
    ax.text(*xy, text, ha="center", va="center", fontsize=8, transform=ax.transAxes, wrap=False)
    return x, y, w, h


def _arrow(ax, a: tuple[float, float], b: tuple[float, float], text: str = "", rad: float = 0.0,
           offset: tuple[float, float] = (0.0, 0.03)) -> None:
    ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=12, lw=1.1, color="0.25",
                                 connectionstyle=f"arc3,rad={rad}", transform=ax.transAxes))
    if text:
        ax.text((a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1], text, ha="center", va="bottom",
                fontsize=7, color="0.2", transform=ax.transAxes)


def plot_framework(path_png: str | Path, pdf: bool = True) -> Path:
    """Fig. 2 stand-in: one task practised trial by trial (TO reference, trial, error at t = N, QP update)."""
    light = {"to": "#e8eef8", "plant": "#fdebd3", "learn": "#e3f1e6", "check": "#f3e6f3"}
    with style():
        fig, ax = figure(1, 1, size=(9.0, 3.9))
        ax = ax[0, 0]
        ax.set_axis_off()
        _box(ax, (0.12, 0.72), "TO reference\n(CasADi, full-body 2D;\njumpilc_core.to)", light["to"])
        _box(ax, (0.45, 0.72), "trial k on the plant\n(MuJoCo; or the surrogate,\nthrough MoCap files)", light["plant"])
        _box(ax, (0.80, 0.72), "trial log: body at t = N,\nforces, joints\n(error E_k vs the target)", light["plant"])
        _box(ax, (0.80, 0.24), "SRB error model from\nthe log (jumpilc_core.ilc)", light["learn"])
        _box(ax, (0.45, 0.24), "QP: force change Δu\nstage I / II / III windows,\ncone, torque, voltage", light["learn"])
        _box(ax, (0.12, 0.24), "independent check of\nevery constraint family\n(ilc.check)", light["check"])
        _arrow(ax, (0.245, 0.72), (0.325, 0.72), "command")
        _arrow(ax, (0.575, 0.72), (0.675, 0.72), "log")
        _arrow(ax, (0.80, 0.625), (0.80, 0.335), "")
        ax.text(0.815, 0.48, "not within\ntolerance", fontsize=7, color="0.2", va="center", transform=ax.transAxes)
        _arrow(ax, (0.675, 0.24), (0.575, 0.24), "linearised")
        _arrow(ax, (0.325, 0.24), (0.245, 0.24), "solution")
        _arrow(ax, (0.14, 0.335), (0.36, 0.625), "", rad=-0.15)
        ax.text(0.17, 0.47, "next command = this one + Δu\n(refused if a check fails)", fontsize=7, color="0.2",
                transform=ax.transAxes)
        ax.text(0.99, 0.97, "reached: |e_x| ≤ 1 cm, |e_z| ≤ 2 cm, |e_θ| ≤ 2° → the skill", ha="right", va="top",
                fontsize=7.5, color=STYLE.target, transform=ax.transAxes)
        fig.suptitle("Fig. 2 stand-in: practising a simple task (the loop this repository runs; simulation)")
        return save_figure(fig, path_png, pdf=pdf)


def plot_simple_to_complex(path_png: str | Path, pdf: bool = True) -> Path:
    """Fig. 3 stand-in: a learned simple jump reused for harder goals (the paper's transfer and ours)."""
    with style():
        fig, ax = figure(1, 1, size=(9.0, 3.6))
        ax = ax[0, 0]
        ax.set_axis_off()
        _box(ax, (0.12, 0.55), "simple jump learned\n(forward 40 or 60 cm;\nFig. 2's loop)", "#e3f1e6", h=0.22)
        _box(ax, (0.45, 0.80), "the paper's transfer:\nthe skill's own command\nfor the new goal", "#eeeeee", h=0.22)
        _box(ax, (0.45, 0.30), "ours (ILCConfig.transfer):\nthe skill's correction on\nthe new target's TO reference",
             "#e8eef8", h=0.22)
        _box(ax, (0.80, 0.55), "new goal learned in a\nfew trials (Fig. 2's loop,\nStage III only)", "#fdebd3", h=0.22)
        _arrow(ax, (0.245, 0.60), (0.325, 0.76))
        _arrow(ax, (0.245, 0.50), (0.325, 0.34))
        _arrow(ax, (0.575, 0.76), (0.675, 0.60))
        _arrow(ax, (0.575, 0.34), (0.675, 0.50))
        ax.text(0.80, 0.18, "farther, onto a box, with a payload:\nTable II, trials from scratch vs from the simple jump",
                ha="center", va="top", fontsize=7, color="0.2", transform=ax.transAxes)
        fig.suptitle("Fig. 3 stand-in: from a simple task to harder ones (simulation)")
        return save_figure(fig, path_png, pdf=pdf)
