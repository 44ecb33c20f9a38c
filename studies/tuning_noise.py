"""The tuning study's own noise: how far a cost difference between two candidates moves when the plants move a little.

The tuning study (:mod:`jumpilc_core.experiments.tuning`) compares candidates by one number each, the cost of one run per tuning
task on one plant per task. A learning run is chaotic in its details (one bad landing more is 3, one trial more is
1), so two candidates that are equally good can differ by a few. This script measures by how much: it runs some
candidates on the tuning set's own plants (copy 0, as ``make tuning`` does) and on K seeded perturbed copies of every
plant of the study (:func:`jumpilc_core.experiments.tuning_set.perturbed`: trunk mass +-3 %, ground stiffness +-15 %, on the gap plant
joint friction +-30 %, the same draws for the 40 cm skill's plant, every task's and the gap plant's 40 cm jump), and
reports, for each candidate against the code's values, the cost difference on every copy. The spread (standard
deviation over the copies) of that difference is the noise of one comparison; pooled over the candidates it is
the study's noise, from which :data:`jumpilc_core.experiments.tuning_set.CHOICE_NOISE_PER_TASK` is set.

The candidates (:data:`CANDIDATES`) are the code's values, one other value each of the fields the fifteenth
session's harder tuning set moved (``docs/decisions.md``), and the knot QP (``ILCConfig.formulation = "knots"``); the tasks are the tuning set and, summed apart, that
set's two extra tasks (:data:`EXTRA_TASKS`: box (70, 35) cm from the 40 cm jump, box (45, 15) cm from scratch on the
tuning gap). Every task is a tuning task (none is a table's), so this chooses nothing on a table. ``--workers``: local
Dask workers (1: in this process; the results do not depend on it). Simulation; about 6 min on 2 workers at
``--copies 4`` with every candidate (each run folder is kept in ``--out`` and reused while the code is). Results:
``studies/results/tuning_noise.md`` (and ``noise.json`` in ``--out``).

    .venv/bin/python studies/tuning_noise.py [--copies 4] [--candidates base,lead0.04,...] [--out DIR] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments  # noqa: E402
from jumpilc_core.experiments import tuning, tuning_set  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

CANDIDATES = {"base": {}, "lead0.04": {"swing_lead": 0.04}, "kdl20": {"kd_land": 20.0}, "qu3e-7": {"qu": 3e-7},
              "ht5": {"history_trials": 5}, "hr40": {"history_ridge": 40.0}, "reach0.003": {"reach_margin": 0.003},
              "knee0.005": {"knee_margin": 0.005}, "s2_3": {"stage2_trials": 3}, "knots": {"formulation": "knots"}}
"""Candidates by name: changes on the code's values ("knots": the update's QP on the 10 ms knot grid, issue 40: not a
tuned value, a formulation whose difference from the 1 ms QP is measured against the other candidates' noise)."""
EXTRA_TASKS = (
    tuning_set.TuningTask("box (70, 35) cm from the 40 cm jump", 0.70, 0.35, "skill"),
    tuning_set.TuningTask("box (45, 15) cm from scratch, tuning gap", 0.45, 0.15, "reference", "box45x15", max_trials=20,
                      plant="tuning"),
)
"""The fifteenth session's two extra tuning tasks (their costs are summed apart)."""


PARTS = {"set": slice(0, len(tuning_set.TUNING_TASKS)), "extra": slice(len(tuning_set.TUNING_TASKS), None), "both": slice(None)}
"""The task columns of each sum: the tuning set, the extra tasks, all of them."""


def costs(out: Path, names: list[str], copies: int, workers: int) -> dict:
    """{name: [[cost per task (the tuning set's, then the extra tasks)] per copy]} over copies 0..copies."""
    cands = [CANDIDATES[n] for n in names]
    res = {n: [] for n in names}
    for copy in range(copies + 1):
        rows = tuning._candidates_run(out, cands, tuning_set.TUNING_TASKS + EXTRA_TASKS, workers, None, copy=copy)
        for n, row in zip(names, rows):
            res[n].append([r["cost"] for r in row["runs"]])
        print(f"copy {copy}: " + ", ".join(f"{n} {sum(res[n][-1][PARTS['set']])}+{sum(res[n][-1][PARTS['extra']])}"
                                           for n in names), flush=True)
    return res


