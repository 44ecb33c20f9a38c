"""The paper's numbers as parsed, the table writers, the Dask task runner and the experiment caches."""

import json
from pathlib import Path

import numpy as np
import pytest

from jumpilc_core import experiments, ilc, report
from jumpilc_core.io import files
from jumpilc_core.report import format, table2

SHARED = Path(__file__).resolve().parents[2] / "shared" / "paper" / "TARGETS.md"


def test_the_papers_numbers_parse_to_the_tables_of_the_paper():
    p = report.paper_numbers()
    assert len(p["table1"]) == 9 and len(p["table2"]) == 7
    soft = next(r for r in p["table1"] if r["case"] == "soft ground" and r["method"] == "proposed ILC")
    assert soft["errors"][20] == [0.5, 2.0, 0.5] and soft["bad_landings"] == 0 and soft["reached"]
    pay = next(r for r in p["table1"] if r["case"] == "2 kg payload" and r["method"] == "ILC-MPC")
    assert pay["errors"][5] == [2.0, 12.0, 90.0] and pay["bad_landings"] == 6 and not pay["reached"]
    assert [(r["task"], r["tag"], r["from_scratch"], r["from_skill"]) for r in p["table2"]][2] == \
        ("box (50, 20) cm", "Exp", 19, 9)
    assert len(p["other"]) == 6 and p["other"][3].startswith("SRB-MPC tracking")
    assert "62 %" in p["also"] and p["fixed"]["torque limit"].startswith("33.5 Nm")


def test_the_tasks_carry_the_papers_counts():
    p = {r["task"]: r for r in report.paper_numbers()["table2"]}
    for t in experiments.TABLE2_TASKS:
        assert (p[t.name]["from_scratch"], p[t.name]["from_skill"], p[t.name]["tag"]) == \
            (t.paper_from_scratch, t.paper_from_skill, t.paper_source), t.name
    assert [t.skill for t in experiments.TABLE2_TASKS] == ["lab_fwd40"] * 4 + ["lab_fwd60"] * 3


@pytest.mark.skipif(not SHARED.exists(), reason="the project's shared paper folder is not beside the checkout")
def test_our_copy_of_the_papers_numbers_is_verbatim():
    assert (report.PAPER.parent / "TARGETS.md").read_text() == SHARED.read_text()


def test_tables_without_results_say_not_run_and_never_show_the_paper_as_ours(tmp_path):
    paths = report.write_all(tmp_path / "none", tmp_path / "fig")
    assert {p.name for p in paths} == {"table1.csv", "table1.md", "table1.tex", "table2.csv", "table2.md",
                                       "table2.tex", "table2_detail.md", "paper_vs_ours.md", "table1_hard_ground.md",
                                       "findings.md", "claims.md", "calibration.md"}  # no surrogate_sources.md without its
    # results (calibration.md: the committed calibration, without its held-out rows)
    import csv

    rows = list(csv.DictReader((tmp_path / "fig" / "table1.csv").open()))
    ours = [r for r in rows if r["source"] != "paper"]
    assert len(ours) == 15 and all(r[f"trial {k}"] == "not run" for r in ours for k in report.TRIALS)
    md = (tmp_path / "fig" / "table1.md").read_text().splitlines()
    widths = {line.count(" | ") for line in md if line.startswith("| ")}
    assert len(widths) == 1  # every markdown row has the header's columns
    tex = (tmp_path / "fig" / "table1.tex").read_text()
    assert tex.count(r"\\") == 1 + 24 and r"\toprule" in tex and r"\midrule" in tex
    assert "not run" in (tmp_path / "fig" / "findings.md").read_text()  # no results: no claims


def test_markdown_cells_escape_bars():
    assert format._md(["a"], [["|x|"]]).splitlines()[2] == "| \\|x\\| |"


def test_run_tasks_on_an_existing_dask_cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        assert experiments.run_tasks(abs, [-3, 2, -1], scheduler=cluster.scheduler_address) == [3, 2, 1]
    assert experiments.run_tasks(abs, [-3, 2], workers=1) == [3, 2]  # no Dask at all


def test_code_key_follows_content(tmp_path):
    f = tmp_path / "x.txt"
    f.write_text("a")
    k1 = experiments.code_key((f,))
    assert experiments.code_key((f,)) == k1 and len(k1) == 12
    f.write_text("b")
    assert experiments.code_key((f,)) != k1 and experiments.code_key() not in (k1,)


