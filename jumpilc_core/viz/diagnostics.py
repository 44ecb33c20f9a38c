"""Diagnostic figures: the motors' saturation census and what the learner asked against what the trial did."""

from __future__ import annotations

from pathlib import Path

import matplotlib.lines
from matplotlib.ticker import MaxNLocator

from .style import STYLE, figure, figure_legend, save_figure, style


def plot_saturation(runs: dict[str, list[dict]], path_png: str | Path, title: str, kind: str = "rear calf",
                    pdf: bool = True) -> Path:
    """Runs' clipping over trials (:func:`jumpilc_core.analysis.saturation.run_census` rows, run name -> rows): the mean torque
    ``kind``'s motors fell short of the command over the rear-only push (N*m) and the share the learner flags (%)."""
    with style():
        fig, axes = figure(1, 2, size=(9.0, 3.2))
        for i, (name, rows) in enumerate(runs.items()):
            k = [r["k"] for r in rows]
            cells = [r[f"rear-only {kind}"] for r in rows]
            col = STYLE.task[i % len(STYLE.task)]
            axes[0, 0].plot(k, [c["excess_nm"] for c in cells], marker="o", ms=3, label=name, color=col)
            axes[0, 1].plot(k, [100 * c["clipped"] for c in cells], marker="o", ms=3, color=col)
        axes[0, 0].set_ylabel("torque short, push mean (N·m)")
        axes[0, 1].set_ylabel("push flagged clipped (%)")
        for ax in axes[0]:
            ax.set_xlabel("trial")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        axes[0, 1].set_ylim(-5, 105)
        fig.suptitle(f"{title}: {kind} motors, commanded against given torque", fontsize=9)
        if runs:
            figure_legend(fig, *axes[0, 0].get_legend_handles_labels(), ncol=2, fontsize=7)
        return save_figure(fig, path_png, pdf=pdf)


def plot_response(misses: list[dict], path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """The plant's answer to the learner in the runs that miss a goal (:func:`jumpilc_core.analysis.response.table_misses`):
    per component (x and z in cm, pitch in degrees), each update's asked move of the body at N against the move the
    next trial measured, on symmetric-log axes (linear within the component's tolerance, 1 cm / 2 cm / 2 deg by
    default); the dashed line is the SRB model's prediction (measured = asked), the shaded band the tolerance. With
    nothing to show (no run misses a goal, or none has an update), one panel says so instead of three empty ones."""
    from matplotlib.ticker import FuncFormatter, NullFormatter, SymmetricalLogLocator

    from ..analysis import response

    shown = [m for m in misses if m["moves"]]
    if not shown:
        with style():
            fig, ax = figure(1, 1, size=(6.0, 1.8))
            ax = ax[0, 0]
            ax.set_axis_off()
            ax.text(0.5, 0.5, "no Table II run misses its goal here: nothing to diagnose" if not misses else
                    "the runs that miss a goal have no learning update to show", ha="center", va="center",
                    transform=ax.transAxes, fontsize=10)
            fig.suptitle(title, fontsize=9)
            return save_figure(fig, path_png, pdf=pdf)
    units = ("cm", "cm", "deg")
    tol = next(([m["stall"]["components"][c]["tolerance"] for c in response.COMPONENTS] for m in shown
                if m["stall"]["components"]), [1.0, 2.0, 2.0])
    with style():
        fig, axes = figure(1, 3, size=(10.5, 3.8))
        for j, m in enumerate(shown):
            label = f"{m['task']}, {m['start']} ({m['plant']})"
            color = STYLE.task[j % len(STYLE.task)]
            for i, ax in enumerate(axes[0]):
                a = [v["asked"][i] for v in m["moves"]]
                b = [v["answered"][i] for v in m["moves"]]
                ax.plot(a, b, marker="o", ms=3, ls="none", alpha=0.8, color=color, label=label)
        plain = FuncFormatter(lambda v, _: f"{v:.3g}")
        for ax, c, t, u in zip(axes[0], response.COMPONENTS, tol, units):
            for axis, setter, lim, get in ((ax.xaxis, ax.set_xscale, ax.set_xlim, ax.get_xlim),
                                           (ax.yaxis, ax.set_yscale, ax.set_ylim, ax.get_ylim)):
                setter("symlog", linthresh=t)
                lo, hi = get()
                lim(min(lo, -3 * t), max(hi, 3 * t))  # at least the tolerance band and a little: ticks 0, ±decades
                axis.set_major_locator(SymmetricalLogLocator(linthresh=t, base=10))
                axis.set_major_formatter(plain)
                axis.set_minor_formatter(NullFormatter())
            lo, hi = ax.get_xlim()
            ax.plot([lo, hi], [lo, hi], ls="--", lw=0.8, color="0.4")
            ax.axhspan(-t, t, color=STYLE.band, alpha=0.15, lw=0, zorder=0)
            ax.axhline(0, lw=0.5, color="0.6")
            ax.axvline(0, lw=0.5, color="0.6")
            ax.set_xlabel(f"{c}: move asked ({u})")
            ax.set_ylabel(f"{c}: move measured ({u})")
        fig.suptitle(f"{title}: what the learner asked for and what the next trial did\n(symmetric-log axes, linear "
                     f"within the tolerance, shaded: {tol[0]:g} cm, {tol[1]:g} cm, {tol[2]:g}°; dashed: as the learner's "
                     "model predicts)", fontsize=9)
        handles = [matplotlib.lines.Line2D([], [], marker="o", ms=3, ls="none", color=STYLE.task[j % len(STYLE.task)])
                   for j in range(len(shown))]
        figure_legend(fig, handles, [f"{m['task']}, {m['start']} ({m['plant']})" for m in shown], ncol=2, fontsize=7)
        return save_figure(fig, path_png, pdf=pdf)
