"""Diagnostic figures: the motors' saturation census and what the learner asked against what the trial did."""

from __future__ import annotations

from pathlib import Path

from matplotlib.ticker import MaxNLocator

from .style import figure, save_figure, style


def plot_saturation(runs: dict[str, list[dict]], path_png: str | Path, title: str, kind: str = "rear calf",
                    pdf: bool = True) -> Path:
    """Runs' clipping over trials (:func:`jumpilc_core.analysis.saturation.run_census` rows, run name -> rows): the mean torque
    ``kind``'s motors fell short of the command over the rear-only push (N*m) and the share the learner flags (%)."""
    with style():
        fig, axes = figure(1, 2, size=(9.0, 3.2))
        for name, rows in runs.items():
            k = [r["k"] for r in rows]
            cells = [r[f"rear-only {kind}"] for r in rows]
            line, = axes[0, 0].plot(k, [c["excess_nm"] for c in cells], marker="o", ms=3, label=name)
            axes[0, 1].plot(k, [100 * c["clipped"] for c in cells], marker="o", ms=3, color=line.get_color())
        axes[0, 0].set_ylabel("torque short, push mean (N·m)")
        axes[0, 1].set_ylabel("push flagged clipped (%)")
        for ax in axes[0]:
            ax.set_xlabel("trial")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        axes[0, 1].set_ylim(-5, 105)
        fig.suptitle(f"{title}: {kind} motors, commanded against given torque", fontsize=9)
        if runs:
            fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=7)
        return save_figure(fig, path_png, pdf=pdf)


def plot_response(misses: list[dict], path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """The plant's answer to the learner in the runs that miss a goal (:func:`jumpilc_core.analysis.response.table_misses`):
    per component (x, z, pitch), each update's asked move against the move the next trial measured, in tolerance
    units on symmetric-log axes (linear within one tolerance); the dashed line is the SRB model's prediction
    (answered = asked), the shaded band the tolerance."""
    from ..analysis import response

    with style():
        fig, axes = figure(1, 3, size=(10.5, 3.4))
        for m in misses:
            mv = m["moves"]
            if not mv:
                continue
            tol = [m["stall"]["components"][c]["tolerance"] for c in response.COMPONENTS] if m["stall"]["components"] \
                else [1.0, 1.0, 1.0]
            label = f"{m['task']}, {m['start']} ({m['plant']})"
            color = None
            for i, ax in enumerate(axes[0]):
                a = [v["asked"][i] / tol[i] for v in mv]
                b = [v["answered"][i] / tol[i] for v in mv]
                pts, = ax.plot(a, b, marker="o", ms=3, ls="none", alpha=0.8, color=color, label=label)
                color = pts.get_color()
        for ax, c in zip(axes[0], response.COMPONENTS):
            ax.set_xscale("symlog", linthresh=1.0)
            ax.set_yscale("symlog", linthresh=1.0)
            lo, hi = ax.get_xlim()
            ax.plot([lo, hi], [lo, hi], ls="--", lw=0.8, color="0.4")
            ax.axhspan(-1, 1, color="0.9", zorder=0)
            ax.axhline(0, lw=0.5, color="0.6")
            ax.axvline(0, lw=0.5, color="0.6")
            ax.set_xlabel(f"{c}: move asked (tolerances)")
            ax.set_ylabel(f"{c}: move measured (tolerances)")
        fig.suptitle(f"{title}: what the learner asked for and what the next trial did", fontsize=9)
        if any(m["moves"] for m in misses):
            fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=7)
        else:
            axes[0, 1].text(0.5, 0.6, "no run misses its goal" if not misses else "no update to show",
                            transform=axes[0, 1].transAxes, ha="center", fontsize=9)
        return save_figure(fig, path_png, pdf=pdf)