def test_cached_skill_is_learned_once_per_code_and_trial_cap(tmp_path):
    cache, runs = tmp_path / "skills", tmp_path / "runs"
    p = experiments.cached_skill("fwd40", max_trials=1, cache=cache, runs=runs)
    info = experiments.skill_info(p)
    assert info["code_key"] == experiments.code_key() and info["max_trials"] == 1 and info["trial"] == 1
    before = p.stat().st_mtime_ns
    assert experiments.cached_skill("fwd40", max_trials=1, cache=cache, runs=runs) == p
    assert p.stat().st_mtime_ns == before  # reused, not relearned
    experiments.cached_skill("fwd40", max_trials=2, cache=cache, runs=runs)
    assert experiments.skill_info(p)["max_trials"] == 2
    run = runs / f"code-{experiments.code_key()}" / "simple_fwd40"
    assert len(json.loads((run / "summary.json").read_text())["trials"]) in (1, 2)


ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_quotes_only_current_generated_files():
    """Issue 13, fix 6: every results block of README.md is a verbatim copy of a file `jumpilc report` wrote."""
    from jumpilc_core.report import readme

    quoted = {path for path, _ in readme.blocks(ROOT / "README.md")}
    assert {"figures/table2.md", "figures/table1_hard_ground.md", "figures/findings.md", "figures/tuning_qu.md",
            "figures/timings.md"} <= quoted
    assert readme.stale_blocks(ROOT / "README.md") == []


def test_readme_update_rewrites_stale_blocks_and_names_a_missing_file(tmp_path):
    from jumpilc_core.report import readme

    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "t.md").write_text("| a |\n|---|\n| 2 |\n")
    text = "# x\n<!-- generated: figures/t.md -->\n| a |\n|---|\n| 1 |\n<!-- end generated -->\ntail\n"
    (tmp_path / "README.md").write_text(text)
    assert readme.stale_blocks(tmp_path / "README.md") == ["figures/t.md"]
    readme.update(tmp_path / "README.md")
    assert readme.stale_blocks(tmp_path / "README.md") == []
    assert (tmp_path / "README.md").read_text().endswith("| 2 |\n<!-- end generated -->\ntail\n")
    (tmp_path / "README.md").write_text(text.replace("t.md", "gone.md"))
    with pytest.raises(FileNotFoundError, match="gone.md"):
        readme.update(tmp_path / "README.md")


def test_qp_status_notes_count_what_was_not_a_plain_solve():
    counts = {"solved": 15, "band relaxed: 6 rows": 2, "band relaxed: 3 rows; solved by the other solver": 1,
              "almost solved, fully checked": 1}
    assert report.qp_note(counts) == "4 of 19 (3 band relaxed, 1 other solver, 1 almost solved)"
    assert report.qp_note({"solved": 3, "failed": 1}, {"after_trial": 4}) == "1 of 4 (1 failed); stopped after trial 4"
    assert report.qp_note({"solved": 7}) == "0 of 7"


def test_committed_references_are_current():
    """The digests in data/references/ match the current TO code and robot, so make figures re-solves nothing."""
    from jumpilc_core import to
    from jumpilc_core.experiments import other_robots
    from jumpilc_core.model import robot

    refs = sorted(p for p in (ROOT / "data" / "references").glob("*.npz") if not p.name.startswith("lab"))
    assert len(refs) == 9  # (the lab's files: test_mat_reference; the plans on the lab's model: test_lab_model)
    for p in refs:
        meta = json.loads(p.with_suffix(".json").read_text())
        task, cfg = to.JumpTask(**meta["task"]), to.TOConfig(**meta["config"])
        assert to.Reference.load(p).meta["digest"] == meta["digest"]
        assert meta["digest"] == to.reference_digest(task, cfg, robot.RobotParams.default()), \
            f"{p.name} is stale: make references (and commit it)"
    for name in ("go1", "go2"):  # notebook 08's, made by other_robots.references
        refs = sorted((ROOT / "data" / "references" / name).glob("*.npz"))
        assert [p.stem for p in refs] == sorted(t for t, _, _ in other_robots.TASKS)
        for p in refs:
            meta = json.loads(p.with_suffix(".json").read_text())
            task, cfg = to.JumpTask(**meta["task"]), to.TOConfig(**meta["config"])
            assert meta["robot"]["name"] == name
            assert meta["digest"] == to.reference_digest(task, cfg, robot.RobotParams.load(name)), \
                f"{name}/{p.name} is stale: run notebook 08 (make figures) and commit it"


