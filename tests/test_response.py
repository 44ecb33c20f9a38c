"""Why a run stalls (jumpilc_core.analysis.response), on run folders whose plant answers are known by construction."""

import json

import numpy as np
import pytest

from jumpilc_core.analysis import response
from jumpilc_core.cli import main

TOL = {"x_cm": 1.0, "z_cm": 2.0, "theta_deg": 2.0}


def _run(tmp_path, name: str, n: int = 10, x_gain: float = 0.1, reached_at=None, bad=(2,)):
    """A run folder of n trials: x starts 4 cm short and each update asks for all of it (its model expecting 0 left)
    while the plant gives ``x_gain`` of the ask; z starts 4 cm low and each update asks for 0.5 cm, its model expecting
    the rest to stay (the learner's step falls short); the plant gives the first ask, then none; pitch stays within
    its tolerance."""
    run = tmp_path / name
    run.mkdir()
    ex, ez, rows, reports = -4.0, -4.0, [], {}
    for k in range(1, n + 1):
        rows.append({"k": k, "stage": 3, "e_x_cm": ex, "e_z_cm": ez, "e_theta_deg": 0.5, "bad_landing": k in bad,
                     "crashed": False, "max_abs_torque_nm": 28.5})
        ask_x, ask_z = -ex, 0.5
        reports[str(k)] = {"stage": 3, "predicted_final_change": [ask_x / 100, ask_z / 100, 0.0, 0, 0, 0],
                           "predicted_final_error": [(ex + ask_x) / 100, (ez + ask_z) / 100, np.deg2rad(0.5), 0, 0, 0]}
        ex, ez = ex + x_gain * ask_x, ez + ask_z if k < 2 else ez  # z answers the first ask, then stays
    (run / "summary.json").write_text(json.dumps({"trials": rows, "reached_at_trial": reached_at, "tolerances": TOL}))
    (run / "updates.json").write_text(json.dumps(reports))
    return run


def test_moves_pair_each_update_with_the_next_trial_in_the_tables_units(tmp_path):
    mv = response.moves(_run(tmp_path, "a", n=4))
    assert [m["k"] for m in mv] == [1, 2, 3]  # the update after the last trial has no trial to answer it
    assert mv[0]["asked"] == pytest.approx([4.0, 0.5, 0.0])
    assert mv[0]["answered"] == pytest.approx([0.4, 0.5, 0.0])
    assert mv[1]["answered"][1] == pytest.approx(0.0)
    assert mv[0]["expected"] == pytest.approx([0.0, -3.5, 0.5])


def test_a_plant_that_gives_little_and_a_step_that_falls_short_are_told_apart(tmp_path):
    s = response.stall(_run(tmp_path, "a"))
    x, z, p = (s["components"][c] for c in response.COMPONENTS)
    assert s["stalled"] == ["x", "z"] and p["verdict"] is None
    assert x["gain"] == pytest.approx(0.1) and x["residual"] == pytest.approx(0.0)
    assert "answers little" in x["verdict"]
    assert z["residual"] == pytest.approx(1.5)  # from 3.5 cm low, 3.0 cm expected left of a 2 cm tolerance
    assert "falls short" in z["verdict"]
    assert s["unsafe_trials"] == [2] and s["last_trials"] == [6, 7, 8, 9, 10]


def test_a_plant_moving_against_the_ask_is_named(tmp_path):
    s = response.stall(_run(tmp_path, "a", x_gain=-0.05))
    assert s["components"]["x"]["gain"] == pytest.approx(-0.05 / 1.0, rel=1e-6)
    assert "answers little" in s["components"]["x"]["verdict"]  # within the dead band around 0
    s = response.stall(_run(tmp_path, "b", x_gain=-0.3))
    assert "against" in s["components"]["x"]["verdict"]


def test_a_run_that_ends_in_bad_landings_has_no_stall_to_measure_and_each_is_attributed(tmp_path):
    run = _run(tmp_path, "a", bad=(1, 7, 8, 9))
    s = response.stall(run)
    assert s["stalled"] == ["x", "z"]
    assert all("ends in unsafe trials (3 of its last 5)" in s["components"][c]["verdict"] for c in s["stalled"])
    rows = [{"task": "box", "max_trials": 20, "paper_from_skill": 5, "from_scratch": {"folder": str(run)}}]
    (u,) = response.table_unsafe(rows, "simulation")
    assert u["unsafe_trials"] == [1, 7, 8, 9]
    assert u["made_by"] == ["the start's command", "Stage III", "Stage III", "Stage III"]
    assert "| 1, 7, 8, 9 | the start's command (1), Stage III (7, 8, 9) | 10 |" in response.markdown([], [u])
    reports = json.loads((run / "updates.json").read_text())
    (run / "updates.json").write_text(json.dumps({"0": {"stage": 3}, **reports}))  # a skill prior's update 0
    assert response.table_unsafe(rows, "simulation")[0]["made_by"][0] == "the skill prior's update"
    assert [m["k"] for m in response.moves(run)][0] == 1  # update 0 has no trial 0 to answer


