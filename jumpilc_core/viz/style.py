"""Figures of trials: one matplotlib style for the project, figures written atomically as PNG + PDF.

Units: code and logs are SI; plots show lengths in cm and angles in degrees (forces N, torques N*m,
time s). No global pyplot state is used: figures are :class:`matplotlib.figure.Figure` objects
rendered to bytes inside :func:`style` (a ``matplotlib.rc_context``), so any backend (Agg included)
and any caller's rcParams are left as they were.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from pathlib import Path

import matplotlib
import matplotlib.lines
import numpy as np
from matplotlib.figure import Figure

from ..io import files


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
    runs that are neither (robots); ``task``: one colour per Table II task, none of them a method's; ``joint``: the four 2D
    joints of :data:`JOINT_LABELS` (front blue, rear orange, thigh dark, calf light); ``robot``: per robot; ``bad`` /
    ``crash`` / ``paper``: the marker of a bad landing, of a crash trial (knee or trunk contact) and of the paper's
    value; ``band``: the reached tolerance band; ``stage`` / ``paper_stage``: the stage-boundary lines of ours and of
    the paper's schedule; ``target`` / ``box_edge``: the target and the box's front edge (plots and renders);
    ``limit``: actuator limits and dropped frames; ``trials``: the colormap of several trials of one run
    (:meth:`trial_shades`, early trials light).
    """

    rc: Mapping[str, object]
    method: Mapping[str, str]
    source: Mapping[str, str]
    series: tuple[str, ...]
    task: tuple[str, ...]
    joint: tuple[str, ...]
    robot: Mapping[str, str]
    phase: tuple[str, ...]
    leg: Mapping[str, str]
    bad: Mapping[str, object]
    crash: Mapping[str, object]
    paper: Mapping[str, object]
    band: str
    stage: Mapping[str, object]
    paper_stage: Mapping[str, object]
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
                "ILC-MPC (paper's method as written)": "#f0b27a", "proposed ILC (paper's method as written)": "#9fb7de"}),
    source=_ro({"paper": "#222222", "simulation": "#4c72b0", "ours": "#4c72b0", "mild surrogate": "#2a9d8f",
                "paper surrogate": "#b5651d", "surrogate": "#2a9d8f", "lab": "#c44e52"}),
    series=("#4c72b0", "#dd8452", "#55a868", "#8172b2", "#937860", "#da8bc3", "#8c8c8c", "#ccb974", "#64b5cd"),
    task=("#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#8c564b", "#7f7f7f", "#bcbd22"),  # none a method's colour
    joint=("#1f4e9c", "#6fa8dc", "#b8420f", "#f0a35e"),  # JOINT_LABELS: front thigh, calf blue; rear thigh, calf orange
    robot=_ro({"a1": "#4c72b0", "go1": "#009e73", "go2": "#cc79a7"}),
    phase=("#4c72b0", "#dd8452", "#bbbbbb", "#55a868"),  # controller phases 0..3 (control.PHASES)
    leg=_ro({"FR": "#1f4e9c", "FL": "#6fa8dc", "RR": "#b8420f", "RL": "#f0a35e"}),  # front blue, rear orange
    bad=_ro({"marker": "x", "ms": 6, "mew": 1.6, "color": "#c1121f", "ls": "none"}),
    crash=_ro({"marker": "s", "ms": 5.0, "mew": 0.8, "mfc": "none", "mec": "#222222", "ls": "none", "alpha": 0.75}),
    paper=_ro({"marker": "D", "ms": 4.5, "color": "#222222", "ls": "none"}),
    band="#55a868",
    stage=_ro({"color": "0.35", "ls": ":", "lw": 0.9}),
    paper_stage=_ro({"color": "#222222", "ls": "-.", "lw": 0.8, "alpha": 0.5}),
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


def save_figure(fig: Figure, path_png: str | Path, pdf: bool = True, dpi: float | None = None) -> Path:
    """Write ``fig`` atomically to ``path_png`` (PNG, ``dpi``, default :data:`DPI`) and, if ``pdf``, the same stem as
    PDF. A PNG whose pixels equal the file already there is not rewritten (a committed figure changes only when its
    pixels do, whatever the PNG encoder's version). A title wider than the figure is wrapped to fit; with
    ``JUMPILC_LEGIBILITY`` set (:data:`.legibility.ENV`) its text is then checked (:func:`.legibility.record`: overlaps and text beyond the
    canvas, written to ``.legibility/<stem>.json`` beside it; "strict" raises)."""
    path_png = Path(path_png)
    from . import legibility  # every saved figure's text measured (its record beside the PNG)

    _wrap_suptitles(fig, dpi or DPI)

    mode = os.environ.get(legibility.ENV, "")
    if mode in ("record", "strict"):
        problems = legibility.record(fig, path_png, dpi or DPI)
        if problems and mode == "strict":
            raise ValueError(f"{path_png.name}: " + "; ".join(map(str, problems)))
    for fmt, path in (("png", path_png), ("pdf", path_png.with_suffix(".pdf"))):
        if fmt == "pdf" and not pdf:
            continue
        buf = io.BytesIO()
        # no timestamps in the metadata: the same figure gives the same bytes
        meta = {"CreationDate": None} if fmt == "pdf" else {"Software": None}
        fig.savefig(buf, format=fmt, dpi=dpi or DPI, metadata=meta)
        if fmt == "png" and _same_pixels(path, buf.getvalue()):
            continue
        files.atomic_write_bytes(path, buf.getvalue(), overwrite=True)
    return path_png


