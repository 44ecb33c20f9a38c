"""Legibility of a figure, measured with matplotlib's own text extents: overlapping text and text off the canvas.

:func:`check` draws a figure once on a renderer of its own, recording every Text artist drawn on it, so it sees exactly the text that is drawn (tick labels,
axis labels, titles, legend entries, annotations, colour-bar labels, offset texts), each as the rectangle the renderer
puts it in (rotated text as its rotated rectangle: the centre of ``Text.get_window_extent`` and the size of the same
text unrotated). It reports two kinds of :class:`Problem`:

* ``overlap``: two drawn texts whose rectangles intersect by more than :data:`TOLERANCE_PX` in depth (the separating
  axis test), e.g. column labels printed over each other or "StageStage III";
* ``outside``: a text that reaches more than :data:`TOLERANCE_PX` beyond the canvas (a cut legend).

:func:`jumpilc_core.viz.style.save_figure` runs it on every figure it saves while :data:`ENV` is set (``make
figures``, ``make tuning``, ``make smoke`` set it) and writes the result beside the PNG (``.legibility/<stem>.json``); ``python -m jumpilc_core.viz.legibility FIGURES`` gathers those into
``FIGURES/legibility.md`` and exits 1 when a figure has a problem. A PNG on disk cannot be measured again: the check
is of the figure object, at the moment it is saved. ``JUMPILC_LEGIBILITY=strict`` makes ``save_figure`` raise.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.figure import Figure
from matplotlib.text import Text

ENV = "JUMPILC_LEGIBILITY"
"""The environment variable that turns the check on in :func:`jumpilc_core.viz.style.save_figure`: "record" (check
and write the record), "strict" (and raise on a problem); unset, figures are saved unchecked (run folders' per-trial
reports, library use). ``make figures``, ``make tuning``, ``make smoke`` and the test suite's quick runs set it."""
TOLERANCE_PX = 1.0
"""How far (pixels at the saved dpi) two texts may intrude on each other, or a text beyond the canvas, unflagged."""
FOLDER = ".legibility"
"""Beside the saved figures: one JSON per figure, the result of :func:`check` at its saving."""


@dataclass(frozen=True)
class Problem:
    """One legibility problem: ``kind`` "overlap" (texts ``a`` and ``b``) or "outside" (text ``a``); ``px`` its
    depth in pixels."""

    kind: str
    a: str
    b: str
    px: float

    def __str__(self) -> str:
        if self.kind == "overlap":
            return f"{self.a!r} overlaps {self.b!r} by {self.px:.1f} px"
        return f"{self.a!r} reaches {self.px:.1f} px beyond the canvas"


@contextlib.contextmanager
def _recording(renderer) -> Iterator[list[Text]]:
    """The Text artists drawn on ``renderer`` inside the block (``Text.draw`` wrapped for that renderer only: the
    Agg renderer's ``draw_text`` names no artist for a text of several lines)."""
    drawn: list[Text] = []
    original = Text.draw

    def draw(self, r):
        if r is renderer and self.get_visible() and self.get_text().strip():
            drawn.append(self)
        return original(self, r)

    Text.draw = draw
    try:
        yield drawn
    finally:
        Text.draw = original


def _corners(t: Text, renderer) -> np.ndarray:
    """The 4 corners (pixels) of the rectangle text ``t`` is drawn in."""
    box = t.get_window_extent(renderer)
    angle = t.get_rotation() % 180.0
    if min(angle, 180.0 - angle) < 1e-6:
        return np.array([[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1]])
    rot = t.get_rotation()
    t.set_rotation(0.0)  # the same text unrotated gives the rectangle's size
    try:
        flat = t.get_window_extent(renderer)
    finally:
        t.set_rotation(rot)
    w, h = flat.width / 2, flat.height / 2
    c, s = np.cos(np.radians(rot)), np.sin(np.radians(rot))
    local = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
    return np.array([box.x0 + box.x1, box.y0 + box.y1]) / 2 + local @ np.array([[c, s], [-s, c]])


def _depth(p: np.ndarray, q: np.ndarray) -> float:
    """How deep two convex quadrilaterals intersect (pixels; <= 0: apart), by the separating axis test."""
    depth = np.inf
    for poly in (p, q):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            n = np.array([-edge[1], edge[0]])
            norm = np.hypot(*n)
            if norm == 0:
                continue
            n /= norm
            a, b = p @ n, q @ n
            depth = min(depth, min(a.max(), b.max()) - max(a.min(), b.min()))
    return float(depth)


