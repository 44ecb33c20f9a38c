"""Figures of trials: one matplotlib style for the project, figures written atomically as PNG + PDF.

Units: code and logs are SI; plots show lengths in cm and angles in degrees (forces N, torques N*m,
time s). No global pyplot state is used: figures are :class:`matplotlib.figure.Figure` objects
rendered to bytes inside :func:`style` (a ``matplotlib.rc_context``), so any backend (Agg included)
and any caller's rcParams are left as they were.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from pathlib import Path

import matplotlib
import matplotlib.lines
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from . import control, files, robot
from .ilc.config import ILCConfig
from .mocap import pitch_from_quat
from .trial import BAD_LANDING_PITCH, TrialLog

RC: dict = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 7.5,
    "legend.framealpha": 0.85,
    "lines.linewidth": 1.3,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "figure.dpi": 120,
    "savefig.dpi": 120,
    "pdf.fonttype": 42,  # TrueType fonts in PDFs (editable text)
    "svg.fonttype": "none",
}
"""The project's matplotlib rcParams, applied only inside :func:`style`."""


@dataclass(frozen=True)
class FigureStyle:
    """The one figure style of the project: every figure takes its colours and marks from :data:`STYLE`.

    ``method``: a fixed colour per learning method (bars, curves, strobes); ``source``: per source of a
    number (the paper, our simulation, the surrogates, the paper's lab); ``series``: the colour cycle of
    runs that are neither (Table II tasks, robots); ``bad`` / ``crash`` / ``paper``: the marker of a bad
    landing, of a crash trial (knee or trunk contact) and of the paper's value; ``band``: the reached
    tolerance band; ``stage``: the stage-boundary lines; ``target`` / ``box_edge``: the target and the
    box's front edge (plots and renders); ``limit``: actuator limits and dropped frames; ``trials``: the
    colormap of several trials of one run (:meth:`trial_shades`, early trials light).
    """

    rc: Mapping[str, object]
    method: Mapping[str, str]
    source: Mapping[str, str]
    series: tuple[str, ...]
    phase: tuple[str, ...]
    leg: Mapping[str, str]
    bad: Mapping[str, object]
    crash: Mapping[str, object]
    paper: Mapping[str, object]
    band: str
    stage: Mapping[str, object]
    target: str
    box_edge: str
    limit: str
    trials: str

    def color(self, name: str, i: int = 0) -> str:
        """The colour of a run called ``name``: its method's, else its source's, else series colour ``i``."""
        if name in self.method:
            return self.method[name]
        for key in sorted(self.source, key=len, reverse=True):  # "paper surrogate" before "paper"
            if name.lower().startswith(key):
                return self.source[key]
        return self.series[i % len(self.series)]

    def trial_shades(self, n: int) -> list:
        """``n`` colours for trials 1..n of one run, light (early) to dark (late)."""
        cmap = matplotlib.colormaps[self.trials]
        return [cmap(0.82 - 0.72 * i / max(n - 1, 1)) for i in range(n)]


_ro = MappingProxyType
STYLE = FigureStyle(
    rc=_ro(RC),
    method=_ro({"PD-type ILC": "#8172b2", "ILC-MPC": "#dd8452", "proposed ILC": "#4c72b0", "SRB-MPC": "#c44e52",
                "ILC-MPC (paper's QP as written)": "#f0b27a", "proposed ILC (paper's QP as written)": "#9fb7de"}),
    source=_ro({"paper": "#222222", "simulation": "#4c72b0", "ours": "#4c72b0", "mild surrogate": "#2a9d8f",
                "paper surrogate": "#b5651d", "surrogate": "#2a9d8f", "lab": "#c44e52"}),
    series=("#4c72b0", "#dd8452", "#55a868", "#8172b2", "#937860", "#da8bc3", "#8c8c8c", "#ccb974", "#64b5cd"),
    phase=("#4c72b0", "#dd8452", "#bbbbbb", "#55a868"),  # controller phases 0..3 (control.PHASES)
    leg=_ro({"FR": "#1f4e9c", "FL": "#6fa8dc", "RR": "#b8420f", "RL": "#f0a35e"}),  # front blue, rear orange
    bad=_ro({"marker": "x", "ms": 6, "mew": 1.6, "color": "#c1121f", "ls": "none"}),
    crash=_ro({"marker": "s", "ms": 5.0, "mew": 0.8, "mfc": "none", "mec": "#222222", "ls": "none", "alpha": 0.75}),
    paper=_ro({"marker": "D", "ms": 4.5, "color": "#222222", "ls": "none"}),
    band="#55a868",
    stage=_ro({"color": "0.35", "ls": ":", "lw": 0.9}),
    target="#2e9e54",
    box_edge="#d97306",
    limit="#c1121f",
    trials="plasma",
)
"""The project's figure style (:class:`FigureStyle`)."""
DPI = 120