def _wrap_suptitles(fig: Figure, dpi: float) -> None:
    """Re-wrap a figure's (and its subfigures') title where it is wider than the figure at ``dpi``, so that no title
    runs off the canvas (each line wrapped at a width in characters scaled to fit)."""
    import textwrap

    old_dpi = fig.dpi
    fig.set_dpi(dpi)
    try:
        renderer = fig._get_renderer()
        for f in (fig, *fig.subfigs):
            t = getattr(f, "_suptitle", None)
            if t is None or not t.get_text():
                continue
            avail = f.bbox.width - 12
            for _ in range(6):
                width = t.get_window_extent(renderer).width
                if width <= avail:
                    break
                lines = t.get_text().split("\n")
                chars = max(16, int(max(map(len, lines)) * avail / width * 0.97))
                t.set_text("\n".join(textwrap.fill(line, chars) for line in lines))
    finally:
        fig.set_dpi(old_dpi)


def _same_pixels(path: Path, png: bytes) -> bool:
    """Whether the PNG file ``path`` exists and decodes to the same pixels as ``png``."""
    if not path.is_file():
        return False
    old = path.read_bytes()
    if old == png:
        return True
    import matplotlib.image

    try:
        a, b = matplotlib.image.imread(io.BytesIO(old), format="png"), matplotlib.image.imread(io.BytesIO(png), format="png")
    except (OSError, ValueError, SyntaxError):
        return False
    return a.shape == b.shape and bool(np.array_equal(a, b))


def _runs(values: np.ndarray) -> list[tuple[int, int, int]]:
    """Contiguous runs of equal values as (value, first index, last index + 1)."""
    values = np.asarray(values)
    if len(values) == 0:
        return []
    edges = np.flatnonzero(np.diff(values)) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [len(values)]])
    return [(int(values[a]), int(a), int(b)) for a, b in zip(starts, stops)]


# ============================================================================================
# Experiment figures (notebooks 01-05)
# ============================================================================================
JOINT_LABELS = ("front thigh", "front calf", "rear thigh", "rear calf")

def lighter(color, f: float = 0.5) -> tuple:
    """``color`` mixed with white (``f`` = 0: itself, 1: white), e.g. a second run of the same robot or source."""
    rgb = np.array(matplotlib.colors.to_rgb(color))
    return tuple(float(v) for v in rgb + (1.0 - rgb) * f)


def task_label(name: str) -> str:
    """A reference's file name as a reader reads it: "fwd40" -> "forward 40 cm", "box50x20" -> "box (50, 20) cm"
    (any other name unchanged)."""
    import re

    if m := re.fullmatch(r"fwd(\d+)", name):
        return f"forward {m[1]} cm"
    if m := re.fullmatch(r"box(\d+)x(\d+)", name):
        return f"box ({m[1]}, {m[2]}) cm"
    return name


def limit_lines(ax, limit: float) -> None:
    """Dashed lines at +-limit (a torque or voltage bound)."""
    for sgn in (1, -1):
        ax.axhline(sgn * limit, color="k", ls="--", lw=0.8)


def figure_legend(fig, handles: list, names: list, ncol: int = 3, **kw):
    """A legend below the panels (``loc="outside lower center"``) in at most ``ncol`` columns, fewer when that many
    would be wider than the figure (a legend cut at both sides)."""
    if not names:
        return None
    renderer = fig._get_renderer()  # (matplotlib's own: the canvas's renderer, made if it has none)
    for n in range(min(ncol, len(names)), 0, -1):
        leg = fig.legend(handles, names, loc="outside lower center", ncol=n, **kw)
        if renderer is None or n == 1 or leg.get_window_extent(renderer).width <= fig.bbox.width - 8:
            return leg
        leg.remove()
    return None


def _legend_title_save(fig, ax, title: str, path_png: str | Path, pdf: bool) -> Path:
    """The figure's legend (``ax``'s entries, below the panels), its title, and the saved PNG (and PDF)."""
    handles, names = ax.get_legend_handles_labels()
    figure_legend(fig, handles, names, ncol=8, fontsize=6.5)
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


