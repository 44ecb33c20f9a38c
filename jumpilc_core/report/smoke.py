"""``make smoke``: the kick-the-tires subset, one experiment notebook per paper experiment in quick mode.

Each notebook's parameters cell has a ``quick`` switch (few trials and tasks, its own simple jumps learned in a few
trials); :func:`run` executes :data:`SMOKE` that way with Papermill, two kernels at a time, into ``OUT`` (executed
notebooks, figures, result rows and run folders all there, never into ``figures/``), then ``jumpilc report`` builds
the tables from those rows. :func:`problems` checks what a reader would check first: every notebook wrote figures
and results marked quick, none raised, the tables exist and name simulation. ``OUT/smoke.md`` gives the minutes.

The numbers a smoke run prints are not the paper's and not ``make figures``': 2-3 trials a run, to show the code
runs end to end on a fresh clone. ``tests/test_notebooks.py`` runs every notebook (00-08) through :func:`run`.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..io import files
from ..viz.legibility import ENV

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
SMOKE = ("01_references", "02_ground_uncertainty", "04_mpc_vs_ilc", "05_simple_to_hard", "06_hardware_logs",
         "07_generalisation_map", "08_other_robots")
"""One notebook per experiment: the references (Fig. 2 inputs), Table I (02; 03 is the same learners with a payload),
Fig. 7 (04), Table II and Fig. 8/11 (05), the hardware surrogate (06, Fig. 1/9/10), the generalisation map (07) and the
other robots (08). The tuning study (00) is left out: it chooses values, it reproduces no claim."""
SLOWEST = ("00_tuning", "06_hardware_logs")
"""Started first (the others fill the second kernel slot meanwhile)."""
BUDGET_MIN = 3.0
"""The stated time of ``make smoke`` on a 2-core machine (the README's "Reproduce a claim")."""


def parameters(name: str) -> dict:
    """The literals of notebook ``name``'s parameters cell."""
    nb = json.loads((NOTEBOOKS / f"{name}.ipynb").read_text())
    cell = next(c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", []))
    ns: dict = {}
    exec("".join(cell["source"]), {}, ns)  # literals only (tests/test_notebooks.py checks it)
    return ns


def _kernel() -> str:
    from jupyter_client.kernelspec import KernelSpecManager

    return "jumpilc" if "jumpilc" in KernelSpecManager().find_kernel_specs() else "python3"


@contextlib.contextmanager
def _recording_legibility():
    """``JUMPILC_LEGIBILITY=record`` for the block (the notebooks' figures measured as they are saved), unless the
    caller asked for more; the environment as it was afterwards."""
    old = os.environ.get(ENV)
    os.environ[ENV] = old or "record"
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = old


def run(out: str | Path, names: tuple[str, ...] = SMOKE, jobs: int = 2) -> dict[str, float]:
    """Execute ``names`` in quick mode into ``out`` (``executed/``, ``figures/``, ``results/``, a run folder per
    notebook), ``jobs`` kernels at a time, then the report; the seconds each notebook took."""
    import papermill as pm

    from . import write_all  # (here: the package imports this module's neighbour reproduce)

    out = Path(out).resolve()
    fig, res, executed = out / "figures", out / "results", out / "executed"
    executed.mkdir(parents=True, exist_ok=True)
    kernel, took = _kernel(), {}

    def one(name: str) -> None:
        params = {"quick": True, "out": str(out / name), "figures": str(fig), "results": str(res)}
        if "workers" in parameters(name):
            params["workers"] = 1  # in the kernel's process: the kernels already fill the cores
        t0 = time.monotonic()
        pm.execute_notebook(str(NOTEBOOKS / f"{name}.ipynb"), str(executed / f"{name}.ipynb"), parameters=params,
                            kernel_name=kernel, progress_bar=False, cwd=str(ROOT))
        took[name] = time.monotonic() - t0
        print(f"[make smoke] {name}: done in {took[name] / 60:.1f} min", flush=True)

    with _recording_legibility(), ThreadPoolExecutor(jobs) as pool:  # the kernels inherit the environment
        list(pool.map(one, sorted(names, key=lambda n: n not in SLOWEST)))
    write_all(res, fig, executed)
    return took


def problems(out: str | Path, names: tuple[str, ...] = SMOKE) -> list[str]:
    """What is wrong with a smoke run in ``out`` (empty: it passed)."""
    out, bad = Path(out), []
    fig = out / "figures"
    for name in names:
        pattern = "generalisation_map.png" if name.startswith("07") else f"{name[:2]}_*.png"
        if not list(fig.glob(pattern)):
            bad.append(f"{name}: wrote no figure ({pattern})")
        res_path = out / "results" / f"{name}.json"
        if not res_path.is_file():
            bad.append(f"{name}: no result rows ({res_path})")
        elif json.loads(res_path.read_text()).get("quick") is not True:
            bad.append(f"{name}: its results are not marked quick")
        nb = out / "executed" / f"{name}.ipynb"
        if not nb.is_file() or "Traceback" in nb.read_text():
            bad.append(f"{name}: not executed cleanly ({nb})")
    for table in ("table1.md", "table2.md", "paper_vs_ours.md"):
        path = fig / table
        if not path.is_file() or "simulation" not in path.read_text().lower():
            bad.append(f"{table}: missing or not labelled simulation")
    return bad


def summary_md(took: dict[str, float], total_s: float, bad: list[str]) -> str:
    """``smoke.md``: minutes per notebook and in all, against :data:`BUDGET_MIN`, and the problems found."""
    L = ["Durations of the last `make smoke` (quick mode: 2-3 trials a run, simulation; not the paper's numbers and "
         "not `make figures`').", "", "| notebook | duration (min) |", "|---|---|"]
    L += [f"| {n} | {s / 60:.1f} |" for n, s in sorted(took.items())]
    L.append(f"| **`make smoke`, all (budget {BUDGET_MIN:.0f} min)** | **{total_s / 60:.1f}** |")
    L += ["", "passed" if not bad else "FAILED:\n" + "\n".join(f"- {b}" for b in bad)]
    return "\n".join(L) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m jumpilc_core.report.smoke", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/smoke", help="where everything goes (default build/smoke)")
    ap.add_argument("--only", nargs="*", default=None, help="a subset of the smoke notebooks")
    ap.add_argument("--jobs", type=int, default=2, help="kernels at a time (default 2)")
    a = ap.parse_args(argv)
    names = tuple(a.only) if a.only else SMOKE
    unknown = [n for n in names if not (NOTEBOOKS / f"{n}.ipynb").is_file()]
    if unknown:
        ap.error(f"no such notebook: {', '.join(unknown)}")
    t0 = time.monotonic()
    took = run(a.out, names, a.jobs)
    total = time.monotonic() - t0
    bad = problems(a.out, names)
    md = summary_md(took, total, bad)
    from ..viz import legibility  # the figures' text as measured when saved (not a failure of the smoke run)

    leg, _ = legibility.report(Path(a.out) / "figures")
    files.atomic_write_bytes(Path(a.out) / "figures" / "legibility.md", leg.encode(), overwrite=True)
    md += f"\nLegibility (`{Path(a.out) / 'figures' / 'legibility.md'}`): {leg.splitlines()[2]}\n"
    files.atomic_write_bytes(Path(a.out) / "smoke.md", md.encode(), overwrite=True)
    print(md, end="")
    if total / 60 > BUDGET_MIN:
        print(f"[make smoke] note: {total / 60:.1f} min, over the stated {BUDGET_MIN:.0f} min (a slower or busy machine?)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