def test_a_run_reached_late_is_judged_on_the_trials_before_it_reached(tmp_path):
    s = response.stall(_run(tmp_path, "a", n=9, reached_at=9))
    assert s["last_trials"] == [4, 5, 6, 7, 8]
    first = response.stall(_run(tmp_path, "b", n=1, reached_at=1))
    assert first["last_trials"] == [] and first["stalled"] == []
    assert "nothing to judge" in response.run_text(tmp_path / "b")


def test_only_runs_that_miss_their_goal_are_diagnosed_and_the_table_names_the_cause(tmp_path):
    late, slow, fine = (_run(tmp_path, n, reached_at=r) for n, r in (("late", 9), ("slow", None), ("fine", 3)))
    rows = [{"task": "box", "max_trials": 20, "paper_from_skill": 5,
             "from_scratch": {"folder": str(slow), "reached_at": None},
             "from_skill": {"folder": str(late), "reached_at": 9}},
            {"task": "fwd", "max_trials": 20, "paper_from_skill": 5,
             "from_scratch": {"folder": str(fine), "reached_at": 3}, "from_skill": {"folder": str(fine), "reached_at": 3},
             "from_skill_paper": {"folder": str(slow), "reached_at": None}}]  # the paper's transfer is no goal
    misses = response.table_misses(rows, "simulation")
    assert [(m["task"], m["start"], m["goal"]) for m in misses] == [("box", "from scratch", 20),
                                                                    ("box", "from the simple jump", 5)]
    md = response.markdown(misses, response.table_unsafe(rows, "simulation"))
    assert "| box | from scratch | simulation | 20 | not in 20 |" in md
    assert "| box | from the simple jump | simulation | 5 | 9 (4 more) |" in md
    assert "answers little" in md and "falls short" in md
    assert md.count("| 2 | Stage III (2) | 10 |") == 4  # trial 2 of each run, made by the update after trial 1


def test_jumpilc_diagnose_prints_the_cause_and_names_a_folder_that_is_no_run(tmp_path, capsys):
    run = _run(tmp_path, "a")
    assert main(["diagnose", str(run)]) == 0
    out = capsys.readouterr().out
    assert "not reached in 10 trials" in out and "answers little" in out
    assert main(["diagnose", str(run), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["stall"]["stalled"] == ["x", "z"]
    assert main(["diagnose", str(tmp_path)]) == 1
    assert "summary.json: not found" in capsys.readouterr().err


def test_a_run_that_reaches_then_leaves_the_target_is_measured_between(tmp_path):
    """Issue 41: the learner diverging after it reached. Pitch is within its tolerance at trial 3, then each update
    asks for -1 deg and the plant answers +0.5 deg (a gain of -0.5), leaving it at trial 6, while the take-off comes later each trial; trial 8
    lands badly. The updates counted are 3-6 (the trials they made, 4-7, come before the first unsafe one); the x and z
    components are asked for nothing."""
    run = tmp_path / "r"
    run.mkdir()
    rows, reports, pitch = [], {}, [4.0, 2.5, 1.0, 1.5, 2.0, 2.5, 3.0, 10.0, 20.0]
    for k, th in enumerate(pitch, start=1):
        rows.append({"k": k, "stage": 3, "e_x_cm": 0.0, "e_z_cm": 0.0, "e_theta_deg": th, "bad_landing": k >= 8,
                     "crashed": False, "max_abs_torque_nm": 20.0, "takeoff_delay_ms": 2.0 * k})
        ask = -1.5 if k < 3 else -1.0
        reports[str(k)] = {"stage": 3, "predicted_final_change": [0, 0, np.deg2rad(ask), 0, 0, 0],
                           "predicted_final_error": [0, 0, np.deg2rad(th + ask), 0, 0, 0]}
    (run / "summary.json").write_text(json.dumps({"trials": rows, "reached_at_trial": 3, "tolerances": TOL}))
    (run / "updates.json").write_text(json.dumps(reports))
    gone = response.leaves(run)
    assert (gone["reached_at"], gone["left_at"], gone["first_unsafe"], gone["updates"]) == (3, 6, 8, 4)
    assert gone["gain"]["pitch"] == pytest.approx(-0.5) and gone["gain"]["x"] is None
    assert gone["takeoff_delay_ms"] == [6.0, 8.0, 10.0, 12.0, 14.0]
    assert "left the target at trial 6 after reaching it at 3, first unsafe trial 8" in response.run_text(run)
    assert "pitch -0.50" in response.run_text(run) and "take-off +6 -> +14 ms" in response.run_text(run)
    assert response.leaves(_run(tmp_path, "a")) is None  # never reached