def test_the_committed_lab_references_are_the_lab_files_converted_by_today_s_importer():
    """Issue 41: the lab's references the tables start from, and the tuning set's, are committed (a clone without
    ../shared runs them); each is what `jumpilc reference import` makes of the lab's file today (checked where the lab's files are here)."""
    from jumpilc_core import to
    from jumpilc_core.experiments import references, tuning_set
    from jumpilc_core.to import mat_import

    lab = {p.stem: p for p in (ROOT / "data" / "references").glob("lab_*.npz")}
    assert set(lab) == {"lab_fwd40", "lab_fwd60", "lab_box60x20", *tuning_set.LAB_TUNING_REFERENCES}
    for name, p in lab.items():
        ref = to.Reference.load(p)
        assert ref.meta["source"]["kind"] == "matlab (DRCL-USC layout)"
        mat = references.LAB_REFERENCES / Path(ref.meta["source"]["file"]).name
        if not mat.exists():
            continue
        again = mat_import.from_mat(mat)
        assert again.meta["digest"] == ref.meta["digest"], f"{p.name}: the lab's file changed: make lab-references"
        assert np.array_equal(again.body, ref.body) and np.array_equal(again.f, ref.f), \
            f"{p.name} is stale: make -B lab-references (and commit it)"


def test_the_committed_target_references_cover_the_map_and_are_current(monkeypatch):
    """Issue 40: every target of the generalisation map has a current reference (or a current record of its TO's
    failure) in data/references or its committed cache data/references/solved (make map-references), so that make
    figures solves none of them; a file there of another digest is stale."""
    import re

    from jumpilc_core import ilc, to
    from jumpilc_core.experiments import sweep
    from jumpilc_core.ilc import transfer
    from jumpilc_core.model import robot

    params = robot.RobotParams.default()
    cfg = to.TOConfig().for_robot(params)
    assert transfer.CACHE == ROOT / "data" / "references" / "solved"

    def digest(x_cm, z_cm):
        return to.reference_digest(to.JumpTask(x=x_cm / 100, z=z_cm / 100), cfg, params)

    for p in sorted(transfer.CACHE.glob("*")):  # each file: a reference or a failure record of the code's TO
        m = re.fullmatch(r"(fwd|box)(\d+)(?:x(\d+))?\.(npz|json|failed\.json)", p.name)
        assert m, f"{p.name}: not a target file of the map's cache"
        x, z = int(m[2]), int(m[3] or 0)
        recorded = (files.read_json(p)["digest"] if m[4] == "failed.json" else
                    to.Reference.load(p).meta["digest"] if m[4] == "npz" else json.loads(p.read_text())["digest"])
        assert recorded == digest(x, z), f"{p.name} is stale: make map-references (and commit it)"
    def no_solve(*args, **kwargs):
        raise AssertionError(f"make figures would solve the TO of {args}: make map-references (and commit it)")

    monkeypatch.setattr(to, "reference", no_solve)
    grids = sweep.load_grids(ROOT / "data" / "grids" / "generalisation.yaml")
    for x, z in sorted({(c.x, c.z) for c, _ in sweep.cells_of(grids)}):
        try:
            path = transfer.target_reference(ilc.Target(x, z), params, cfg)
        except RuntimeError as exc:
            assert str(transfer.CACHE) in str(exc)  # a recorded failure of the cache's, not a new solve
            continue
        assert path.parent in (transfer.REFERENCES, transfer.CACHE), f"{path}: not committed"