@contextlib.contextmanager
def style() -> Iterator[None]:
    """Apply the project's matplotlib rcParams (:data:`RC`) for the duration of the block."""
    with matplotlib.rc_context(dict(STYLE.rc)):
        yield


def figure(nrows: int = 1, ncols: int = 1, size: tuple[float, float] = (6.4, 4.0), **subplot_kw):
    """A new pyplot-free figure (width, height in inches) and its axes array; call inside :func:`style`."""
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    return fig, axes


def save_figure(fig: Figure, path_png: str | Path, pdf: bool = True) -> Path:
    """Write ``fig`` atomically to ``path_png`` (PNG, :data:`DPI`) and, if ``pdf``, the same stem as PDF."""
    path_png = Path(path_png)
    for fmt, path in (("png", path_png), ("pdf", path_png.with_suffix(".pdf"))):
        if fmt == "pdf" and not pdf:
            continue
        buf = io.BytesIO()
        # no timestamps in the metadata: the same figure gives the same bytes
        meta = {"CreationDate": None} if fmt == "pdf" else {"Software": None}
        fig.savefig(buf, format=fmt, dpi=DPI, metadata=meta)
        files.atomic_write_bytes(path, buf.getvalue(), overwrite=True)
    return path_png


def _runs(values: np.ndarray) -> list[tuple[int, int, int]]:
    """Contiguous runs of equal values as (value, first index, last index + 1)."""
    values = np.asarray(values)
    if len(values) == 0:
        return []
    edges = np.flatnonzero(np.diff(values)) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [len(values)]])
    return [(int(values[a]), int(a), int(b)) for a, b in zip(starts, stops)]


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
    top = peak * 1.05 if peak <= 3.0 * ref else 3.0 * ref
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


STAGE_BOUNDS = ILCConfig().stage_bounds()
"""The last trials of Stages I and II in a three-stage run (ILCConfig's default schedule)."""


def _axis_limit(series: dict, i: int, tol: float) -> tuple[float, list[str]]:
    """Half-range of panel ``i``: the largest |error| of the runs that stay within 25 tolerances (at least 3
    tolerances), so that diverging runs do not set the scale; and the names of the runs that go beyond it."""
    arrays = {name: np.asarray(errs, float).reshape(-1, 3)[:, i] for name, errs in series.items() if len(errs)}
    tame = [np.abs(a).max() for a in arrays.values() if np.abs(a).max() <= 25 * tol]
    lim = max(3 * tol, 1.15 * max(tame, default=0.0))
    if not tame:  # every run diverges: show them all
        lim = max(lim, 1.05 * max((np.abs(a).max() for a in arrays.values()), default=lim))
    return lim, [name for name, a in arrays.items() if np.abs(a).max() > lim]


def _mark_legend(handles: list, names: list, bad: dict | None, crash: dict | None) -> None:
    """Append the bad-landing and crash-trial keys to a legend when any run has one."""
    if any((bad or {}).values()):
        handles.append(matplotlib.lines.Line2D([], [], **STYLE.bad))
        names.append("bad landing (|pitch| > 70°)")
    if any((crash or {}).values()):
        handles.append(matplotlib.lines.Line2D([], [], **STYLE.crash))
        names.append("crash trial (knee or trunk contact)")


def _paper_envelope(ax, values: dict, i: int, lim: float, color: str) -> bool:
    """The paper's unsigned error at its trials as +-|e| diamonds joined by a thin line; True if any is clipped."""
    clipped = False
    for k, v in values.items():
        e = abs(float(v[i]))
        clipped |= e > lim
        e = min(e, lim)
        ax.plot([k, k], [-e, e], color=color, lw=0.7, alpha=0.7, zorder=2)
        ax.plot([k, k], [-e, e], **{**STYLE.paper, "mfc": "white", "mec": color, "ms": 4.0}, zorder=4)
    return clipped


