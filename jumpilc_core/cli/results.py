"""Result commands: ``sweep`` (a trials-to-target map over a grid) and ``report`` (tables, manifest).

Heavy modules are imported inside the ``run_*`` functions so that ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import logging
import sys
from contextlib import contextmanager
from pathlib import Path

from .args import COUNT, add_out_arg, add_robot_arg
from .output import print_json, progress


def build_sweep(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc sweep``."""
    p.add_argument("--skill", type=Path, required=True, metavar="SKILL.npz", help="the learned simple jump to start from")
    p.add_argument("--grid", type=Path, required=True, metavar="GRID.yaml",
                   help="targets and conditions: x_cm, z_cm, ground, payload_kg, max_trials (see data/grids/)")
    add_out_arg(p, "SWEEP", "sweep folder (resumed when rerun)")
    p.add_argument("--workers", type=COUNT, default=2, metavar="N", help="local Dask workers (default: %(default)s)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local cluster)")
    p.add_argument("--within", type=COUNT, default=10, metavar="K",
                   help="trial budget of the reachable envelope (default: %(default)s)")
    p.add_argument("--figure", type=Path, default=None, metavar="PNG",
                   help="heat map (PNG + PDF; default: SWEEP/generalisation_map.png)")
    add_robot_arg(p, builds=False)


def _cell_line(row: dict) -> str:
    """The line of one finished cell of ``jumpilc sweep``: which cell, and how its run ended."""
    where = (f"cell x {row['x_cm']:g} cm, z {row['z_cm']:g} cm, {row['ground']} ground, "
             f"payload {row['payload_kg']:g} kg")
    if row.get("error"):
        return f"{where}: error: {row['error']}"
    how = (f"reached at trial {row['reached_at']}" if row.get("reached_at")
           else f"not reached in {row['trials']} trials")
    bad = f", {row['bad_landings']} bad landings" if row.get("bad_landings") else ""
    return f"{where}: {how}{bad}"