def test_tuning_choice_is_stated_from_the_saved_study_when_make_figures_did_not_run_it(tmp_path):
    """A fresh clone's `make figures` does not rerun the 30 min study; findings quote its saved tuning.json."""
    from jumpilc_core.io import files
    from jumpilc_core.report import findings

    saved = files.atomic_write_json(tmp_path / "tuning.json", {"chosen": {
        "ilc": {"qu": 3e-08, "stance_trust": 0.2}, "pd_ilc": {"lp": 20.0, "ld": 0.05},
        "mpc": {"position_weight": 1000.0, "r": 0.0001}}})
    (line,) = findings.tuning_claims({}, saved)
    assert "qu = 3e-08, stance_trust = 0.2" in line and "L_p = 20, L_d = 0.05" in line and "R = 0.0001" in line
    assert findings.tuning_claims({}) == [] and findings.tuning_claims({}, tmp_path / "absent.json") == []
    study = {"00_tuning": {"tuning": {"quick": False, "ilc": {"chosen": {"qu": 1e-06}},
                                      "pd_ilc": {"chosen": {"lp": 5.0, "ld": 0.1}},
                                      "mpc": {"chosen": {"position_weight": 10.0, "r": 0.01}}}}}
    assert "qu = 1e-06" in findings.tuning_claims(study, saved)[0]  # this build's study comes first


def test_lab_reference_table_is_written_from_notebook_01s_rows():
    from jumpilc_core import report

    assert report.lab_references_md({}) is None
    row = {"task": "forward 40 cm", "source": "lab (DRCL-USC TO, MATLAB)", "all_leg_s": 0.494, "rear_leg_s": 0.302,
           "flight_s": 0.403, "takeoff_vx_mps": 0.99, "takeoff_vz_mps": 1.46, "peak_rear_fz_n": 207.8,
           "max_abs_torque_nm": 29.31, "max_abs_voltage_v": 20.92, "max_friction_ratio": 0.4}
    md = report.lab_references_md({"01_references": {"lab_comparison": [row]}})
    assert "| forward 40 cm | lab (DRCL-USC TO, MATLAB) | 0.494 / 0.302 / 0.403 | 0.99, 1.46 | 208 | 29.3 |" in md
    assert "max \\|torque\\| per motor" in md and "33.5 N m and 21.5 V" in md


def test_make_figures_progress_lines_give_the_estimate_and_the_elapsed_time(tmp_path):
    """Issue 18: one line per notebook, with last run's duration as the estimate and what is left after it."""
    from jumpilc_core.report import progress

    t = tmp_path / "timings.md"
    t.write_text("| notebook | duration (min) |\n|---|---|\n| notebooks/05_simple_to_hard.ipynb | 0.6 |\n"
                 "| notebooks/06_hardware_logs.ipynb | 4.0 |\n| all | 4.6 |\n")
    assert progress.last_durations(t) == {"05_simple_to_hard": 0.6, "06_hardware_logs": 4.0}
    order = ["05_simple_to_hard", "06_hardware_logs", "07_generalisation_map"]
    line = progress.progress_line("05_simple_to_hard", "start", order, tmp_path, t)
    assert "05_simple_to_hard: started (about 0.6 min last time; at most about 4.6 min left" in line
    assert progress.progress_line("05_simple_to_hard", "done", order, tmp_path, t).endswith("done in 0.0 min")
    assert "no estimate" in progress.progress_line("07_generalisation_map", "start", order, tmp_path, t)
    assert progress.disk_note(tmp_path / "not" / "yet", low_gb=0.0) == ""
    assert progress.disk_note(tmp_path, low_gb=1e12).startswith("; LOW DISK: ")  # a petabyte: always short of it