def _name(t: Text) -> str:
    return " ".join(t.get_text().split())[:60]


def check(fig: Figure, dpi: float | None = None) -> list[Problem]:
    """The legibility problems of ``fig`` drawn at ``dpi`` (default the figure's): overlapping texts and texts
    beyond the canvas. The figure is drawn once (its layout engine runs), on a renderer of its own."""
    old_dpi = fig.dpi
    if dpi:
        fig.set_dpi(dpi)
    try:
        if fig.canvas is None or not hasattr(fig.canvas, "get_renderer"):
            FigureCanvasAgg(fig)
        w, h = fig.bbox.size
        renderer = RendererAgg(int(np.ceil(w)), int(np.ceil(h)), fig.dpi)
        with _recording(renderer) as texts:
            fig.draw(renderer)
        quads = [_corners(t, renderer) for t in texts]
    finally:
        if dpi:
            fig.set_dpi(old_dpi)
    out: list[Problem] = []
    for t, q in zip(texts, quads):
        beyond = max(-q[:, 0].min(), -q[:, 1].min(), q[:, 0].max() - w, q[:, 1].max() - h)
        if beyond > TOLERANCE_PX:
            out.append(Problem("outside", _name(t), "", round(float(beyond), 1)))
    lo, hi = np.array([q.min(axis=0) for q in quads]), np.array([q.max(axis=0) for q in quads])
    for i in range(len(quads)):
        for j in range(i + 1, len(quads)):
            if np.any(np.minimum(hi[i], hi[j]) - np.maximum(lo[i], lo[j]) <= TOLERANCE_PX):
                continue  # their bounding boxes are apart: so are they
            d = _depth(quads[i], quads[j])
            if d > TOLERANCE_PX:
                out.append(Problem("overlap", _name(texts[i]), _name(texts[j]), round(d, 1)))
    return out


def record(fig: Figure, path_png: str | Path, dpi: float | None = None) -> list[Problem]:
    """:func:`check` ``fig`` and write the result beside ``path_png`` (``.legibility/<stem>.json``)."""
    from ..io import files

    path_png = Path(path_png)
    problems = check(fig, dpi)
    files.atomic_write_json(path_png.parent / FOLDER / f"{path_png.stem}.json",
                            {"figure": path_png.name, "problems": [asdict(p) for p in problems]})
    return problems


def report(fig_dir: str | Path) -> tuple[str, int]:
    """``legibility.md`` for the figures in ``fig_dir`` (from their records) and how many figures have a problem.
    A PNG without a record (saved before this check existed, or by other code) is listed as not checked."""
    fig_dir = Path(fig_dir)
    L = ["Legibility of every figure when it was saved (`jumpilc_core.viz.legibility`: matplotlib's own text extents; "
         f"overlapping texts and texts beyond the canvas by more than {TOLERANCE_PX:g} px).", "",
         "| figure | problems |", "|---|---|"]
    bad = unchecked = 0
    for png in sorted(fig_dir.glob("*.png")):
        rec = fig_dir / FOLDER / f"{png.stem}.json"
        if not rec.is_file():
            unchecked += 1
            L.append(f"| {png.name} | not checked (no record: saved before the check, or not by save_figure) |")
            continue
        probs = [Problem(**p) for p in json.loads(rec.read_text())["problems"]]
        bad += bool(probs)
        shown = "; ".join(str(p) for p in probs[:4]) + (f"; and {len(probs) - 4} more" if len(probs) > 4 else "")
        L.append(f"| {png.name} | {len(probs)}{': ' + shown.replace('|', '/') if probs else ''} |")
    L.insert(2, f"{bad} figure(s) with a problem, {unchecked} not checked.\n")
    return "\n".join(L) + "\n", bad


def main(argv: list[str] | None = None) -> int:
    from ..io import files

    ap = argparse.ArgumentParser(prog="python -m jumpilc_core.viz.legibility", description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="?", default="figures", help="the folder of saved figures (default figures)")
    ap.add_argument("--strict", action="store_true", help="exit 1 also when a PNG has no record")
    ap.add_argument("--report-only", action="store_true", help="write legibility.md, print its count, exit 0")
    a = ap.parse_args(argv)
    md, bad = report(a.figures)
    files.atomic_write_bytes(Path(a.figures) / "legibility.md", md.encode())
    if a.report_only:
        print(f"{Path(a.figures) / 'legibility.md'}: {md.splitlines()[2]}")
        return 0
    print(md, end="")
    return 1 if bad or (a.strict and "not checked (" in md) else 0


if __name__ == "__main__":
    sys.exit(main())
