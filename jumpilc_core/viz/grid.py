"""Trials-to-target grids as heat maps: the generalisation map (``jumpilc sweep``, notebook 07) and the tuning
study (notebook 00)."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.lines
import numpy as np

from .style import STYLE, figure, figure_legend, save_figure, style

NOT_REACHED = "#d9d9d9"
"""A map cell whose run did not reach the target within the cap (light grey, ×)."""
QP_FAILED = "#5a5a5a"
"""A map cell whose learner's update failed (dark grey, "QP"): not the same as not reached."""


def ground_label(name: str) -> str:
    """A sweep's ground as a reader reads it: "hard" -> "hard ground", "K5000_D1000" -> "ground 5000 N/m,
    1000 N·s/m" (stiffness, damping; the paper's hard ground is 2e4 N/m, 3e3 N·s/m)."""
    m = re.fullmatch(r"K([0-9.e+-]+)_D([0-9.e+-]+)", str(name))
    if m:
        return f"ground {m[1]} N/m, {m[2]} N·s/m"
    return f"{name} ground"


def plot_generalisation_map(rows: list[dict], path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """Trials-to-target heat maps of a sweep (cm): x across; box height z up (one panel per condition
    with several heights); and, when there are several conditions, one row per (ground, payload) at z = 0.

    Reached cells are coloured and labelled by the trial that reached; unreached cells are light grey with a cross,
    cells whose learning update failed dark grey with "QP"; cells with bad landings carry a red ring and their count.
    Grounds are named by :func:`ground_label` (a sweep's internal ``K5000_D1000`` as its stiffness and damping).
    """
    import matplotlib as mpl

    cap = max(r["max_trials"] for r in rows)
    cmap = mpl.colormaps["viridis_r"].resampled(cap)
    panels = _map_panels(rows)
    with style():
        widths = [max(3.5, 0.42 * len(p[3]) + 1.6) for p in panels]
        height = max(2.6, 0.42 * max(len(p[2]) for p in panels) + 1.8)
        fig, axes = figure(1, len(panels), size=(sum(widths) + 1.2, height), gridspec_kw={"width_ratios": widths})
        for ax, panel in zip(axes[0], panels):
            im = _map_panel(ax, panel, cap, cmap)
        fig.colorbar(im, ax=axes[0].tolist(), label="trials to target", shrink=0.9)  # ×, QP: in the legend
        keys = [(mpl.patches.Patch(color=cmap(0.4)), "number: the trial that reached the target"),
                (mpl.patches.Patch(color=NOT_REACHED), f"×: not reached in {cap} trials"),
                (mpl.patches.Patch(color=QP_FAILED), "QP: the learner's update failed (the run stopped)"),
                (matplotlib.lines.Line2D([], [], ls="none", marker="o", ms=9, mfc="none", mec=STYLE.bad["color"], mew=1.3),
                 "red ring, n: n trials with a bad landing")]
        figure_legend(fig, [k for k, _ in keys], [t for _, t in keys], ncol=4, fontsize=7, frameon=False)
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def _map_panels(rows: list[dict]) -> list[tuple]:
    """The map's panels: (title, cells by (row, col), row labels, col labels, ylabel)."""
    cond = lambda r: (r["ground"], r["payload_kg"])  # noqa: E731
    conds = sorted({cond(r) for r in rows}, key=lambda c: (c[1], c[0] != "hard", str(c[0])))
    name = lambda c: f"{ground_label(c[0])}, {c[1]:g} kg"  # noqa: E731
    panels = []
    for c in conds:
        sel = [r for r in rows if cond(r) == c]
        zs = sorted({r["z_cm"] for r in sel})
        if len(zs) > 1:
            xs = sorted({r["x_cm"] for r in sel})
            panels.append((f"{ground_label(c[0])}, payload {c[1]:g} kg", {(zs.index(r["z_cm"]), xs.index(r["x_cm"])): r for r in sel},
                           [f"{v:g}" for v in zs], [f"{v:g}" for v in xs], "box height z (cm)"))
    flat = [r for r in rows if r["z_cm"] == 0]
    fconds = [c for c in conds if any(cond(r) == c for r in flat)]
    if len(fconds) > 1 or not panels:
        # only the distances run under every condition (a denser row is in its own panel already)
        xs = sorted(set.intersection(*({r["x_cm"] for r in flat if cond(r) == c} for c in fconds)))
        flat = [r for r in flat if r["x_cm"] in xs]
        panels.append(("flat ground: conditions (unknown to the learner)",
                       {(fconds.index(cond(r)), xs.index(r["x_cm"])): r for r in flat},
                       [name(c) for c in fconds], [f"{v:g}" for v in xs], "ground, payload"))
    return panels


def _map_panel(ax, panel: tuple, cap: int, cmap):
    """One panel of the map: labelled cells, grey unreached ones, red rings; returns the image (for the colour bar)."""
    import matplotlib as mpl

    ptitle, cells, ylab, xlab, ylabel = panel
    grid = np.full((len(ylab), len(xlab)), np.nan)
    for (i, j), r in cells.items():
        if r.get("reached_at"):
            grid[i, j] = r["reached_at"]
            ax.text(j, i, str(r["reached_at"]), ha="center", va="center", fontsize=7,
                    color="white" if r["reached_at"] > cap / 2 else "black", zorder=3)
        else:
            ax.add_patch(mpl.patches.Rectangle((j - 0.5, i - 0.5), 1, 1, color=QP_FAILED if r.get("error") else NOT_REACHED,
                                               zorder=1))
            ax.text(j, i, "QP" if r.get("error") else "×", ha="center", va="center", fontsize=7,
                    color="white" if r.get("error") else "#555555", zorder=3)
        if r.get("bad_landings"):
            ax.plot([j], [i], marker="o", ms=17, mfc="none", mec=STYLE.bad["color"], mew=1.3, zorder=4)
            ax.text(j + 0.32, i + 0.3, str(r["bad_landings"]), color=STYLE.bad["color"], fontsize=6, ha="center", zorder=4)
    im = ax.imshow(grid, origin="lower", cmap=cmap, vmin=0.5, vmax=cap + 0.5, aspect="auto",
                   extent=(-0.5, len(xlab) - 0.5, -0.5, len(ylab) - 0.5), zorder=2)
    ax.set_xlim(-0.5, len(xlab) - 0.5)
    ax.set_ylim(-0.5, len(ylab) - 0.5)
    ax.set_xticks(range(len(xlab)), xlab)
    ax.set_yticks(range(len(ylab)), ylab)
    ax.set_xlabel("forward distance x (cm)")
    ax.set_ylabel(ylabel)
    ax.set_title(ptitle, fontsize=9)
    ax.grid(False)
    return im


TUNING_DPI = 100
"""The tuning heat map's resolution (one panel per swept value: tall)."""
TUNING_NOT_REACHED = 25
"""Where a run that did not reach the target sits on the tuning map's colour scale ("—", the darkest)."""


def _task_label(task: str) -> str:
    """A tuning task's column label: its start in brackets, the rest as it is."""
    for long, short in ((" from the 40 cm jump learned on the tuning gap", " [jump learned on the gap]"),
                        (" from the 40 cm jump", " [40 cm jump]"), (" from scratch", " [scratch]")):
        if long in task:
            return task.replace(long, short)
    return task


def plot_tuning(study: dict, path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """The ILC tuning study (:func:`jumpilc_core.experiments.tuning.ilc_study`): one panel per swept value.

    Rows: candidates (the chosen one in bold, its cost after the name); columns: tuning tasks, named once above the
    first panel; cells: the trial at which the target was reached ("—" not within the cap), the digit black or white
    by the cell's lightness, a red frame where a run had bad landings; one colour bar for every panel.
    """
    import matplotlib as mpl

    from ..experiments.tuning import text  # here: tuning imports the experiments, which import these plots

    fields = [k for k in study if k != "chosen" and study[k]]
    cmap = mpl.colormaps["viridis_r"]
    norm = mpl.colors.Normalize(vmin=1, vmax=TUNING_NOT_REACHED)
    with style():
        heights = [0.3 * len(study[f]) + 0.25 for f in fields]
        fig, axes = figure(len(fields), 1, size=(11.0, 2.6 + sum(heights)), sharex=True,
                           gridspec_kw={"height_ratios": heights})
        for n, (ax, field) in enumerate(zip(axes[:, 0], fields)):
            rows = study[field]
            tasks = [r["task"] for r in rows[0]["runs"]]
            reached = np.array([[np.nan if r["reached_at"] is None else r["reached_at"] for r in row["runs"]]
                                for row in rows], float)
            shown = np.nan_to_num(reached, nan=float(TUNING_NOT_REACHED))
            im = ax.imshow(shown, cmap=cmap, norm=norm, aspect="auto")
            ax.grid(False)
            for i, row in enumerate(rows):
                for j, r in enumerate(row["runs"]):
                    r_, g_, b_, _ = cmap(norm(shown[i, j]))
                    light = 0.299 * r_ + 0.587 * g_ + 0.114 * b_ > 0.5
                    ax.text(j, i, "—" if r["reached_at"] is None else str(r["reached_at"]), ha="center",
                            va="center", color="black" if light else "white", fontsize=7.5)
                    if r["bad_landings"]:
                        ax.add_patch(mpl.patches.Rectangle((j - 0.46, i - 0.42), 0.92, 0.84, fill=False,
                                                           ec=STYLE.bad["color"], lw=1.4))
            chosen = study["chosen"].get(field)
            names = [f"{field} = {text(row['changes'][field])} (cost {row['cost']})" for row in rows]
            ax.set_yticks(range(len(rows)), names, fontsize=7.5)
            for lab, row in zip(ax.get_yticklabels(), rows):
                lab.set_fontweight("bold" if row["changes"][field] == chosen else "normal")
            ax.set_xticks(range(len(tasks)), [_task_label(t) for t in tasks])
            ax.tick_params(axis="x", labelbottom=False, labeltop=n == 0, top=n == 0, bottom=False)
            if n == 0:
                plt_labels = ax.get_xticklabels()
                for lab in plt_labels:
                    lab.set(rotation=35, ha="left", rotation_mode="anchor", fontsize=7)
        fig.colorbar(im, ax=axes[:, 0].tolist(), label=f"trials to target (—: not within the cap, drawn as "
                     f"{TUNING_NOT_REACHED})", location="bottom", shrink=0.5, aspect=40, pad=0.01)
        fig.legend([mpl.patches.Patch(fill=False, ec=STYLE.bad["color"], lw=1.4)],
                   ["red frame: that run had bad landings"],
                   loc="outside lower center", fontsize=7, frameon=False)
        fig.suptitle(title + "\nrows: one value of the swept setting, the others at their chosen values (bold: the "
                     "chosen one)\ncost: trials to target summed over the tasks (cap + 5 if not reached), + 3 per bad "
                     "or crash trial", fontsize=9)
        return save_figure(fig, path_png, pdf=pdf, dpi=TUNING_DPI)