def test_timings_give_the_whole_make_figures_and_say_whether_it_was_a_clean_build(tmp_path):
    """Issue 40: timings.md gives the whole run from the time make began; clean only when the environment was made
    in this run (its stamp newer than the start, holding its seconds) and every notebook was executed in it."""
    import json
    from datetime import datetime, timezone
    from jumpilc_core.report import manifest, progress

    nbs = tmp_path / "nb"
    nbs.mkdir()
    t0 = 1_800_000_000.0

    def notebook(name, start_offset, duration):
        start = datetime.fromtimestamp(t0 + start_offset, timezone.utc).replace(tzinfo=None).isoformat()
        (nbs / name).write_text(json.dumps({"cells": [], "metadata": {"papermill": {
            "start_time": start, "end_time": start, "duration": duration, "exception": None}}}))

    notebook("01_a.ipynb", 200, 60.0)
    notebook("02_b.ipynb", 300, 120.0)
    stamp = tmp_path / ".stamp"
    stamp.write_text("150 s: make setup (started with this make)\n")
    import os
    os.utime(stamp, (t0 + 150, t0 + 150))
    md = manifest.timings_md(nbs, started=t0, setup_stamp=stamp, now=t0 + 600)
    assert "| notebooks, all | 3.0 |" in md and "| environment (`make setup`: packages, kernel, numba cache) | 2.5 |" in md
    assert "| the rest (references, skills, demo, this report) | 4.5 |" in md
    assert "**10.0**" in md and "a clean build" in md and "not a clean build" not in md
    os.utime(stamp, (t0 - 10, t0 - 10))  # the environment was there before this make
    md = manifest.timings_md(nbs, started=t0, setup_stamp=stamp, now=t0 + 600)
    assert "not a clean build: the environment was made earlier" in md and "environment (" not in md
    os.utime(stamp, (t0 + 0.4, t0 + 0.4))  # `make setup && make figures`: the stamp written as this make began
    md = manifest.timings_md(nbs, started=t0, setup_stamp=stamp, now=t0 + 600)
    assert "not a clean build: the environment was made earlier" in md and "| the rest (" in md and "| -" not in md
    notebook("03_c.ipynb", -1000, 30.0)  # a notebook kept from an earlier run
    md = manifest.timings_md(nbs, started=t0, setup_stamp=stamp, now=t0 + 600)
    assert "some notebooks were executed in an earlier run" in md and "the rest (" not in md
    (tmp_path / "timings.md").write_text(md)
    assert progress.last_durations(tmp_path / "timings.md") == {"01_a": 1.0, "02_b": 2.0, "03_c": 0.5}


def test_the_tables_give_the_papers_bad_landing_count_beside_ours():
    """Table II's detail and Table I carry both counts: ours (tipped over after touch-down) and the paper's
    (landing angle above 70 deg), with the trials; Table I's paper row fills only the paper's count."""
    from jumpilc_core import report

    run = {"errors": [[-5.0, -3.0, 9.0], [0.5, 1.0, 1.0]], "end_z_m": [0.5, 0.5], "crash_trials": [],
           "bad_landings": 1, "bad_landing_angle_trials": [], "reached_at": 2, "trials": 2}
    row = table2._detail({"task": "box (60, 30) cm", "z": 0.3}, run, "simulation", "from scratch", (1.0, 2.0))
    hd, _ = report.table2_detail_rows({}, report.paper_numbers())
    assert len(row) == len(hd)
    assert row[hd.index("bad landings (tipped over after touch-down)")] == 1
    assert row[hd.index("landing angle above 70° (the paper's count)")] == "0"
    run2 = {**run, "bad_landing_angle_trials": [1, 4]}
    assert table2._detail({"task": "x", "z": 0.0}, run2, "p", "s", (1.0, 2.0))[7] == "2 (trials 1, 4)"
    assert table2._detail({"task": "x", "z": 0.0}, {k: v for k, v in run.items() if k != "bad_landing_angle_trials"},
                          "p", "s", (1.0, 2.0))[7] == "—"  # a result file from before the field: not invented
    h1, rows1 = report.table1_rows({}, report.paper_numbers())
    i = h1.index("landing angle above 70° (the paper's count)")
    paper_row = next(r for r in rows1 if r[2] == "paper" and r[1] == "ILC-MPC" and r[0] == "soft ground")
    assert paper_row[i] == 3 and paper_row[i - 1] == "—" and all(len(r) == len(h1) for r in rows1)