def plot_learning_errors(series: dict[str, list], path_png: str | Path, title: str | None = None,
                         tolerances: tuple[float, float, float] = (1.0, 2.0, 2.0), pdf: bool = True,
                         stage_bounds: tuple[int, ...] = STAGE_BOUNDS, bad: dict[str, list[int]] | None = None,
                         crash: dict[str, list[int]] | None = None, paper: dict[str, dict] | None = None,
                         paper_reached: dict[str, int | None] | None = None,
                         colors: dict[str, str] | None = None) -> Path:
    """Errors at t = N over trials, one line per run: ``series`` name -> [[e_x cm, e_z cm, e_theta deg], ...].

    Three panels (e_x, e_z in cm, e_theta in degrees) with the reached-tolerance band shaded
    (default |e_x| <= 1 cm, |e_z| <= 2 cm, |e_theta| <= 2 deg). Colours: ``colors`` name -> colour, else
    :meth:`FigureStyle.color` (a method's colour is the same as in the bar figures). The axes show the
    runs that stay within 25 tolerances; a diverging run is clipped at the axis edge (triangles there,
    "clipped" in the legend). ``stage_bounds``: dotted lines after those trials, the stage boundaries
    of three-stage runs (pass () for Stage-III-only runs). ``bad`` / ``crash``: run name -> its trials
    that landed badly (red cross) / crashed (hollow square). The paper's numbers: ``paper`` run name ->
    {trial: [|e_x|, |e_z|, |e_theta|]} (its Table I gives magnitudes: drawn as +-|e| hollow diamonds in
    the run's colour), ``paper_reached`` run name -> the trial the paper reached at (a diamond in the run's
    colour on the zero line, stacked up the band where several share a trial; None: not reached). Written as PNG (+ PDF).
    """
    labels = ("$e_x$ (cm)", "$e_z$ (cm)", r"$e_\theta$ (deg)")
    color = {name: (colors or {}).get(name) or STYLE.color(name, i) for i, name in enumerate(series)}
    with style():
        fig, axes = figure(1, 3, size=(9.0, 3.6))
        clipped: set[str] = set()
        paper_clipped = False
        for i, ax in enumerate(axes[0]):
            lim, beyond = _axis_limit(series, i, tolerances[i])
            clipped |= set(beyond)
            ax.axhspan(-tolerances[i], tolerances[i], color=STYLE.band, alpha=0.15, lw=0)
            ax.axhline(0.0, color="k", lw=0.6)
            for b in stage_bounds:
                ax.axvline(b + 0.5, **STYLE.stage)
            for name, errs in series.items():
                e = np.asarray(errs, float).reshape(-1, 3)
                if not len(e):
                    continue
                k = np.arange(1, len(e) + 1)
                y = np.clip(e[:, i], -lim, lim)
                ax.plot(k, y, marker="o", ms=3, color=color[name], label=name)
                for marks, spec, z in (((bad or {}).get(name, ()), STYLE.bad, 5), ((crash or {}).get(name, ()), STYLE.crash, 2.5)):
                    ks = [j for j in marks if 1 <= j <= len(e)]
                    if ks:
                        ax.plot(ks, y[np.array(ks) - 1], **spec, zorder=z)
                for marker, out in (("^", e[:, i] > lim), ("v", e[:, i] < -lim)):
                    if out.any():
                        ax.scatter(k[out], y[out], marker=marker, s=28, color=color[name], zorder=3, clip_on=False)
                if (paper or {}).get(name):
                    paper_clipped |= _paper_envelope(ax, paper[name], i, lim, color[name])
                if (paper_reached or {}).get(name):  # stacked up the band where several share a trial
                    same = [n for n in series if (paper_reached or {}).get(n) == paper_reached[name]]
                    ax.plot([paper_reached[name]], [0.3 * tolerances[i] * same.index(name)],
                            **{**STYLE.paper, "color": color[name], "mec": STYLE.paper["color"], "mew": 0.9}, zorder=6)
            ax.set_ylim(-1.05 * lim, 1.05 * lim)
            ax.set_xlabel("trial")
            ax.set_ylabel(labels[i])
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if stage_bounds:
            top = axes[0, 0]
            for b, text in zip((0, *stage_bounds), ("I", "II", "III")):
                top.text(b + 0.7, 1.0, f"Stage {text}", transform=top.get_xaxis_transform(), fontsize=6.5,
                         color="0.35", va="bottom")
        if series:
            handles, names = axes[0, 0].get_legend_handles_labels()
            names = [f"{n} (clipped ▲▼)" if n in clipped else n for n in names]
            _mark_legend(handles, names, bad, crash)
            if any((paper or {}).values()):
                handles.append(matplotlib.lines.Line2D([], [], **{**STYLE.paper, "mfc": "white", "mec": "0.3", "ms": 4.0}))
                names.append("paper: ±|e| at its trials (its Table I)" + (", clipped at the edge" if paper_clipped else ""))
            if any((paper_reached or {}).values()):
                handles.append(matplotlib.lines.Line2D([], [], **STYLE.paper))
                names.append("paper: reached at that trial (in the run's colour)")
            fig.legend(handles, names, loc="outside lower center", ncol=min(len(names), 3))
        if title:
            fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_table2_learning(rows: list[dict], kind: str, path_png: str | Path, title: str, suffix: str = "",
                         stage_bounds: tuple[int, ...] = STAGE_BOUNDS, pdf: bool = True) -> Path:
    """:func:`plot_learning_errors` of Table II rows (``experiments.table2`` / ``table2_exp``): one line per task
    from ``kind`` ("from_skill" or "from_scratch"), named task + ``suffix``, with its bad landings and
    crash trials marked and the paper's count (``paper_<kind>``) as a diamond on the zero line."""
    runs = {f"{r['task']}{suffix}": (r, r[kind]) for r in rows if r.get(kind) and r[kind].get("errors")}
    return plot_learning_errors({n: run["errors"] for n, (_, run) in runs.items()}, path_png, title,
                                stage_bounds=stage_bounds, pdf=pdf,
                                bad={n: run.get("bad_landing_trials", []) for n, (_, run) in runs.items()},
                                crash={n: run.get("crash_trials", []) for n, (_, run) in runs.items()},
                                paper_reached={n: r.get(f"paper_{kind}") for n, (r, _) in runs.items()})