def noise(res: dict, part: str) -> dict:
    """Per candidate against "base": the differences of the ``part`` sums per copy and their spread; the pooled
    spread."""
    sums = {n: np.array(r)[:, PARTS[part]].sum(axis=1) for n, r in res.items()}
    out = {n: {"differences": (c - sums["base"]).tolist(), "std": float((c - sums["base"]).std(ddof=1))}
           for n, c in sums.items() if n != "base"}
    out["pooled_std"] = float(np.sqrt(np.mean([v["std"] ** 2 for v in out.values()])))
    out["base_cost_std"] = float(sums["base"].std(ddof=1))
    return out


def per_task_noise(res: dict) -> float:
    """The pooled spread (std over copies) of one task's cost difference, candidate against "base", over every task
    and candidate: the noise of a sum over n tasks is about this times sqrt(n) where the tasks' noises are
    independent."""
    base = np.array(res["base"])  # copies x tasks
    d = np.concatenate([np.array(r) - base for n, r in res.items() if n != "base"], axis=1)
    return float(np.sqrt(np.mean(d.var(axis=0, ddof=1))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=4, help="perturbed copies besides the plants themselves")
    ap.add_argument("--candidates", default=",".join(CANDIDATES))
    ap.add_argument("--out", type=Path, default=None,
                    help="run folders (default: build/studies/tuning_noise/code-<code key>, reused while the code is)")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    a.out = a.out or results_file.BUILD / "tuning_noise" / f"code-{experiments.code_key()}"
    names = a.candidates.split(",")
    if names[0] != "base" or len(names) < 2:
        raise SystemExit(f"--candidates must start with 'base' (the code's values) and name another, got {names}")
    if a.copies < 1:
        raise SystemExit("--copies must be at least 1 (a spread needs two plants)")
    res = costs(a.out, names, a.copies, a.workers)
    report = {"costs": res, **{part: noise(res, part) for part in ("set", "extra", "both")},
              "per_task_std": per_task_noise(res)}
    for part in ("set", "extra", "both"):
        r = report[part]
        print(f"{part}: pooled std of a difference {r['pooled_std']:.1f}, of base's cost {r['base_cost_std']:.1f}; "
              + "; ".join(f"{n} {v['differences']} (std {v['std']:.1f})" for n, v in r.items() if isinstance(v, dict)))
    n = len(tuning_set.TUNING_TASKS)
    print(f"per task: std of a difference {report['per_task_std']:.2f}; times sqrt({n}) "
          f"{report['per_task_std'] * np.sqrt(n):.1f}")
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "noise.json").write_text(json.dumps(report, indent=1))
    results_file.write(__file__, __doc__, body(report, a.copies))


def body(report: dict, copies: int) -> str:
    """The results file's tables from :func:`main`'s report."""
    n, m = len(tuning_set.TUNING_TASKS), len(EXTRA_TASKS)
    label = {"set": f"the tuning set ({n} tasks)", "extra": f"the {m} extra tasks", "both": f"all {n + m} tasks"}
    out = [f"Cost differences, candidate minus the code's values (`base`), on copies 0-{copies} (0: the plants "
           "themselves); std: over the copies.", ""]
    for part in ("set", "extra", "both"):
        r = report[part]
        rows = [{"candidate": c, "changes": ", ".join(f"{k}={v}" for k, v in CANDIDATES[c].items()),
                 "differences per copy": ", ".join(f"{d:+g}" for d in v["differences"]), "std": round(v["std"], 2)}
                for c, v in r.items() if isinstance(v, dict)]
        out += [f"## Summed over {label[part]}", "", results_file.table(rows), "",
                f"Pooled std of a difference: {r['pooled_std']:.2f}; std of base's cost over the copies: "
                f"{r['base_cost_std']:.2f}.", ""]
    base = np.array(report["costs"]["base"])
    out += ["## Per task", "", f"Pooled std of one task's difference (over tasks and candidates): "
            f"{report['per_task_std']:.2f}; times sqrt({n}): {report['per_task_std'] * np.sqrt(n):.2f}.", "",
            "Base's cost per copy (tuning set + extra tasks): "
            + ", ".join(f"{int(b[:n].sum())} + {int(b[n:].sum())}" for b in base) + "."]
    return "\n".join(out)


if __name__ == "__main__":
    main()