def test_table_ii_gives_the_papers_protocol_first_and_ours_beside_it_with_the_populations():
    """Issue 41, item 5: per start the paper's protocol run by our learner (from scratch its stages, from the simple
    jump the skill's own command), then ours with what it adds; a start with copies shows its population in
    brackets; without the paper's protocol runs the table keeps our columns only."""
    from jumpilc_core import report
    from jumpilc_core.experiments import regimes

    paper = report.paper_numbers()
    run = lambda k: {"reached_at": k, "trials": k, "errors": [[0.0, 0.0, 0.0]] * k, "bad_landings": 0}  # noqa: E731
    pop = regimes.population([{"reached_at": k, "trials_run": k or 20, "bad_landings": 0, "all_errors": []}
                              for k in (4, 5, 5, 6, None)], 20)
    rows = [{"task": p["task"], "max_trials": 20, "from_scratch": run(7), "from_skill": run(2),
             "from_skill_paper": run(5), "from_scratch_paper": run(12), "population": {"from_skill_paper": pop}}
            for p in paper["table2"]]
    res = {"05_simple_to_hard": {"table2": rows}}
    h, body = report.table2_rows(res, paper)
    col = h.index("from the simple jump: ours (sim), the paper's protocol: the skill's own command")
    assert h[col - 1] == "from the simple jump: paper"
    assert h[col + 1] == "from the simple jump: ours (sim) + a new TO, the skill's correction, the skill prior"
    assert all(r[col] == "5 (median 5 [IQR 4.75-5.25], 4 of 5 reached)" and r[col + 1] == "2" for r in body)
    s = h.index("from scratch: ours (sim), the paper's stages 5 / 5")
    c = ilc.ILCConfig()
    assert h[s + 1] == f"from scratch: ours (sim), our stages {c.stage1_trials} / {c.stage2_trials}" and all(r[s] == "12" for r in body)
    hd, detail = report.table2_detail_rows(res, paper)
    starts = [r[1] for r in detail]
    assert starts.count("from the simple jump, the paper's protocol") == len(paper["table2"])
    for r in rows:
        r.pop("from_skill_paper")
        r.pop("from_scratch_paper")
    h_old, _ = report.table2_rows(res, paper)
    assert not any("the paper's" in x for x in h_old) and len(h_old) == len(h) - 2


def test_make_tunings_report_writes_only_the_studys_files_and_leaves_the_tables(tmp_path, monkeypatch):
    """`make tuning` on a fresh clone (no other notebook run) must not turn the tables into "not run"."""
    from jumpilc_core import cli
    from jumpilc_core.experiments import tuning
    from jumpilc_core.io import files
    from jumpilc_core.report import tuning as tuning_tables

    monkeypatch.setattr(tuning_tables, "markdown", lambda t: f"md {t['ilc']['chosen']['qu']}\n")
    monkeypatch.setattr(tuning_tables, "qu_markdown", lambda t: "qu\n")
    monkeypatch.setattr(tuning, "summary", lambda t: {"chosen": t["ilc"]["chosen"]})
    results, figs = tmp_path / "results", tmp_path / "figures"
    files.atomic_write_json(results / "00_tuning.json", {"tuning": {"quick": True, "ilc": {"chosen": {"qu": 1e-6}}}})
    with pytest.raises(FileNotFoundError, match="00_tuning.json"):  # a smoke run is not a study
        report.write_tuning(results, figs)
    files.atomic_write_json(results / "00_tuning.json", {"tuning": {"quick": False, "ilc": {"chosen": {"qu": 1e-6}}}},
                            overwrite=True)
    (figs / "table2.md").write_text("the last make figures' table\n")
    assert cli.main(["report", "--only", "tuning", "--results", str(results), "--figures", str(figs)]) == 0
    assert sorted(p.name for p in figs.iterdir()) == ["table2.md", "tuning.json", "tuning.md", "tuning_qu.md"]
    assert (figs / "tuning.md").read_text() == "md 1e-06\n"
    assert (figs / "table2.md").read_text() == "the last make figures' table\n"


def test_table2_caption_names_every_transfer_the_learner_has():
    """The caption's start sentence comes from ``ILCConfig.transfer``; every value has its text."""
    from jumpilc_core.ilc.config import TRANSFERS

    assert set(report.TRANSFER_TEXT) == set(TRANSFERS)


def test_table2_says_whether_the_simple_jumps_it_starts_from_were_reached():
    from jumpilc_core.report.table2 import skills_note

    res = {"05_simple_to_hard": {"skills": {"lab_fwd40": {"reached_at": 5, "max_trials": 20}}},
           "06_hardware_logs": {"story_paper": {"surrogate": {"reached_at": None, "trials": 20}},
                                "hardware_regime": [{"kind": "sim_skill", "reached_at": 4}, {"kind": "sim_skill"},
                                                    {"kind": "scratch", "reached_at": 9}]}}
    note = skills_note(res)
    assert "sim lab_fwd40: reached at trial 5" in note
    assert "paper surrogate's forward 40 cm: not reached in 20 trials (its best trial)" in note
    assert "reached on 1 of 2 copies" in note
    assert skills_note({}) == ""
