"""The generalisation sweep: grids, cells on a local Dask cluster, resuming, the map and its envelope."""

import json

import pytest

from jumpilc_core import experiments, viz
from jumpilc_core.experiments import sweep


def test_grid_axes_ranges_and_errors(tmp_path):
    (g,) = sweep.load_grids({"x_cm": {"start": 30, "stop": 50, "step": 10}, "z_cm": [0, 20], "ground": ["soft", [5e3, 1e3]],
                             "payload_kg": 2, "max_trials": 4})
    assert g.x_cm == (30.0, 40.0, 50.0) and g.z_cm == (0.0, 20.0) and g.max_trials == 4
    cells = g.cells()
    assert len(cells) == 12 and cells[0].id == "x030_z000_soft_p2" and cells[-1].id == "x050_z020_K5000_D1000_p2"
    assert cells[-1].ground.stiffness == 5e3 and cells[-1].z == pytest.approx(0.2)
    two = sweep.load_grids({"max_trials": 7, "grids": [{"x_cm": [40, 50]}, {"x_cm": [50, 60], "max_trials": 3}]})
    both = sweep.cells_of(two)
    assert [(c.id, cap) for c, cap in both] == [("x040_z000_hard_p0", 7), ("x050_z000_hard_p0", 7),
                                                ("x060_z000_hard_p0", 3)]  # each cell once
    bad = tmp_path / "bad.yaml"
    bad.write_text("x_cm: [40]\nground: [mud]\n")
    with pytest.raises(ValueError, match="bad.yaml: ground must be"):
        sweep.load_grids(bad)
    for d, msg in (({"z_cm": 0}, "x_cm is required"), ({"x_cm": [40], "speed": 1}, "unknown keys"),
                   ({"x_cm": {"start": 40}}, "start, stop and step"), ({"x_cm": [-1]}, "x_cm > 0")):
        with pytest.raises(ValueError, match=msg):
            sweep.load_grids(d)


def test_envelope_of_synthetic_rows():
    rows = [dict(ground="hard", payload_kg=0.0, x_cm=x, z_cm=z, reached_at=k, bad_landings=b, bad_landing_angles=a,
                 max_trials=10)
            for x, z, k, b, a in ((40, 0, 3, 0, 0), (60, 0, 11, 0, 0), (50, 20, 8, 1, 0), (70, 0, None, 2, 1),
                                  (55, 0, 10, 0, 0))]
    env = sweep.envelope(rows, within=10)["hard, payload 0 kg"]
    assert env == {"cells": 5, "reached_within": 3, "within_trials": 10, "largest_x_cm_flat": 55,
                   "largest_x_cm_any_height": 55, "largest_z_cm": 20, "bad_landing_cells": 2,
                   "bad_landing_angle_cells": 1}


def test_tiny_sweep_on_a_local_dask_cluster_resumes_without_rerunning(tmp_path):
    skill = experiments.simple_skill(tmp_path, "fwd40", 2)
    grids = sweep.load_grids(experiments.ROOT / "data" / "grids" / "tiny.yaml")
    rows = sweep.sweep(skill, grids, tmp_path / "sw", workers=2)
    assert [r["cell"] for r in rows] == ["x045_z000_hard_p0", "x050_z000_hard_p0", "x045_z010_hard_p0", "x050_z010_hard_p0"]
    for r in rows:  # each row is its run folder's summary
        s = json.loads((tmp_path / "sw" / "cells" / r["cell"] / "summary.json").read_text())
        assert r["reached_at"] == s["reached_at_trial"] and r["trials"] == len(s["trials"]) <= 3
        assert r["final_e_x_cm"] == pytest.approx(s["trials"][-1]["e_x_cm"])
        assert s["target"]["z"] == pytest.approx(r["z_cm"] / 100)
    logs = sorted((tmp_path / "sw").rglob("trial_*.npz"))
    stamp = {p: p.stat().st_mtime_ns for p in logs}
    again = sweep.sweep(skill, grids, tmp_path / "sw", workers=1)
    assert again == rows and {p: p.stat().st_mtime_ns for p in logs} == stamp  # read back, nothing rerun
    csv_lines = (tmp_path / "sw" / "generalisation_map.csv").read_text().splitlines()
    assert len(csv_lines) == 5
    png = viz.plot_generalisation_map(rows, tmp_path / "map.png", "tiny")
    assert png.stat().st_size > 10_000 and png.with_suffix(".pdf").exists()
    other = experiments.simple_skill(tmp_path / "b", "fwd40", 1)
    with pytest.raises(ValueError, match="another skill"):
        sweep.sweep(other, grids, tmp_path / "sw", workers=1)
    with pytest.raises(ValueError, match="'knots' QP, not '1ms'"):  # a folder holds one formulation of the update
        sweep.sweep(skill, grids, tmp_path / "sw", workers=1, formulation="1ms")


def test_a_task_whose_worker_dies_is_recomputed(tmp_path):
    """The first attempt kills its worker process; Dask reruns the task on a fresh worker."""
    import os

    die_once = lambda p: ((os.path.exists(p) or open(p, "w").close()) and p) or os._exit(1)  # noqa: E731
    marks = [str(tmp_path / f"m{i}") for i in range(2)]
    assert experiments.run_tasks(die_once, marks, workers=2) == marks