@contextmanager
def _log_lines_to(bar):
    """The ``jumpilc`` loggers' INFO lines (the cells' trials) printed through the progress ``bar``.

    Replaces :func:`jumpilc_core.experiments.show_progress`'s stream for the ``with`` block (a
    console handler of it already installed is set aside meanwhile), without the "[i/n done]"
    lines of ``run_tasks``: the bar, or its plain lines, count the cells.
    """
    class Lines(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            try:
                bar.write(self.format(record))
            except Exception:  # noqa: BLE001 - a progress line must never stop the sweep
                self.handleError(record)

    root = logging.getLogger("jumpilc")
    handler = Lines()
    handler.setFormatter(logging.Formatter("%(message)s"))
    handler.addFilter(lambda r: not (r.name == "jumpilc.experiments" and r.funcName == "run_tasks"))
    handler._jumpilc = True  # experiments.show_progress adds no second one meanwhile
    aside = [h for h in root.handlers if getattr(h, "_jumpilc", False)]
    level = root.level
    for h in aside:
        root.removeHandler(h)
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    try:
        yield
    finally:
        root.removeHandler(handler)
        for h in aside:
            root.addHandler(h)
        root.setLevel(level)


def run_sweep(args: argparse.Namespace) -> int:
    """A trials-to-target map over a grid of targets and conditions; JSON summary with the envelope."""
    from .. import viz
    from ..experiments import sweep

    grids = sweep.load_grids(args.grid)
    if not args.skill.exists():
        raise FileNotFoundError(f"{args.skill}: no such skill (jumpilc skill export / jumpilc skill simple)")
    from .. import ilc

    ilc.Start.from_skill(args.skill, args.robot)  # the skill is for --robot (else an error naming both)
    with progress(len(sweep.cells_of(grids)), f"sweep {args.out.name}", "cell") as bar, _log_lines_to(bar):
        rows = sweep.sweep(args.skill, grids, args.out, workers=args.workers, scheduler=args.scheduler,
                           on_done=lambda done, total, row: bar.update(_cell_line(row)))
    png = viz.plot_generalisation_map(rows, args.figure or args.out / "generalisation_map.png",
                                        f"trials to target from {args.skill.stem} (MuJoCo simulation)")
    print_json({"cells": len(rows), "reached": sum(1 for r in rows if r.get("reached_at")),
                "errors": sum(1 for r in rows if r.get("error")), "csv": str(args.out / "generalisation_map.csv"),
                "figure": str(png), "envelope": sweep.envelope(rows, args.within)})
    return 0


def build_site(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc site``."""
    p.add_argument("--notebooks", type=Path, default=Path("build/notebooks"), metavar="DIR",
                   help="the executed notebooks of make figures (default: %(default)s)")
    p.add_argument("--figures", type=Path, default=Path("figures"), metavar="DIR",
                   help="the figures and their manifest.json (default: %(default)s)")
    add_out_arg(p, "SITE", "site folder (replaced): index.html, a page per paper figure and table, per notebook, figures/")


def run_site(args: argparse.Namespace) -> int:
    """The site (:mod:`jumpilc_core.report.site`): a page per paper figure and table, the notebooks; one JSON line."""
    from ..report import site

    index = site.build(args.out, args.notebooks, args.figures)
    print_json({"site": str(args.out), "index": str(index),
                "pages": sorted(p.name for p in args.out.glob("[0-9][0-9]_*.html"))})
    return 0


def build_report(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc report``."""
    p.add_argument("--results", type=Path, default=Path("build/results"), metavar="DIR",
                   help="the notebooks' result files (default: %(default)s)")
    p.add_argument("--notebooks", type=Path, default=None, metavar="DIR",
                   help="executed notebooks, for the manifest (e.g. build/notebooks; default: no manifest)")
    p.add_argument("--figures", type=Path, default=Path("figures"), metavar="DIR",
                   help="where the tables, paper_vs_ours.md and manifest.json go (default: %(default)s)")
    p.add_argument("--readme", type=Path, default=None, metavar="README.md",
                   help="also rewrite this README's generated blocks from the files they quote (default: none)")
    p.add_argument("--started", type=float, default=None, metavar="UNIX_S",
                   help="when make figures began (the Makefile passes it): timings.md then gives the whole run")
    p.add_argument("--setup-stamp", type=Path, default=None, metavar="FILE",
                   help="make setup's stamp (.venv/.stamp: the seconds the environment took), for timings.md")
    p.add_argument("--only", choices=("tuning",), default=None,
                   help="write only these files (tuning: tuning.md, tuning_qu.md, tuning.json; make tuning), leaving "
                        "the tables as they are (default: everything)")


def run_report(args: argparse.Namespace) -> int:
    """Tables I and II, paper_vs_ours.md and the manifest from the experiments' result files."""
    from .. import report

    if not args.results.is_dir():
        raise FileNotFoundError(f"{args.results}: no results folder (run the notebooks first: make figures)")
    if args.only == "tuning":
        paths = report.write_tuning(args.results, args.figures)
    else:
        paths = report.write_all(args.results, args.figures, args.notebooks, started=args.started,
                                 setup_stamp=args.setup_stamp)
    if args.readme is not None:
        from ..report import readme

        paths.append(readme.update(args.readme))
    print_json({"written": [str(p) for p in paths]})
    return 0


def build_clean_runs(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc clean-runs``."""
    p.add_argument("--root", type=Path, default=Path("build/experiments"), metavar="DIR",
                   help="the experiments' folder: its */code-<key>/ run folders are swept (default: %(default)s)")
    p.add_argument("--dry-run", action="store_true", help="list what would be removed and its size; remove nothing")
    p.add_argument("--warn-over", type=float, default=None, metavar="GB",
                   help="remove nothing; print one line to stderr if the other versions' run folders exceed GB "
                        "(make runs it before each notebook: a tuning study writes gigabytes per code version)")


def run_clean_runs(args: argparse.Namespace) -> int:
    """Remove the run folders of other code versions (every ``ROOT/*/code-<key>`` but the current key's)."""
    import shutil

    from .. import experiments

    if not args.root.is_dir():
        if args.warn_over is not None:  # nothing run yet: nothing to warn about
            return 0
        raise FileNotFoundError(f"{args.root}: no such folder (--root)")
    keep = f"code-{experiments.code_key()}"
    stale = sorted(p for p in args.root.glob("*/code-*") if p.is_dir() and p.name != keep)
    size = sum(f.stat().st_size for p in stale for f in p.rglob("*") if f.is_file())
    if args.warn_over is not None:
        if size > args.warn_over * 1e9:
            print(f"note: {size / 1e9:.1f} GB of run folders of other code versions under {args.root} "
                  f"({len(stale)} folders); make clean-runs removes them", file=sys.stderr)
        return 0
    if not args.dry_run:
        for p in stale:
            shutil.rmtree(p)
    print_json({"kept": keep, ("would_remove" if args.dry_run else "removed"): [str(p) for p in stale],
                "bytes": size, "dry_run": args.dry_run})
    return 0


def build_diagnose(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc diagnose``."""
    p.add_argument("run", type=Path, metavar="RUN",
                   help="a learning run folder (simulated or hardware): its summary.json and updates.json are read")
    p.add_argument("--last", type=COUNT, default=None, metavar="K",
                   help="trials at the end of the run (before the one that reached) over which a stall is measured "
                        "(default: jumpilc_core.analysis.response.LAST)")
    p.add_argument("--json", action="store_true", help="print the diagnosis as JSON instead of text")


def run_diagnose(args: argparse.Namespace) -> int:
    """Print why a run ends where it does: each update's asked and answered moves, the stalled components' causes."""
    from ..analysis import response

    for name in ("summary.json", "updates.json"):
        if not (args.run / name).is_file():
            raise FileNotFoundError(f"{args.run / name}: not found; RUN must be a learning run folder "
                                    "(jumpilc learn --out, jumpilc hw init, a notebook's run folder)")
    last = args.last or response.LAST
    if args.json:
        print_json({"stall": response.stall(args.run, last), "moves": response.moves(args.run)})
    else:
        print(response.run_text(args.run, last))
    return 0