def plot_takes(takes: dict, path_png: str | Path, pdf: bool = True) -> Path:
    """Motive takes (name -> :class:`jumpilc_core.mocap.MocapTake`): position (cm) and pitch (deg) over time.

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
            fig.legend(handles, names, loc="outside lower center", ncol=4, fontsize=7)
        return save_figure(fig, path_png, pdf=pdf)


# ============================================================================================
# Experiment figures (notebooks 01-05)
# ============================================================================================
JOINT_LABELS = ("front thigh", "front calf", "rear thigh", "rear calf")

def limit_lines(ax, limit: float) -> None:
    """Dashed lines at +-limit (a torque or voltage bound)."""
    for sgn in (1, -1):
        ax.axhline(sgn * limit, color="k", ls="--", lw=0.8)


def plot_error_bars(rows: list[dict], path_png: str | Path, title: str, trials=(1, 5, 10, 15, 20),
                    pdf: bool = True, paper: list[dict] | None = None) -> Path:
    """Table I's bar figure: |e_x|, |e_z| (cm) and |e_theta| (deg) at the given trials, one bar group per method.

    ``paper``: the paper's rows of the same case (``report.paper_numbers()["table1"]``): a black diamond at
    the paper's value over the bar of the same method and trial. A red cross over a bar: that trial
    landed badly; the legend gives each method's bad landings over all its trials.
    """
    labels = ("$|e_x|$ (cm)", "$|e_z|$ (cm)", r"$|e_\theta|$ (deg)")
    theirs = {r["method"]: r["errors"] for r in (paper or [])}
    with style():
        fig, axes = figure(1, 3, size=(10.0, 3.2))
        w = 0.8 / max(len(rows), 1)
        for i, ax in enumerate(axes[0]):
            for m, row in enumerate(rows):
                ks = [k for k in trials if k in row["errors"] or str(k) in row["errors"]]
                vals = [row["errors"].get(k, row["errors"].get(str(k)))[i] for k in ks]
                x = np.arange(len(ks)) + (m - (len(rows) - 1) / 2) * w
                bad = set(row.get("bad_landing_trials") or ())
                label = f"{row['method']} (bad landings: {len(bad)})" if "bad_landing_trials" in row else row["method"]
                ax.bar(x, vals, w, color=STYLE.color(row["method"], m), label=label)
                for xi, k, v in zip(x, ks, vals):
                    if k in bad:
                        ax.plot([xi], [v], **STYLE.bad)
                ref = theirs.get(row["method"])
                if ref is not None:
                    pv = [ref[k][i] if k in ref else np.nan for k in ks]
                    ax.plot(x, pv, **STYLE.paper)
                ax.set_xticks(np.arange(len(ks)), [str(k) for k in ks])
            ax.set_xlabel("trial")
            ax.set_ylabel(labels[i])
        handles, names = axes[0, 0].get_legend_handles_labels()
        if theirs:
            handles.append(matplotlib.lines.Line2D([], [], **STYLE.paper))
            names.append("paper (its Table I, same method and trial)")
        if any(r.get("bad_landing_trials") for r in rows):
            handles.append(matplotlib.lines.Line2D([], [], **STYLE.bad))
            names.append("bad landing at that trial")
        fig.legend(handles, names, loc="outside lower center", ncol=min(len(names), 3))
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_body_over_trials(logs: dict, path_png: str | Path, title: str, target=None, pdf: bool = True) -> Path:
    """Learning progress: trunk x, z (cm) and pitch (deg) over time, one line per trial; contact phases shaded.

    ``logs``: label -> :class:`TrialLog` (in trial order, drawn light to dark); ``target``: optional
    (x, z) of the final state to mark, m.
    """
    with style():
        fig, axes = figure(1, 3, size=(11.0, 3.2), sharex=True)
        shades = STYLE.trial_shades(len(logs))
        first = next(iter(logs.values()))
        _ph = first.phase
        for ax in axes[0]:
            for ph, a, b in _runs(_ph):
                if 0 <= ph < 2:
                    ax.axvspan(first.t[a], first.t[b - 1], color=STYLE.phase[ph], alpha=0.12, lw=0, zorder=0)
        for i, (lab, log) in enumerate(logs.items()):
            col = shades[i]
            axes[0, 0].plot(log.t, 100 * (log.x - log.x[0]), color=col, label=lab)
            axes[0, 1].plot(log.t, 100 * log.z, color=col)
            axes[0, 2].plot(log.t, np.rad2deg(log.pitch), color=col)
        if target is not None:
            n_eval = first.meta.get("n_eval")
            if n_eval is not None:
                te = first.t[n_eval]
                axes[0, 0].plot([te], [100 * target[0]], "*", ms=11, color=STYLE.target, mec="k", mew=0.5, label="target")
                axes[0, 1].plot([te], [100 * target[1]], "*", ms=11, color=STYLE.target, mec="k", mew=0.5)
        for ax, lab in zip(axes[0], ("x (cm)", "z (cm)", "pitch (deg)")):
            ax.set_xlabel("time (s)")
            ax.set_ylabel(lab)
        return _legend_title_save(fig, axes[0, 0], title, path_png, pdf)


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
    reach the joint: the joint is faster, so weaker (``bench/power_limit.py``).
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


def _legend_title_save(fig, ax, title: str, path_png: str | Path, pdf: bool) -> Path:
    """The figure's legend (``ax``'s entries, below the panels), its title, and the saved PNG (and PDF)."""
    handles, names = ax.get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncol=min(len(names), 8), fontsize=6.5)
    fig.suptitle(title)
    return save_figure(fig, path_png, pdf=pdf)


def plot_image(image: np.ndarray, path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """An RGB image (H, W, 3, uint8) as a figure with a title (e.g. a strobe snapshot)."""
    with style():
        h, w = image.shape[:2]
        fig, ax = figure(1, 1, size=(8.0, 8.0 * h / w + 0.5))
        ax = ax[0, 0]
        ax.imshow(image)
        ax.set_axis_off()
        ax.set_title(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_saturation(runs: dict[str, list[dict]], path_png: str | Path, title: str, kind: str = "rear calf",
                    pdf: bool = True) -> Path:
    """Runs' clipping over trials (:func:`jumpilc_core.saturation.run_census` rows, run name -> rows): the mean torque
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
    """The plant's answer to the learner in the runs that miss a goal (:func:`jumpilc_core.response.table_misses`):
    per component (x, z, pitch), each update's asked move against the move the next trial measured, in tolerance
    units on symmetric-log axes (linear within one tolerance); the dashed line is the SRB model's prediction
    (answered = asked), the shaded band the tolerance."""
    from . import response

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
