"""Learning curves and error bars over trials, with the paper's values beside ours."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.lines
import numpy as np
from matplotlib.ticker import MaxNLocator

from ..ilc import ILCConfig
from .style import STYLE, _legend_title_save, _runs, figure, figure_legend, lighter, save_figure, style


STAGE_BOUNDS = ILCConfig().stage_bounds()
"""The last trials of Stages I and II in a three-stage run (ILCConfig's default schedule)."""
PAPER_STAGE_BOUNDS = ILCConfig().paper_literal().stage_bounds()
"""The paper's schedule: Stage I trials 1-5, Stage II 6-10 (drawn beside ours)."""


def stage_text(bounds: tuple[int, ...]) -> str:
    """A schedule as text, e.g. (1, 3) -> "I: 1, II: 2-3, III: 4-"."""
    a, b = bounds
    span = lambda lo, hi: str(lo) if lo == hi else f"{lo}-{hi}"  # noqa: E731
    return f"I: {span(1, a)}, II: {span(a + 1, b)}, III: {b + 1}-"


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
                         colors: dict[str, str] | None = None,
                         paper_stage_bounds: tuple[int, ...] = PAPER_STAGE_BOUNDS) -> Path:
    """Errors at t = N over trials, one line per run: ``series`` name -> [[e_x cm, e_z cm, e_theta deg], ...].

    Three panels (e_x, e_z in cm, e_theta in degrees) with the reached-tolerance band shaded
    (default |e_x| <= 1 cm, |e_z| <= 2 cm, |e_theta| <= 2 deg). Colours: ``colors`` name -> colour, else
    :meth:`FigureStyle.color` (a method's colour is the same as in the bar figures). The axes show the
    runs that stay within 25 tolerances; a diverging run is clipped at the axis edge (triangles there,
    "clipped" in the legend). ``stage_bounds``: dotted lines after those trials, the stage boundaries
    of three-stage runs (pass () for Stage-III-only runs), with the paper's (``paper_stage_bounds``, dash-dot) beside
    them; both schedules are spelled out in the legend, not on the panels. ``bad`` / ``crash``: run name -> its trials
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
            for b in (paper_stage_bounds if stage_bounds and paper_stage_bounds != stage_bounds else ()):
                ax.axvline(b + 0.5, **STYLE.paper_stage)
            for name, errs in series.items():
                paper_clipped |= _plot_run(ax, i, name, errs, lim, color[name], tolerances[i], bad, crash, paper,
                                           paper_reached, series)
            ax.set_ylim(-1.05 * lim, 1.05 * lim)
            ax.set_xlabel("trial")
            ax.set_ylabel(labels[i])
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if series:
            _learning_legend(fig, axes[0, 0], clipped, bad, crash, paper, paper_reached, paper_clipped,
                             stage_bounds, paper_stage_bounds)
        if title:
            fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def _plot_run(ax, i: int, name: str, errs, lim: float, color, tol: float, bad, crash, paper, paper_reached,
              series) -> bool:
    """One run's component ``i`` on ``ax`` (:func:`plot_learning_errors`): its line clipped at the axis edge, its bad
    landings and crashes, the paper's envelope and reached trial; True if the paper's envelope was clipped."""
    e = np.asarray(errs, float).reshape(-1, 3)
    if not len(e):
        return False
    k = np.arange(1, len(e) + 1)
    y = np.clip(e[:, i], -lim, lim)
    ax.plot(k, y, marker="o", ms=3, color=color, label=name)
    for marks, spec, z in (((bad or {}).get(name, ()), STYLE.bad, 5), ((crash or {}).get(name, ()), STYLE.crash, 2.5)):
        ks = [j for j in marks if 1 <= j <= len(e)]
        if ks:
            ax.plot(ks, y[np.array(ks) - 1], **spec, zorder=z)
    for marker, out in (("^", e[:, i] > lim), ("v", e[:, i] < -lim)):
        if out.any():
            ax.scatter(k[out], y[out], marker=marker, s=28, color=color, zorder=3, clip_on=False)
    clipped = False
    if (paper or {}).get(name):
        clipped = _paper_envelope(ax, paper[name], i, lim, color)
    if (paper_reached or {}).get(name):  # stacked up the band where several share a trial
        same = [n for n in series if (paper_reached or {}).get(n) == paper_reached[name]]
        ax.plot([paper_reached[name]], [0.3 * tol * same.index(name)],
                **{**STYLE.paper, "color": color, "mec": STYLE.paper["color"], "mew": 0.9}, zorder=6)
    return clipped


def _learning_legend(fig, ax, clipped: set, bad, crash, paper, paper_reached, paper_clipped: bool,
                     stage_bounds: tuple[int, ...] = (), paper_stage_bounds: tuple[int, ...] = ()) -> None:
    """The legend of :func:`plot_learning_errors` below its panels: the runs (clipped ones marked), the marks, the
    paper's, and the stage schedules (ours dotted, the paper's dash-dot)."""
    handles, names = ax.get_legend_handles_labels()
    names = [f"{n} (clipped ▲▼)" if n in clipped else n for n in names]
    _mark_legend(handles, names, bad, crash)
    if stage_bounds:
        handles.append(matplotlib.lines.Line2D([], [], **STYLE.stage))
        names.append(f"stages, ours ({stage_text(stage_bounds)})")
        if paper_stage_bounds and paper_stage_bounds != stage_bounds:
            handles.append(matplotlib.lines.Line2D([], [], **STYLE.paper_stage))
            names.append(f"stages, the paper's ({stage_text(paper_stage_bounds)})")
    if any((paper or {}).values()):
        handles.append(matplotlib.lines.Line2D([], [], **{**STYLE.paper, "mfc": "white", "mec": "0.3", "ms": 4.0}))
        names.append("paper: ±|e| at its trials (its Table I)" + (", clipped at the edge" if paper_clipped else ""))
    if any((paper_reached or {}).values()):
        handles.append(matplotlib.lines.Line2D([], [], **STYLE.paper))
        names.append("paper: reached at that trial (in the run's colour)")
    figure_legend(fig, handles, names, ncol=3)


def plot_table2_learning(rows: list[dict], kind: str, path_png: str | Path, title: str, suffix: str = "",
                         stage_bounds: tuple[int, ...] = STAGE_BOUNDS, pdf: bool = True) -> Path:
    """:func:`plot_learning_errors` of Table II rows (``experiments.table2`` / ``table2_exp``): one line per task
    from ``kind`` ("from_skill" or "from_scratch"), named task + ``suffix``, with its bad landings and
    crash trials marked. The paper's counts are in :func:`plot_table2_trials` (a diamond per task on these axes
    piled up where several tasks share a count)."""
    runs = {f"{r['task']}{suffix}": (r, r[kind]) for r in rows if r.get(kind) and r[kind].get("errors")}
    return plot_learning_errors({n: run["errors"] for n, (_, run) in runs.items()}, path_png, title,
                                stage_bounds=stage_bounds, pdf=pdf,
                                bad={n: run.get("bad_landing_trials", []) for n, (_, run) in runs.items()},
                                crash={n: run.get("crash_trials", []) for n, (_, run) in runs.items()},
                                colors={n: STYLE.task[i % len(STYLE.task)] for i, n in enumerate(runs)})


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
        figure_legend(fig, handles, names, ncol=3)
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


def plot_body_over_trials(logs: dict, path_png: str | Path, title: str, target=None, pdf: bool = True,
                          colors: dict | None = None, styles: dict | None = None) -> Path:
    """Learning progress: trunk x, z (cm) and pitch (deg) over time, one line per trial; contact phases shaded.

    ``logs``: label -> :class:`TrialLog` (in trial order, drawn light to dark, or in ``colors``' label -> colour,
    e.g. each method's own, with ``styles``' label -> line style); ``target``: optional (x, z) of the final state to
    mark, m.
    """
    with style():
        fig, axes = figure(1, 3, size=(11.0, 3.2), sharex=True)
        shades = [(colors or {}).get(lab) or c for lab, c in zip(logs, STYLE.trial_shades(len(logs)))]
        first = next(iter(logs.values()))
        _ph = first.phase
        for ax in axes[0]:
            for ph, a, b in _runs(_ph):
                if 0 <= ph < 2:
                    ax.axvspan(first.t[a], first.t[b - 1], color=STYLE.phase[ph], alpha=0.12, lw=0, zorder=0)
        for i, (lab, log) in enumerate(logs.items()):
            col, ls = shades[i], (styles or {}).get(lab, "-")
            axes[0, 0].plot(log.t, 100 * (log.x - log.x[0]), color=col, ls=ls, label=lab)
            axes[0, 1].plot(log.t, 100 * log.z, color=col, ls=ls)
            axes[0, 2].plot(log.t, np.rad2deg(log.pitch), color=col, ls=ls)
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




TABLE2_KINDS = (("from_scratch", "from scratch (the task's TO reference)"),
                ("from_skill", "from the learned simple jump"))
"""Table II's two columns: the row key of each run and the panel's title."""


def _table2_entries(task: str, kind: str, sources: dict[str, list[dict]]) -> list[tuple]:
    """(label, trials or None, cap or None, colour, population or None) per bar of one task in one panel: the paper's,
    then each source's run with the paper's protocol where it ran (from scratch its stages, from the simple jump the
    skill's own command; lighter), then its own. The population (:func:`jumpilc_core.experiments.regimes.population`)
    of a run with seeded plant copies draws its median and IQR over the bar."""
    rows = {src: next((r for r in rs if r["task"] == task), None) for src, rs in sources.items()}
    anyrow = next(r for r in rows.values() if r is not None)
    out = [("paper", anyrow.get(f"paper_{kind}"), None, STYLE.source["paper"], None)]
    paper_key, paper_text = {"from_scratch": ("from_scratch_paper", "the paper's stages"),
                             "from_skill": ("from_skill_paper", "the paper's protocol")}[kind]
    for i, (src, r) in enumerate(rows.items()):
        col = STYLE.color(src, i)
        pops = (r or {}).get("population") or {}
        if r is not None and r.get(paper_key):
            p = r[paper_key]
            out.append((f"{src}, {paper_text}", p.get("reached_at"), r.get("max_trials"), lighter(col),
                        pops.get(paper_key)))
        run = (r or {}).get(kind)
        out.append((src, None if not run else run.get("reached_at"), None if not run else r.get("max_trials"), col,
                    pops.get(kind)))
    return out


def _population_whisker(ax, y: float, pop: dict | None) -> float:
    """The copies' median (tick) and IQR (line) at height ``y``; the largest x drawn (0 without a population)."""
    if not pop or pop["copies"] < 2 or pop["median"] is None:
        return 0.0
    lo, hi = pop["iqr"]
    ax.plot([lo, hi], [y, y], color="k", lw=1.2, solid_capstyle="butt", label="_whisker")
    ax.plot([pop["median"]], [y], marker="|", ms=9, mew=1.5, color="k", ls="none", label="_whisker")
    return float(hi)


def plot_table2_trials(sources: dict[str, list[dict]], path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """Table II as bars: trials to target per task, from scratch (left) and from the learned simple jump (right).

    ``sources``: label -> Table II rows (``experiments.table2`` / ``table2_exp``), e.g. {"ours (simulation)": rows}
    or {"mild surrogate": rows, "paper surrogate": rows}. Per task, the paper's count (black bar; its Table II,
    hardware for the [Exp] rows, simulation for [Sim]) beside each source's (its colour; the run with the paper's
    protocol lighter before it: :func:`_table2_entries`), copy 0's count, with the copies' median and IQR where the
    run had seeded plant copies. A run that did not reach the target within its cap: a hatched bar to the cap, "not
    in N"; a run that was not made: "not run". All of ours is simulation.
    """
    import matplotlib.lines
    import matplotlib.patches

    tasks = list(dict.fromkeys(r["task"] for rs in sources.values() for r in rs))
    tags = {r["task"]: r.get("tag") for rs in sources.values() for r in rs}
    per_task = [max(len(_table2_entries(t, k, sources)) for k, _ in TABLE2_KINDS) for t in tasks]
    cap = max([r.get("max_trials") or 0 for rs in sources.values() for r in rs] + [20])
    with style():
        fig, axes = figure(1, 2, size=(10.0, 1.5 + 0.19 * sum(per_task) + 0.12 * len(tasks)), sharey=True)
        centres = np.cumsum([0.0] + [0.5 * (a + b) + 0.8 for a, b in zip(per_task[:-1], per_task[1:])])
        hatched = whiskers = False
        for ax, (kind, panel) in zip(axes[0], TABLE2_KINDS):
            for c, task in zip(centres, tasks):
                entries = _table2_entries(task, kind, sources)
                for j, (label, val, run_cap, col, pop) in enumerate(entries):
                    y = c + j - (len(entries) - 1) / 2
                    if val is not None:
                        ax.barh(y, val, 0.8, color=col, label=label)
                        right = max(val, _population_whisker(ax, y, pop))
                        whiskers = whiskers or right > 0 and pop is not None and pop["copies"] > 1
                        ax.text(right + 0.3, y, str(val), va="center", fontsize=7)
                    elif run_cap:  # ran, did not reach
                        hatched = True
                        ax.barh(y, run_cap, 0.8, color="white", edgecolor=col, hatch="////", lw=0.8, label=label)
                        right = max(run_cap, _population_whisker(ax, y, pop))
                        ax.text(right + 0.3, y, f"not in {run_cap}", va="center", fontsize=7)
                    else:
                        ax.barh(y, 0, 0.8, color=col, label=label)  # (for the legend)
                        ax.text(0.3, y, "not run" if label != "paper" else "—", va="center", fontsize=7, color="0.45")
            ax.set_xlim(0, cap * 1.3)
            ax.set_xlabel("trials to reach the target")
            ax.set_title(panel, fontsize=9)
            ax.grid(axis="y", visible=False)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        axes[0, 0].set_yticks(centres, [f"{t} [{tags[t]}]" if tags.get(t) else t for t in tasks])
        axes[0, 0].invert_yaxis()
        seen: dict[str, object] = {}
        for ax in axes[0]:
            for h, n in zip(*ax.get_legend_handles_labels()):
                seen.setdefault(n, h)
        names = [n if n != "paper" else "paper (its Table II: hardware for [Exp], simulation for [Sim])" for n in seen]
        handles = list(seen.values())
        if hatched:
            handles.append(matplotlib.patches.Patch(facecolor="white", edgecolor="0.3", hatch="////"))
            names.append("not reached within the trial cap")
        if whiskers:
            copies = max(p["copies"] for t in tasks for k, _ in TABLE2_KINDS
                         for *_, p in _table2_entries(t, k, sources) if p)
            handles.append(matplotlib.lines.Line2D([], [], color="k", lw=1.2, marker="|", ms=9, mew=1.5))
            names.append(f"seeded plant copies ({copies}): median and IQR of the trials to target (bar: copy 0)")
        figure_legend(fig, handles, names, ncol=3, fontsize=7)
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)


HARDWARE_RUNS = {"sim_skill": "the simulation skill, moved (Stage III)", "scratch": "from scratch, our stages",
                 "scratch_paper": "from scratch, the paper's stages (5 / 5)"}
"""How :func:`plot_hardware_regime` names the runs of :func:`jumpilc_core.experiments.hardware_regime`."""


def plot_hardware_regime(rows: list[dict], path_png: str | Path, title: str, pdf: bool = True) -> Path:
    """The forward 40 cm jump on the hardware regime's copies (surrogate, simulation): the landing angle of every
    trial of every copy's sim-to-hardware run with the paper's 10 deg bound (left), and per run kind each copy's trial
    at which 40 cm was reached beside the paper's hardware counts, 1 + 9 from the simulation skill and 15 from scratch
    (right; a hollow marker at the cap: not reached)."""
    from ..experiments import paper

    hw = paper.numbers()["sim_to_hardware"]
    bound = float(hw["landing_angle_below_deg"])
    with style():
        fig, axes = figure(1, 2, size=(10.0, 4.0))
        ax = axes[0, 0]
        skill = [r for r in rows if r["kind"] == "sim_skill"]
        for r in skill:
            a = [np.nan if v is None else v for v in r["landing_pitch_deg"]]
            ax.plot(np.arange(1, len(a) + 1), a, "-o", ms=3, lw=1.0, color=STYLE.source["paper surrogate"],
                    alpha=1.0 if r["copy"] == 0 else 0.35, label="copy 0" if r["copy"] == 0 else None)
        ax.axhspan(-bound, bound, color="0.9", zorder=0, label=f"paper: under {bound:g}° for all jumps")
        ax.set_xlabel("trial")
        ax.set_ylabel("landing angle (pitch at touch-down, deg)")
        ax.set_title("the simulation skill on each copy: landing angles", fontsize=9)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(fontsize=7, loc="upper right")
        ax = axes[0, 1]
        cap = max([r["trials"] for r in rows] + [20])
        for i, (kind, label) in enumerate(HARDWARE_RUNS.items()):
            rs = [r for r in rows if r["kind"] == kind]
            jit = np.linspace(-0.2, 0.2, max(len(rs), 1))
            for j, r in zip(jit, rs):
                reached = r["reached_at"] is not None
                ax.plot(i + j, r["reached_at"] if reached else cap, "o", ms=5, color=STYLE.source["paper surrogate"],
                        mfc=STYLE.source["paper surrogate"] if reached else "white")
            want = 1 + hw["more_trials"] if kind == "sim_skill" else hw["hardware_from_scratch_trials"]
            ax.plot([i - 0.35, i + 0.35], [want, want], "k-", lw=2.0, label="paper (hardware)" if i == 0 else None)
        ax.set_xticks(range(len(HARDWARE_RUNS)), [v.replace(", ", ",\n") for v in HARDWARE_RUNS.values()], fontsize=7)
        ax.set_ylabel("trial at which 40 cm was reached")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylim(0, cap + 1.5)
        ax.set_title(f"{len(skill)} copies; hollow: not reached within {cap}", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        fig.suptitle(title)
        return save_figure(fig, path_png, pdf=pdf)
